//! What keeps the preview's server safe whatever its clients do: at most [`MAX_CONNECTIONS`]
//! connections at once (more wait in the kernel's queue until one closes), and on loopback only
//! requests that name the server by a loopback address (a web page elsewhere that renames
//! itself to 127.0.0.1, DNS rebinding, gets 403).

use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// Connections served at once: each costs a task and its buffers (tens of KiB).
pub const MAX_CONNECTIONS: usize = 256;

/// A listener that accepts a connection only while fewer than [`MAX_CONNECTIONS`] are open.
pub struct Limited {
    listener: TcpListener,
    slots: Arc<Semaphore>,
}

impl Limited {
    pub fn new(listener: TcpListener) -> Limited {
        Limited {
            listener,
            slots: Arc::new(Semaphore::new(MAX_CONNECTIONS)),
        }
    }
}

/// A connection holding its slot until it is dropped.
pub struct Permitted {
    stream: TcpStream,
    _slot: OwnedSemaphorePermit,
}

impl axum::serve::Listener for Limited {
    type Io = Permitted;
    type Addr = std::net::SocketAddr;

    async fn accept(&mut self) -> (Permitted, Self::Addr) {
        loop {
            // The semaphore is never closed: the error cannot happen.
            let Ok(slot) = self.slots.clone().acquire_owned().await else {
                continue;
            };
            match self.listener.accept().await {
                Ok((stream, address)) => {
                    return (
                        Permitted {
                            stream,
                            _slot: slot,
                        },
                        address,
                    )
                }
                // Out of file descriptors and the like: wait a little, as axum's own does.
                Err(_) => tokio::time::sleep(std::time::Duration::from_millis(50)).await,
            }
        }
    }

    fn local_addr(&self) -> std::io::Result<Self::Addr> {
        self.listener.local_addr()
    }
}

impl AsyncRead for Permitted {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for Permitted {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_shutdown(cx)
    }
}

/// The `Host` values a loopback server answers: its port on 127.0.0.1, localhost or [::1].
/// `None`: any (the server was asked to listen on another address).
pub fn allowed_hosts(address: std::net::SocketAddr) -> Option<Arc<Vec<String>>> {
    if !address.ip().is_loopback() {
        return None;
    }
    let port = address.port();
    Some(Arc::new(vec![
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        format!("[::1]:{port}"),
    ]))
}

/// Refuses a request whose `Host` is not one of the server's own names.
pub async fn check_host(
    State(allowed): State<Option<Arc<Vec<String>>>>,
    request: Request,
    next: Next,
) -> Response {
    if let Some(allowed) = &allowed {
        let host = request
            .headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .unwrap_or("");
        if !allowed.iter().any(|a| a.eq_ignore_ascii_case(host)) {
            return (StatusCode::FORBIDDEN, "unknown host\n").into_response();
        }
    }
    next.run(request).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_answers_its_own_names_only_and_another_address_any() {
        let loopback: std::net::SocketAddr = "127.0.0.1:8123".parse().unwrap();
        let hosts = allowed_hosts(loopback).unwrap();
        assert!(hosts.contains(&"localhost:8123".to_string()));
        assert!(!hosts.iter().any(|h| h.contains("8124")));
        let everywhere: std::net::SocketAddr = "0.0.0.0:8123".parse().unwrap();
        assert!(allowed_hosts(everywhere).is_none());
    }
}
