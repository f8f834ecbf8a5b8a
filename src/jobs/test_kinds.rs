//! Job kinds for testing the queue itself (crash recovery, cancellation, panics), enabled
//! only when the server runs with `MOTORGEAR_TEST_JOBS=1`.

use std::time::{Duration, Instant};

use crate::progress::Progress;

use serde::Serialize;

use super::output::{Document, JobError, JobOutput};

/// The result of a `test-sleep` job.
#[derive(Serialize)]
struct Slept {
    slept_s: f64,
    input: serde_json::Value,
    /// 0/0 with `"non_finite": true`, to test that a non-finite result fails its job.
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio: Option<f64>,
}

/// Sleeps `{"seconds": s}` in 10 ms steps, reporting progress and honouring cancellation;
/// the result echoes the input. With `"fail_once_marker": PATH` the first attempt creates
/// that file and fails with a transient error, so retries and their backoff can be tested;
/// with `"non_finite": true` the result holds a NaN. (`"lane": "long"` is read by the API:
/// the job then queues in the long lane.)
pub fn sleep(input: &str, progress: &dyn Progress) -> Result<Document, JobError> {
    let v: serde_json::Value =
        serde_json::from_str(input).map_err(|e| JobError::Invalid(e.to_string()))?;
    if let Some(marker) = v["fail_once_marker"].as_str() {
        let path = std::path::Path::new(marker);
        if !path.exists() {
            std::fs::write(path, b"failed once")
                .map_err(|e| JobError::Invalid(format!("cannot write the marker: {e}")))?;
            return Err(JobError::Transient("deliberate transient failure".into()));
        }
    }
    let seconds = v["seconds"].as_f64().unwrap_or(0.0).clamp(0.0, 3600.0);
    let start = Instant::now();
    let total = Duration::from_secs_f64(seconds);
    while start.elapsed() < total {
        if progress.cancelled() {
            return Err(JobError::Cancelled);
        }
        progress.report(
            start.elapsed().as_secs_f64() / seconds.max(1e-9),
            "sleeping",
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let ratio = v["non_finite"].as_bool() == Some(true);
    Document::of(&Slept {
        slept_s: seconds,
        ratio: ratio.then_some(0.0 / seconds.min(0.0)),
        input: v,
    })
}

/// Panics on purpose.
pub fn panic(_input: &str) -> Result<JobOutput, JobError> {
    panic!("test-panic job: deliberate panic")
}
