//! A real `motorgear serve` for the benchmarks that load it: started on a free loopback port
//! with its own data directory and no tokens, logging errors only, killed when dropped.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

pub struct Server {
    pub child: Child,
    pub base: String,
}

impl Server {
    /// Starts the server on `data` with `args`; `configure` may add to the command first
    /// (environment variables).
    pub fn start(data: &Path, args: &[&str], configure: impl FnOnce(&mut Command)) -> Server {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_motorgear"));
        cmd.arg("serve")
            .args(["--listen", "127.0.0.1:0", "--data-dir"])
            .arg(data)
            .args(args)
            .env_remove("MOTORGEAR_TOKENS")
            .env("RUST_LOG", "error")
            .stdout(Stdio::piped());
        configure(&mut cmd);
        let mut child = cmd.spawn().expect("start the server");
        let mut line = String::new();
        BufReader::new(child.stdout.take().expect("stdout"))
            .read_line(&mut line)
            .expect("address");
        let base = line.trim().trim_start_matches("listening on ").to_string();
        Server { child, base }
    }

    /// A field of the process's `/proc/PID/status` in kB (`VmRSS`, `VmHWM`), 0 when it
    /// cannot be read.
    pub fn status_kb(&self, field: &str) -> u64 {
        std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))
            .unwrap_or_default()
            .lines()
            .find(|l| l.starts_with(field))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    }

    /// Open file descriptors of the process.
    pub fn fds(&self) -> usize {
        std::fs::read_dir(format!("/proc/{}/fd", self.child.id()))
            .map(|d| d.count())
            .unwrap_or(0)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The value of the unlabelled-or-labelled sample `name` (as written on its `/metrics` line,
/// labels included) of the server at `base`, 0 when absent.
pub async fn metric(c: &reqwest::Client, base: &str, name: &str) -> i64 {
    let text = c
        .get(format!("{base}/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    text.lines()
        .find(|l| l.split_whitespace().next() == Some(name))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}
