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
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{StatusCode, header};
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use futures_util::StreamExt;
use futures_util::stream::{self, Stream};
use tokio::sync::OwnedSemaphorePermit;
use tokio::sync::broadcast::error::RecvError;

use super::Origin;
use super::agents::{ApiError, Registry};
pub use super::gate::MAX_BODY;
pub use super::gate::{Access, Bounds, Gate};
use super::gate::{admit, closing, reply};
use super::limits::{Counted, Hangup};
use super::publish::{PUBLISH_EVERY, Subscriptions};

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

/// [`router_at`] with `access`.
pub fn router_with(registry: Arc<Registry>, access: Access, bound: Option<SocketAddr>) -> Router {
    let allow_origin = access.allow.clone();
    let gate = Arc::new(Gate::new(access, bound));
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

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [(header::CONTENT_TYPE, kind), (header::CACHE_CONTROL, "no-cache")],
        body,
    )
        .into_response()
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
    let (subs, slot) = match subscribed(&r, id, bounds, counted) {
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
    let (subs, slot) = match subscribed(&r, id, bounds, counted) {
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

/// An event stream's subscription to agent `id` and its place under the
/// streams' cap: what `/live` and `/events` both start with.
fn subscribed(
    r: &Registry,
    id: Id,
    bounds: Option<Extension<Bounds>>,
    counted: Option<Extension<Counted>>,
) -> Result<(Subscriptions, Option<OwnedSemaphorePermit>), ApiError> {
    let subs = r.subscribe(&agent_id(id)?)?;
    Ok((subs, slot(bounds, counted)?))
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
