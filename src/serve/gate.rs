//! The gate every request of a server passes before its handler: by
//! which names the server may be called (`Host`), who may change state
//! (the token, `Content-Type`, `Origin`), and, for an admitted POST, its
//! body read whole within the server's body deadline.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{HeaderMap, Method, StatusCode, Uri, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;
use tokio::sync::Semaphore;

use super::Origin;
use super::agents::ApiError;

/// Largest request body (a frames body of about 5,000 frames).
pub const MAX_BODY: usize = 1 << 20;

/// A JSON reply, or the error's status and body.
pub(super) fn reply(r: Result<impl Into<String>, ApiError>) -> Response {
    let (status, body) = match r {
        Ok(body) => (StatusCode::OK, body.into()),
        Err(e) => (
            StatusCode::from_u16(e.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR),
            e.body,
        ),
    };
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// Who may change state: pages of one other origin (CORS), and, when a
/// token is set, only requests that show it (`Authorization: Bearer …`);
/// and by which names the server may be called (`Host`).
#[derive(Debug, Clone, Default)]
pub struct Access {
    /// The one other web origin allowed.
    pub allow: Option<Origin>,
    /// The token a state change must show.
    pub token: Option<String>,
    /// Host names a request may call the server by, besides IP literals
    /// and `localhost` (`--allow-host`), lower case.
    pub hosts: Vec<String>,
}

impl Access {
    /// No token; `allow` as given.
    pub fn open(allow: Option<Origin>) -> Access {
        Access {
            allow,
            ..Access::default()
        }
    }
}

/// What a server's [`Limits`](super::Limits) ask of its routes: how long a
/// body may take, and the event streams that may be open at once. A
/// router driven in process, without them, bounds neither.
#[derive(Debug, Clone)]
pub struct Bounds {
    body_timeout: Duration,
    pub(super) streams: Arc<Semaphore>,
}

impl Bounds {
    /// The bounds of `limits`.
    pub fn new(limits: &super::Limits) -> Bounds {
        Bounds {
            body_timeout: limits.body_timeout,
            streams: Arc::new(Semaphore::new(limits.max_streams.max(1))),
        }
    }
}

/// What a request must show before a handler sees it.
#[derive(Debug)]
pub struct Gate {
    /// The address listened on: when set, `Host` must be one header that
    /// names the server by an IP literal, `localhost` or an allowed host
    /// (a DNS-rebinding page sends a name of its own).
    bound: Option<SocketAddr>,
    /// The one other web origin allowed to change state.
    allow: Option<Origin>,
    /// The token a state change must show, when one is set.
    token: Option<String>,
    /// The names allowed besides IP literals and `localhost`.
    hosts: Vec<String>,
}

impl Gate {
    /// The gate of `access` for a server listening on `bound` (none: a
    /// router driven in process, which checks no `Host`).
    pub(super) fn new(access: Access, bound: Option<SocketAddr>) -> Gate {
        Gate {
            bound,
            allow: access.allow,
            token: access.token,
            hosts: access.hosts,
        }
    }

    /// Why a request is refused, if it is.
    fn refuses(&self, method: &Method, uri: &Uri, headers: &HeaderMap) -> Option<ApiError> {
        let value = |name: header::HeaderName| headers.get(name).map(|v| v.to_str().unwrap_or("\u{fffd}"));
        let host = value(header::HOST);
        if let Some(bound) = self.bound {
            if let Some(why) = self.misnamed(bound, uri, headers) {
                return Some(why);
            }
        }
        if matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS) {
            return None;
        }
        if let Some(token) = &self.token {
            let shown = value(header::AUTHORIZATION).and_then(|v| v.strip_prefix("Bearer "));
            if !shown.is_some_and(|s| same(s.trim().as_bytes(), token.as_bytes())) {
                return Some(ApiError::new(
                    401,
                    "this server changes agents only for requests with its token: `Authorization: Bearer TOKEN` (see --token)",
                ));
            }
        }
        // Only a POST can be a browser's "simple" cross-site request (a
        // DELETE is preflighted, and refused without CORS).
        let json = value(header::CONTENT_TYPE)
            .and_then(|t| t.split(';').next())
            .is_some_and(|t| t.trim().eq_ignore_ascii_case("application/json"));
        if *method == Method::POST && !json {
            return Some(ApiError::new(
                415,
                "a POST must be `Content-Type: application/json` (a cross-site form or text/plain post is refused)",
            ));
        }
        if let Some(origin) = value(header::ORIGIN) {
            let own = host.is_some_and(|h| origin == format!("http://{h}"));
            let allowed = self.allow.as_ref().is_some_and(|a| a.0.as_bytes() == origin.as_bytes());
            if !own && !allowed {
                return Some(ApiError::new(
                    403,
                    &format!("a request from the page of `{origin}` may not change agents (see --allow-origin)"),
                ));
            }
        }
        None
    }
}

impl Gate {
    /// Why the name a request calls the server by is refused, if it is:
    /// not exactly one `Host` (RFC 9112 §3.2), or a name that is not this
    /// server's. The authority of an absolute-form target counts as a
    /// `Host` (§3.2.2).
    fn misnamed(&self, bound: SocketAddr, uri: &Uri, headers: &HeaderMap) -> Option<ApiError> {
        let mut hosts = headers.get_all(header::HOST).iter();
        let (Some(host), None) = (hosts.next(), hosts.next()) else {
            return Some(ApiError::new(400, "a request needs exactly one `Host` header"));
        };
        let Ok(host) = host.to_str() else {
            return Some(ApiError::new(400, "the `Host` header is not ASCII"));
        };
        let named = std::iter::once(host).chain(uri.authority().map(|a| a.as_str()));
        for name in named {
            if !self.answers_to(name) {
                return Some(ApiError::new(
                    403,
                    &format!(
                        "`{name}` is not a name of this server, which listens on {bound}: a page that renamed it (DNS rebinding) is refused; an IP address, `localhost` or a name given with --allow-host is accepted"
                    ),
                ));
            }
        }
        None
    }

    /// Whether `host` (`name[:port]`) names this server: an IP literal,
    /// `localhost`, or an allowed name (any case, a final dot ignored).
    fn answers_to(&self, host: &str) -> bool {
        let (name, port) = match host.rsplit_once(':') {
            Some((name, port)) if !host.ends_with(']') => (name, Some(port)),
            _ => (host, None),
        };
        if port.is_some_and(|p| p.parse::<u16>().is_err()) {
            return false;
        }
        if let Some(v6) = name.strip_prefix('[').and_then(|n| n.strip_suffix(']')) {
            return v6.parse::<std::net::Ipv6Addr>().is_ok();
        }
        if name.parse::<std::net::Ipv4Addr>().is_ok() {
            return true;
        }
        let name = name.strip_suffix('.').unwrap_or(name);
        name.eq_ignore_ascii_case("localhost") || self.hosts.iter().any(|h| name.eq_ignore_ascii_case(h))
    }
}

/// The gate, as middleware: a refused request gets its reason as JSON (a
/// missing token also the `WWW-Authenticate` challenge). A POST admitted
/// is read whole here, within the body deadline of the server's
/// [`Bounds`], before its handler runs.
pub(super) async fn admit(State(gate): State<Arc<Gate>>, request: Request, next: Next) -> Response {
    if let Some(why) = gate.refuses(request.method(), request.uri(), request.headers()) {
        let challenge = why.status == 401;
        let mut response = reply(Err::<String, _>(why));
        if challenge {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, header::HeaderValue::from_static("Bearer"));
        }
        return response;
    }
    let bounds = request.extensions().get::<Bounds>().cloned();
    match bounds {
        Some(bounds) if request.method() == Method::POST => {
            let (parts, body) = request.into_parts();
            match tokio::time::timeout(bounds.body_timeout, gather(body)).await {
                Ok(Ok(bytes)) => next.run(Request::from_parts(parts, Body::from(bytes))).await,
                Ok(Err(why)) => closing(reply(Err::<String, _>(why))),
                Err(_) => closing(reply(Err::<String, _>(ApiError::new(
                    408,
                    &format!(
                        "the request body did not arrive within {} s of its head",
                        bounds.body_timeout.as_secs_f64()
                    ),
                )))),
            }
        }
        _ => next.run(request).await,
    }
}

/// A body read whole, up to [`MAX_BODY`] bytes.
async fn gather(body: Body) -> Result<Vec<u8>, ApiError> {
    let mut frames = body.into_data_stream();
    let mut got = Vec::new();
    while let Some(chunk) = frames.next().await {
        let chunk = chunk.map_err(|e| ApiError::new(400, &format!("the request body could not be read: {e}")))?;
        if got.len() + chunk.len() > MAX_BODY {
            return Err(ApiError::new(
                413,
                &format!("the request body is larger than {MAX_BODY} bytes: send fewer frames per request"),
            ));
        }
        got.extend_from_slice(&chunk);
    }
    Ok(got)
}

/// `response`, after which the connection is closed (what is left of the
/// request's body is not read).
pub(super) fn closing(mut response: Response) -> Response {
    response
        .headers_mut()
        .insert(header::CONNECTION, header::HeaderValue::from_static("close"));
    response
}

/// Whether two byte strings are equal, in a time that depends only on
/// their lengths (a token is not guessed byte by byte from timing).
pub(super) fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}
