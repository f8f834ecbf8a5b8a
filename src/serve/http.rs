//! The HTTP/1.1 server: accepts connections up to a cap and serves the router on each, with
//! the timeouts that keep slow or stalled clients from holding sockets forever.
//!
//! `axum::serve` has no knobs (its own documentation sends you to hyper for them), so the
//! accept loop is written here on hyper's connection builder:
//! - **header timeout**: a connection must deliver a request's headers within
//!   `header_timeout` of waiting for them (hyper's `header_read_timeout`, which also runs
//!   while a kept-alive connection waits for its next request, so it doubles as the idle
//!   keep-alive limit);
//! - **stall timeout**: a read or a write that makes no progress for `idle_timeout` fails
//!   and closes the connection (a client that stops sending its body, or stops reading the
//!   response);
//! - **upload rate**: enforced per request body by [`crate::api::slow_body`];
//! - **connection cap**: beyond `max_connections` open connections, a new one is answered
//!   `503` with `Retry-After` and closed at once, so `accept` never runs out of file
//!   descriptors and the process keeps answering.
//!
//! HTTP/2 is not served: the users' clients (curl, dashboards, rigs' uploaders) speak
//! HTTP/1.1, and a TLS-terminating proxy in front gives browsers HTTP/2 where wanted.

use std::future::Future;
use std::pin::pin;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::io::AsyncWriteExt;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio_io_timeout::TimeoutStream;

use crate::metrics::Metrics;

/// Limits of the server's connections.
#[derive(Debug, Clone)]
pub struct ConnectionLimits {
    /// Longest wait for a request's headers (also the keep-alive idle limit).
    pub header_timeout: Duration,
    /// Longest a read or write may make no progress.
    pub idle_timeout: Duration,
    /// Most open connections.
    pub max_connections: usize,
    /// At shutdown, how long open connections may take to finish their requests.
    pub shutdown_grace: Duration,
}

/// The problem document sent to a connection over the cap.
const OVER_CAPACITY_BODY: &str = r#"{"type":"/problems/service-unavailable","title":"Service unavailable","status":503,"detail":"the server has as many connections open as it allows (--max-connections); retry shortly"}"#;

/// The answer to a connection over the cap.
fn over_capacity() -> String {
    format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\nretry-after: 1\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{OVER_CAPACITY_BODY}",
        OVER_CAPACITY_BODY.len()
    )
}

/// Serves `app` on `listener` until `shutdown` completes, then lets open connections finish
/// their requests for up to the grace period.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    limits: ConnectionLimits,
    metrics: Arc<Metrics>,
    shutdown: impl Future<Output = ()>,
) {
    let permits = Arc::new(Semaphore::new(limits.max_connections));
    let graceful = GracefulShutdown::new();
    let mut shutdown = pin!(shutdown);
    loop {
        let accepted = tokio::select! {
            a = listener.accept() => a,
            () = &mut shutdown => break,
        };
        let stream = match accepted {
            Ok((stream, _peer)) => stream,
            Err(e) => {
                // EMFILE and the like: the connection cap should prevent them; back off
                // rather than spin.
                tracing::warn!(error = %e, "accept failed");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        match permits.clone().try_acquire_owned() {
            Ok(permit) => {
                let open = OpenConnection::new(&metrics, permit);
                serve_connection(stream, app.clone(), &limits, open, &graceful);
            }
            Err(_) => {
                metrics.connections_refused.inc();
                tokio::spawn(refuse(stream));
            }
        }
    }
    drop(listener);
    tokio::select! {
        () = graceful.shutdown() => {}
        () = tokio::time::sleep(limits.shutdown_grace) => {
            tracing::warn!("connections still open after the shutdown grace period are closed");
        }
    }
}

/// Answers 503 to a connection over the cap and closes it (within a second).
async fn refuse(mut stream: TcpStream) {
    let answer = async {
        stream.write_all(over_capacity().as_bytes()).await?;
        stream.shutdown().await
    };
    let _ = tokio::time::timeout(Duration::from_secs(1), answer).await;
}

/// A connection's slot under the cap, counted in the metrics while it is held.
struct OpenConnection {
    metrics: Arc<Metrics>,
    _permit: OwnedSemaphorePermit,
}

impl OpenConnection {
    fn new(metrics: &Arc<Metrics>, permit: OwnedSemaphorePermit) -> OpenConnection {
        metrics.connections_open.inc();
        OpenConnection {
            metrics: metrics.clone(),
            _permit: permit,
        }
    }
}

impl Drop for OpenConnection {
    fn drop(&mut self) {
        self.metrics.connections_open.dec();
    }
}

fn serve_connection(
    stream: TcpStream,
    app: Router,
    limits: &ConnectionLimits,
    open: OpenConnection,
    graceful: &GracefulShutdown,
) {
    let mut guarded = TimeoutStream::new(stream);
    guarded.set_read_timeout(Some(limits.idle_timeout));
    guarded.set_write_timeout(Some(limits.idle_timeout));
    let io = TokioIo::new(Box::pin(guarded));
    // The router serves hyper's own request bodies (axum wraps them as it reads them).
    let service = TowerToHyperService::new(app);
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout)
        .keep_alive(true);
    let connection = graceful.watch(builder.serve_connection(io, service));
    tokio::spawn(async move {
        if let Err(e) = connection.await {
            tracing::debug!(error = %e, "connection ended with an error");
        }
        drop(open);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_refusal_is_a_complete_problem_response() {
        let answer = over_capacity();
        let (head, body) = answer.split_once("\r\n\r\n").unwrap();
        let length: usize = head
            .lines()
            .find_map(|l| l.strip_prefix("content-length: "))
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(length, body.len());
        let v: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!(v["status"], 503);
    }
}
