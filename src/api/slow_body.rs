//! A minimum rate for request bodies: a body must arrive within a grace period plus one
//! second per `min_rate` bytes received (the rule of Apache's `mod_reqtimeout`,
//! `body=GRACE,MinRate=RATE`). A client that trickles its upload, or stops sending it, holds
//! its connection and its partial upload file for no longer than that: the body fails, the
//! handler stops reading, and the answer is a `408` with `Connection: close`.
//!
//! The rule runs per request, in [`enforce`]: it wraps the body in a [`MinRateBody`] and,
//! when that body timed out, replaces whatever the handler answered (it saw a broken body)
//! with the 408.

use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body::{Frame, SizeHint};
use tokio::time::{Instant, Sleep};

use super::problem::Problem;

/// The rule.
#[derive(Debug, Clone, Copy)]
pub struct BodyRate {
    /// Time allowed before the rate counts.
    pub grace: Duration,
    /// Bytes per second the body must keep up on average after the grace period.
    pub min_bytes_per_s: u64,
}

/// The error a too-slow body fails with.
#[derive(Debug, thiserror::Error)]
#[error("the request body arrived slower than {min_bytes_per_s} bytes/s after {grace_s} s (--min-upload-rate, --body-timeout-seconds)")]
pub struct TooSlow {
    /// The rate (bytes/s).
    pub min_bytes_per_s: u64,
    /// The grace period (s).
    pub grace_s: f64,
}

/// A body held to a [`BodyRate`].
pub struct MinRateBody {
    inner: Body,
    rate: BodyRate,
    start: Instant,
    received: u64,
    deadline: Pin<Box<Sleep>>,
    timed_out: Arc<AtomicBool>,
}

impl MinRateBody {
    /// Wraps `inner`; `timed_out` is set when the rate was not kept.
    pub fn new(inner: Body, rate: BodyRate, timed_out: Arc<AtomicBool>) -> MinRateBody {
        let start = Instant::now();
        MinRateBody {
            inner,
            rate,
            start,
            received: 0,
            deadline: Box::pin(tokio::time::sleep_until(start + rate.grace)),
            timed_out,
        }
    }

    fn allowed_until(&self) -> Instant {
        let per_byte = 1.0 / self.rate.min_bytes_per_s.max(1) as f64;
        let earned = Duration::from_secs_f64((self.received as f64 * per_byte).min(1e9));
        self.start + self.rate.grace + earned
    }
}

impl http_body::Body for MinRateBody {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        let this = &mut *self;
        match Pin::new(&mut this.inner).poll_frame(cx) {
            Poll::Ready(Some(Ok(frame))) => {
                if let Some(data) = frame.data_ref() {
                    this.received += data.len() as u64;
                    let until = this.allowed_until();
                    this.deadline.as_mut().reset(until);
                }
                Poll::Ready(Some(Ok(frame)))
            }
            Poll::Pending => {
                if this.deadline.as_mut().poll(cx).is_ready() {
                    this.timed_out.store(true, Ordering::Relaxed);
                    return Poll::Ready(Some(Err(axum::Error::new(TooSlow {
                        min_bytes_per_s: this.rate.min_bytes_per_s,
                        grace_s: this.rate.grace.as_secs_f64(),
                    }))));
                }
                Poll::Pending
            }
            other => other,
        }
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.inner.size_hint()
    }
}

/// Middleware: holds every request body to the server's [`BodyRate`].
pub async fn enforce(State(rate): State<BodyRate>, req: Request, next: Next) -> Response {
    let timed_out = Arc::new(AtomicBool::new(false));
    let (parts, body) = req.into_parts();
    let body = Body::new(MinRateBody::new(body, rate, timed_out.clone()));
    let resp = next.run(Request::from_parts(parts, body)).await;
    if !timed_out.load(Ordering::Relaxed) {
        return resp;
    }
    let mut resp = Problem::new(
        StatusCode::REQUEST_TIMEOUT,
        "Request timeout",
        format!(
            "the request body arrived slower than {} bytes/s (after the first {} s); nothing was stored. Send it faster, or ask the operator to lower --min-upload-rate",
            rate.min_bytes_per_s,
            rate.grace.as_secs_f64()
        ),
    )
    .into_response();
    resp.headers_mut()
        .insert(header::CONNECTION, HeaderValue::from_static("close"));
    resp
}

#[cfg(test)]
mod tests {
    use futures_util::StreamExt;

    use super::*;

    fn rate() -> BodyRate {
        BodyRate {
            grace: Duration::from_secs(2),
            min_bytes_per_s: 100,
        }
    }

    /// A body that sends `chunk` bytes every `every`, `n` times.
    fn trickle(chunk: usize, every: Duration, n: usize) -> Body {
        let s = futures_util::stream::unfold(0, move |i| async move {
            if i == n {
                return None;
            }
            tokio::time::sleep(every).await;
            Some((
                Ok::<_, std::io::Error>(Bytes::from(vec![b'x'; chunk])),
                i + 1,
            ))
        });
        Body::from_stream(s)
    }

    async fn read(body: Body) -> (u64, Option<String>, bool) {
        let flag = Arc::new(AtomicBool::new(false));
        let mut s = Body::new(MinRateBody::new(body, rate(), flag.clone())).into_data_stream();
        let mut n = 0;
        while let Some(c) = s.next().await {
            match c {
                Ok(c) => n += c.len() as u64,
                Err(e) => return (n, Some(e.to_string()), flag.load(Ordering::Relaxed)),
            }
        }
        (n, None, flag.load(Ordering::Relaxed))
    }

    #[tokio::test(start_paused = true)]
    async fn a_body_at_the_rate_passes() {
        // 100 bytes every second: exactly the rate, after a 2 s grace.
        let (n, err, slow) = read(trickle(100, Duration::from_secs(1), 30)).await;
        assert_eq!((n, err, slow), (3000, None, false));
    }

    #[tokio::test(start_paused = true)]
    async fn a_trickle_below_the_rate_fails_after_the_grace_it_earned() {
        // 10 bytes per second earns 0.1 s per second: the grace runs out after about 2.2 s.
        let start = Instant::now();
        let (n, err, slow) = read(trickle(10, Duration::from_secs(1), 1000)).await;
        assert!(slow);
        assert!(err.unwrap().contains("slower than 100 bytes/s"));
        assert_eq!(n, 20);
        let waited = start.elapsed();
        assert!(
            waited > Duration::from_secs(2) && waited < Duration::from_secs(3),
            "{waited:?}"
        );
    }

    #[tokio::test(start_paused = true)]
    async fn a_stalled_body_fails_after_the_grace() {
        let (n, err, slow) = read(trickle(10, Duration::from_secs(3600), 1)).await;
        assert_eq!(n, 0);
        assert!(slow && err.is_some());
    }
}
