//! The HTTP routes: the dashboard's page and assets, and the JSON API over
//! a [`Registry`]. Handlers only translate: every decision is the
//! registry's, every body is built in `json`.
//!
//! | route | what |
//! | --- | --- |
//! | `GET /` | the dashboard (`?agent=ID` picks an agent) |
//! | `GET /face` | the agent's face alone, a virtual robot face (`?agent=ID`) |
//! | `GET /api/profile` | the profile's shape |
//! | `GET /api/agents` | the agents' ids and the limit |
//! | `POST /api/agents` | create an agent: `{"id": …, "seed": …}`, both optional |
//! | `GET /api/agents/{id}` | its board: last tick, percepts, history, actions |
//! | `DELETE /api/agents/{id}` | delete it |
//! | `POST /api/agents/{id}/frames` | frames, one JSON object per line |
//! | `POST /api/frames` | many agents' frames, each line naming its agent (`"agent"`), as `run --agents` reads them |
//! | `GET /api/agents/{id}/live` | Server-Sent Events: the board, at most about 33 a second |
//! | `GET /api/agents/{id}/events` | Server-Sent Events: every tick, action and reload |

use std::convert::Infallible;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::Extension;
use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::Request;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{HeaderMap, Method, StatusCode, Uri, header};
use axum::middleware::Next;
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use futures_util::StreamExt;
use futures_util::stream::{self, Stream};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use super::Origin;
use super::agents::{ApiError, Registry};
use super::limits::{Counted, Hangup};
use super::publish::PUBLISH_EVERY;

/// Largest request body (a frames body of about 5,000 frames).
pub const MAX_BODY: usize = 1 << 20;

const INDEX: &str = include_str!("../../assets/dashboard/index.html");
const SCRIPT: &str = include_str!("../../assets/dashboard/app.js");
const STYLE: &str = include_str!("../../assets/dashboard/app.css");
const FACE: &str = include_str!("../../assets/dashboard/face.js");
const FACE_PAGE: &str = include_str!("../../assets/dashboard/face.html");

/// The router of a server over `registry`; `allow_origin` adds CORS for
/// that one origin. Without a bound address the `Host` check is off (a
/// router driven in process, as the tests drive it).
pub fn router(registry: Arc<Registry>, allow_origin: Option<Origin>) -> Router {
    router_at(registry, allow_origin, None)
}

/// [`router`] for a server listening on `bound`: every request goes
/// through its [`Gate`].
pub fn router_at(registry: Arc<Registry>, allow_origin: Option<Origin>, bound: Option<SocketAddr>) -> Router {
    router_with(registry, Access::open(allow_origin), bound)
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
    streams: Arc<Semaphore>,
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

/// [`router_at`] with `access`.
pub fn router_with(registry: Arc<Registry>, access: Access, bound: Option<SocketAddr>) -> Router {
    let allow_origin = access.allow.clone();
    let gate = Arc::new(Gate {
        bound,
        allow: access.allow,
        token: access.token,
        hosts: access.hosts,
    });
    let app = Router::new()
        .route("/", get(|| async { asset("text/html; charset=utf-8", INDEX) }))
        .route(
            "/app.js",
            get(|| async { asset("text/javascript; charset=utf-8", SCRIPT) }),
        )
        .route("/app.css", get(|| async { asset("text/css; charset=utf-8", STYLE) }))
        .route(
            "/face.js",
            get(|| async { asset("text/javascript; charset=utf-8", FACE) }),
        )
        .route("/face", get(|| async { asset("text/html; charset=utf-8", FACE_PAGE) }))
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/api/profile", get(profile))
        .route("/api/agents", get(list).post(create))
        .route("/api/agents/{id}", get(board).delete(delete))
        .route("/api/agents/{id}/frames", axum::routing::post(feed))
        .route("/api/frames", axum::routing::post(feed_stream))
        .route("/api/agents/{id}/live", get(live))
        .route("/api/agents/{id}/events", get(events))
        .fallback(|| async {
            reply(Err::<String, _>(ApiError::new(
                404,
                "no such route (see README, \"HTTP API\")",
            )))
        })
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::from_fn_with_state(gate, admit))
        .with_state(registry);
    match allow_origin {
        Some(origin) => app.layer(
            tower_http::cors::CorsLayer::new()
                .allow_origin(origin.0)
                .allow_methods(tower_http::cors::Any)
                .allow_headers(tower_http::cors::Any),
        ),
        None => app,
    }
}

type Shared = State<Arc<Registry>>;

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
async fn admit(State(gate): State<Arc<Gate>>, request: Request, next: Next) -> Response {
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
fn closing(mut response: Response) -> Response {
    response
        .headers_mut()
        .insert(header::CONNECTION, header::HeaderValue::from_static("close"));
    response
}

/// Whether two byte strings are equal, in a time that depends only on
/// their lengths (a token is not guessed byte by byte from timing).
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [(header::CONTENT_TYPE, kind), (header::CACHE_CONTROL, "no-cache")],
        body,
    )
        .into_response()
}

/// A JSON reply, or the error's status and body.
fn reply(r: Result<impl Into<String>, ApiError>) -> Response {
    let (status, body) = match r {
        Ok(body) => (StatusCode::OK, body.into()),
        Err(e) => (
            StatusCode::from_u16(e.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR),
            e.body,
        ),
    };
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// A body that could not be read (too large, not UTF-8) as a JSON error.
fn text(body: Result<Bytes, BytesRejection>) -> Result<String, ApiError> {
    let bytes = body.map_err(|e| {
        let status = e.status().as_u16();
        let message = if status == 413 {
            format!("the request body is larger than {MAX_BODY} bytes: send fewer frames per request")
        } else {
            e.body_text()
        };
        ApiError::new(status, &message)
    })?;
    String::from_utf8(bytes.to_vec()).map_err(|e| {
        ApiError::new(
            400,
            &format!("the request body is not UTF-8 (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// The agent id of a path, or why it is not one, as JSON.
type Id = Result<Path<String>, PathRejection>;

fn agent_id(id: Id) -> Result<String, ApiError> {
    id.map(|Path(id)| id)
        .map_err(|e| ApiError::new(e.status().as_u16(), &e.body_text()))
}

async fn profile(State(r): Shared) -> Response {
    reply(Ok::<_, ApiError>(r.profile().to_string()))
}

async fn list(State(r): Shared) -> Response {
    reply(Ok::<_, ApiError>(r.list()))
}

async fn create(State(r): Shared, body: Result<Bytes, BytesRejection>) -> Response {
    let made = text(body).and_then(|b| r.create(&b));
    let mut response = reply(made);
    if response.status() == StatusCode::OK {
        *response.status_mut() = StatusCode::CREATED;
    }
    response
}

async fn board(State(r): Shared, id: Id) -> Response {
    reply(agent_id(id).and_then(|id| r.board(&id)).map(|b| b.to_string()))
}

async fn delete(State(r): Shared, id: Id) -> Response {
    match agent_id(id).and_then(|id| r.delete(&id)) {
        Ok(()) => StatusCode::NO_CONTENT.into_response(),
        Err(e) => reply(Err::<String, _>(e)),
    }
}

async fn feed(State(r): Shared, id: Id, body: Result<Bytes, BytesRejection>) -> Response {
    let (id, body) = match agent_id(id).and_then(|id| Ok((id, text(body)?))) {
        Ok(x) => x,
        Err(e) => return reply(Err::<String, _>(e)),
    };
    // Ticking is CPU work: off the threads that serve connections.
    let fed = tokio::task::spawn_blocking(move || r.feed(&id, &body)).await;
    reply(fed.unwrap_or_else(|_| Err(ApiError::new(500, "the request's work was lost"))))
}

async fn feed_stream(State(r): Shared, body: Result<Bytes, BytesRejection>) -> Response {
    let body = match text(body) {
        Ok(b) => b,
        Err(e) => return reply(Err::<String, _>(e)),
    };
    let fed = tokio::task::spawn_blocking(move || r.feed_stream(&body)).await;
    reply(fed.unwrap_or_else(|_| Err(ApiError::new(500, "the request's work was lost"))))
}

/// The board as Server-Sent Events: the current one at once, then each
/// new one, no closer than [`PUBLISH_EVERY`] whatever the engine sends.
/// When no board can come any more (the run's input ended, or the agent
/// was deleted), an `ended` event says so and the stream stays open,
/// keep-alives only: a closed stream would have the page reconnect, and
/// read as a server gone, for good.
async fn live(
    State(r): Shared,
    bounds: Option<Extension<Bounds>>,
    counted: Option<Extension<Counted>>,
    hangup: Option<Extension<Hangup>>,
    id: Id,
) -> Response {
    let (subs, slot) = match agent_id(id)
        .and_then(|id| r.subscribe(&id))
        .and_then(|s| Ok((s, slot(bounds, counted)?)))
    {
        Ok(s) => s,
        Err(e) => return refused_stream(e),
    };
    let mut rx = subs.board;
    rx.mark_changed();
    // After a board is sent, the next waits PUBLISH_EVERY (a timer, not a
    // clock read: the unfold resumes when the last event was taken).
    let updates = stream::unfold((rx, false, false), |(mut rx, sent, ended)| async move {
        if ended {
            std::future::pending::<()>().await;
        }
        if sent {
            tokio::time::sleep(PUBLISH_EVERY).await;
        }
        if rx.changed().await.is_err() {
            let event = SseEvent::default()
                .event("ended")
                .data("no more boards: the input ended");
            return Some((Ok::<_, Infallible>(event), (rx, true, true)));
        }
        let data = Arc::clone(&rx.borrow_and_update());
        let event = SseEvent::default().event("board").data(&*data);
        Some((Ok::<_, Infallible>(event), (rx, true, false)))
    });
    sse(updates, slot, hangup)
}

/// Every tick, action and reload as Server-Sent Events; a client that
/// falls behind gets a `lagged` event with the number it missed.
async fn events(
    State(r): Shared,
    bounds: Option<Extension<Bounds>>,
    counted: Option<Extension<Counted>>,
    hangup: Option<Extension<Hangup>>,
    id: Id,
) -> Response {
    let (subs, slot) = match agent_id(id)
        .and_then(|id| r.subscribe(&id))
        .and_then(|s| Ok((s, slot(bounds, counted)?)))
    {
        Ok(s) => s,
        Err(e) => return refused_stream(e),
    };
    let rx = subs.events();
    let events = stream::unfold(rx, |mut rx| async move {
        let event = match rx.recv().await {
            Ok(e) => SseEvent::default().event(e.kind).data(&*e.data),
            Err(RecvError::Lagged(n)) => SseEvent::default().event("lagged").data(crate::serve::json::lagged(n)),
            Err(RecvError::Closed) => return None,
        };
        Some((Ok::<_, Infallible>(event), rx))
    });
    sse(events, slot, hangup)
}

/// A slot for one more event stream (none to take in a router without
/// [`Bounds`]), or the 503 that says every one is taken: streams have a cap
/// of their own, so that they cannot take the connections of API writers.
/// A stream's connection no longer counts against its client's address
/// (`counted`).
fn slot(
    bounds: Option<Extension<Bounds>>,
    counted: Option<Extension<Counted>>,
) -> Result<Option<OwnedSemaphorePermit>, ApiError> {
    let Some(Extension(bounds)) = bounds else {
        return Ok(None);
    };
    match bounds.streams.try_acquire_owned() {
        Ok(permit) => {
            if let Some(Extension(counted)) = counted {
                counted.uncount();
            }
            Ok(Some(permit))
        }
        Err(_) => Err(ApiError::new(
            503,
            "too many event streams are open (see --max-streams): try again later",
        )),
    }
}

/// The answer to a stream refused; when every stream is taken, the
/// connection is closed after it, so that a client retrying in a loop does
/// not hold connections of its address idle.
fn refused_stream(why: ApiError) -> Response {
    let busy = why.status == 503;
    let response = reply(Err::<String, _>(why));
    if busy { closing(response) } else { response }
}

/// `s` as Server-Sent Events, holding its stream `slot` while it is open,
/// and ended when its client closes its side (`hangup`): a stream that
/// writes only now and then would otherwise notice late, and keep its slot.
fn sse(
    s: impl Stream<Item = Result<SseEvent, Infallible>> + Send + 'static,
    slot: Option<OwnedSemaphorePermit>,
    hangup: Option<Extension<Hangup>>,
) -> Response {
    let closed = async move {
        match hangup {
            Some(Extension(h)) => h.closed().await,
            None => std::future::pending().await,
        }
    };
    let held = s
        .map(move |event| {
            let _slot = &slot;
            event
        })
        .take_until(closed);
    Sse::new(held)
        .keep_alive(KeepAlive::new().interval(Duration::from_secs(15)))
        .into_response()
}
