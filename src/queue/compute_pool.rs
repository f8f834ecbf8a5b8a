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

/// How a computation handed to the pool ended.
#[derive(Debug, PartialEq)]
pub enum Answer<T> {
    /// It returned this value.
    Value(T),
    /// It panicked (the panic's message; the thread lives on).
    Panicked(String),
    /// Its thread went away before answering (only at process exit).
    Stopped,
}

/// The message of a caught panic (`panic!` with a literal or a formatted string).
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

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
    ) -> Answer<T> {
        let (reply, answer) = oneshot::channel();
        let task: Task = Box::new(move || {
            let caught = std::panic::catch_unwind(AssertUnwindSafe(f));
            // The receiver is gone only when the worker that asked was dropped (the runtime
            // shutting down): then nobody is left to tell.
            let _ = reply.send(caught.map_err(|p| panic_message(&*p)));
        });
        if self.tasks.send(task).is_err() {
            return Answer::Stopped;
        }
        match answer.await {
            Ok(Ok(value)) => Answer::Value(value),
            Ok(Err(message)) => Answer::Panicked(message),
            Err(_) => Answer::Stopped,
        }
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
        assert_eq!(pool.run(|| 6 * 7).await, Answer::Value(42));
        assert_eq!(
            pool.run(|| -> i32 { panic!("boom") }).await,
            Answer::Panicked("boom".into())
        );
        let n = 3;
        assert_eq!(
            pool.run(move || -> i32 { panic!("boom {n}") }).await,
            Answer::Panicked("boom 3".into())
        );
        assert_eq!(pool.run(|| "alive").await, Answer::Value("alive"));
    }

    #[cfg(target_os = "linux")]
    #[tokio::test]
    async fn threads_run_at_the_job_niceness() {
        let pool = ComputePool::new(1).unwrap();
        // SAFETY: getpriority only reads its integer arguments.
        let nice = pool
            .run(|| unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) })
            .await;
        assert_eq!(nice, Answer::Value(JOB_NICENESS));
    }
}
