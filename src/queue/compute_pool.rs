//! The threads that run the jobs' computations: one per worker, at a lower scheduling
//! priority than the rest of the process.
//!
//! A job is throughput work that no client waits on synchronously, while status polls and
//! uploads are; when the cores are saturated, the kernel gives the API threads the CPU first
//! (nice 10 weighs about a tenth of nice 0) and the computations take what is left, which is
//! everything when the API is quiet. Each computation runs under `catch_unwind`, so a
//! panicking job is reported and its thread lives on.

use std::panic::AssertUnwindSafe;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

use tokio::sync::oneshot;

/// Niceness of the computation threads (Linux; elsewhere they run at normal priority).
pub const JOB_NICENESS: i32 = 10;

type Task = Box<dyn FnOnce() + Send>;

/// A fixed set of computation threads.
pub struct ComputePool {
    tasks: mpsc::Sender<Task>,
}

/// The computation's thread went away before answering (only at process exit).
#[derive(Debug, thiserror::Error)]
#[error("the computation thread stopped before answering")]
pub struct Stopped;

impl ComputePool {
    /// Starts `n` threads (at least one).
    pub fn new(n: usize) -> std::io::Result<ComputePool> {
        let (tasks, inbox) = mpsc::channel::<Task>();
        let inbox = Arc::new(Mutex::new(inbox));
        for i in 0..n.max(1) {
            let inbox = inbox.clone();
            std::thread::Builder::new()
                .name(format!("motorgear-job-{i}"))
                .spawn(move || {
                    lower_priority();
                    loop {
                        let task = match inbox.lock() {
                            Ok(rx) => rx.recv(),
                            Err(_) => return,
                        };
                        match task {
                            Ok(task) => task(),
                            Err(_) => return,
                        }
                    }
                })?;
        }
        Ok(ComputePool { tasks })
    }

    /// Runs `f` on a computation thread; the answer is its value or its panic.
    pub async fn run<T: Send + 'static>(
        &self,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Result<std::thread::Result<T>, Stopped> {
        let (reply, answer) = oneshot::channel();
        let task: Task = Box::new(move || {
            let _ = reply.send(std::panic::catch_unwind(AssertUnwindSafe(f)));
        });
        self.tasks.send(task).map_err(|_| Stopped)?;
        answer.await.map_err(|_| Stopped)
    }
}

#[cfg(target_os = "linux")]
fn lower_priority() {
    // SAFETY: setpriority only reads its integer arguments; `who` 0 is the calling thread
    // on Linux (threads are scheduled as tasks with their own niceness).
    let done = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, JOB_NICENESS) };
    if done != 0 {
        tracing::warn!("could not lower the priority of a job thread");
    }
}

#[cfg(not(target_os = "linux"))]
fn lower_priority() {}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn runs_values_and_survives_panics() {
        let pool = ComputePool::new(1).unwrap();
        assert_eq!(pool.run(|| 6 * 7).await.unwrap().unwrap(), 42);
        assert!(pool.run(|| panic!("boom")).await.unwrap().is_err());
        assert_eq!(pool.run(|| "alive").await.unwrap().unwrap(), "alive");
    }

    #[cfg(target_os = "linux")]
    #[tokio::test]
    async fn threads_run_at_the_job_niceness() {
        let pool = ComputePool::new(1).unwrap();
        // SAFETY: getpriority only reads its integer arguments.
        let nice = pool
            .run(|| unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) })
            .await
            .unwrap()
            .unwrap();
        assert_eq!(nice, JOB_NICENESS);
    }
}
