//! Job kinds for testing the queue itself (crash recovery, cancellation, panics), enabled
//! only when the server runs with `MOTORGEAR_TEST_JOBS=1`.

use std::time::{Duration, Instant};

use crate::progress::Progress;

use super::{JobError, JobOutput};

/// Sleeps `{"seconds": s}` in 10 ms steps, reporting progress and honouring cancellation;
/// the result echoes the input. With `"fail_once_marker": PATH` the first attempt creates
/// that file and fails with a transient error, so retries and their backoff can be tested.
pub fn sleep(input: &str, progress: &dyn Progress) -> Result<serde_json::Value, JobError> {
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
    Ok(serde_json::json!({ "slept_s": seconds, "input": v }))
}

/// Panics on purpose.
pub fn panic(_input: &str) -> Result<JobOutput, JobError> {
    panic!("test-panic job: deliberate panic")
}
