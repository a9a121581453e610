//! The preview's HTTP routes: its own page (embedded), the stream of events (server-sent
//! events), the newest image, saving it, and the page's controls. Nothing else is served: no
//! part of a request names a file, and every other path is a 404.

use super::limits;
use super::session::{lock, CameraOp, Controls, Shared};
use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use futures_util::stream::{self, Stream};
use lucent::image::Format;
use std::convert::Infallible;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use tokio::sync::broadcast;

const PAGE_HTML: &str = include_str!("page.html");
const PAGE_JS: &str = include_str!("page.js");
const PAGE_CSS: &str = include_str!("page.css");

/// At most this many pages listen at once (each holds a few queued events): memory stays
/// bounded whatever the clients do.
pub const MAX_LISTENERS: usize = 64;

#[derive(Clone)]
struct App {
    shared: Arc<Shared>,
    listeners: Arc<AtomicUsize>,
    /// One save is encoded at a time: each holds a whole file in memory.
    saving: Arc<tokio::sync::Semaphore>,
}

/// The routes, over the session `shared`, for a server listening on `address`.
pub fn router(shared: Arc<Shared>, address: std::net::SocketAddr) -> Router {
    let app = App {
        shared,
        listeners: Arc::new(AtomicUsize::new(0)),
        saving: Arc::new(tokio::sync::Semaphore::new(1)),
    };
    Router::new()
        .route("/", get(page))
        .route(
            "/page.js",
            get(|| async { text("text/javascript", PAGE_JS) }),
        )
        .route("/page.css", get(|| async { text("text/css", PAGE_CSS) }))
        .route("/events", get(events))
        .route("/frame.png", get(frame))
        .route("/save.png", get(|s: State<App>| save(s, Format::Png)))
        .route("/save.exr", get(|s: State<App>| save(s, Format::Exr)))
        .route("/controls", post(controls))
        .route("/camera", post(camera))
        .fallback(not_found)
        .with_state(app)
        .layer(axum::middleware::from_fn_with_state(
            limits::allowed_hosts(address),
            limits::check_host,
        ))
}

fn text(content_type: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, content_type)], body).into_response()
}

async fn page() -> Response {
    text("text/html; charset=utf-8", PAGE_HTML)
}

async fn not_found() -> Response {
    (StatusCode::NOT_FOUND, "not found\n").into_response()
}

/// The newest image, whatever the query (the page adds the frame's id to skip caches).
async fn frame(State(app): State<App>) -> Response {
    match lock(&app.shared.latest_png).clone() {
        Some(png) => (
            [
                (header::CONTENT_TYPE, "image/png"),
                (header::CACHE_CONTROL, "no-store"),
            ],
            png.as_ref().clone(),
        )
            .into_response(),
        None => (StatusCode::NOT_FOUND, "no image yet\n").into_response(),
    }
}

/// The last finished image as `lucent render` writes it with the page's settings.
async fn save(State(app): State<App>, format: Format) -> Response {
    let Some(finished) = lock(&app.shared.finished).clone() else {
        return (StatusCode::CONFLICT, "no finished image yet\n").into_response();
    };
    let (name, content_type) = match format {
        Format::Exr => ("preview.exr", "image/x-exr"),
        _ => ("preview.png", "image/png"),
    };
    let Ok(_saving) = app.saving.acquire().await else {
        return (StatusCode::SERVICE_UNAVAILABLE, "shutting down\n").into_response();
    };
    match tokio::task::spawn_blocking(move || finished.encode(format)).await {
        Ok(Ok(bytes)) => (
            [
                (header::CONTENT_TYPE, content_type.to_string()),
                (
                    header::CONTENT_DISPOSITION,
                    format!("attachment; filename=\"{name}\""),
                ),
            ],
            bytes,
        )
            .into_response(),
        Ok(Err(message)) => (StatusCode::INTERNAL_SERVER_ERROR, message).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}

async fn controls(State(app): State<App>, Json(controls): Json<Controls>) -> StatusCode {
    app.shared.set_controls(controls);
    StatusCode::NO_CONTENT
}

async fn camera(State(app): State<App>, Json(op): Json<CameraOp>) -> StatusCode {
    app.shared.camera(op);
    StatusCode::NO_CONTENT
}

/// Counts a listening page while it lives.
struct Listener(Arc<AtomicUsize>);

impl Drop for Listener {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The page's stream: the newest image's and error's events first, then each new event. A page
/// that falls behind skips what it missed (the channel keeps a few); one that goes away ends
/// its stream at the next event or keep-alive.
async fn events(State(app): State<App>) -> Response {
    if app.listeners.fetch_add(1, Ordering::SeqCst) >= MAX_LISTENERS {
        app.listeners.fetch_sub(1, Ordering::SeqCst);
        return (StatusCode::SERVICE_UNAVAILABLE, "too many pages\n").into_response();
    }
    let listener = Listener(app.listeners.clone());
    let receiver = app.shared.events.subscribe();
    let first: Vec<Arc<str>> = [
        lock(&app.shared.latest_frame).clone(),
        lock(&app.shared.latest_error).clone(),
    ]
    .into_iter()
    .flatten()
    .collect();
    Sse::new(stream_of(first, receiver, listener))
        .keep_alive(KeepAlive::default())
        .into_response()
}

fn stream_of(
    first: Vec<Arc<str>>,
    receiver: broadcast::Receiver<Arc<str>>,
    listener: Listener,
) -> impl Stream<Item = Result<Event, Infallible>> {
    let state = (first.into_iter(), receiver, listener);
    stream::unfold(state, |(mut first, mut receiver, listener)| async move {
        if let Some(event) = first.next() {
            return Some((
                Ok(Event::default().data(&*event)),
                (first, receiver, listener),
            ));
        }
        loop {
            match receiver.recv().await {
                Ok(event) => {
                    return Some((
                        Ok(Event::default().data(&*event)),
                        (first, receiver, listener),
                    ))
                }
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => return None,
            }
        }
    })
}
