//! The README's quick start gives the output it shows: each `console` block's `$ ` commands
//! run in bash (the service's address replaced by a test server's, `cargo run --release -q --`
//! by the binary under test) and their output compared line by line with the README's.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::server::{client, get_json, Server};

/// One `$ ` command and the output shown under it.
struct Step {
    command: String,
    output: Vec<String>,
}

/// The `console` blocks of a Markdown text, each a list of steps.
fn console_blocks(md: &str) -> Vec<Vec<Step>> {
    let mut blocks = Vec::new();
    let mut current: Option<Vec<Step>> = None;
    for line in md.lines() {
        match (&mut current, line.trim_end()) {
            (None, "```console") => current = Some(Vec::new()),
            (Some(_), "```") => blocks.push(current.take().unwrap()),
            (Some(steps), l) => match l.strip_prefix("$ ") {
                Some(cmd) => steps.push(Step {
                    command: cmd.to_string(),
                    output: Vec::new(),
                }),
                None => steps
                    .last_mut()
                    .expect("output before any command")
                    .output
                    .push(l.to_string()),
            },
            (None, _) => {}
        }
    }
    blocks
}

/// Runs a block's steps in one bash process (variables carry over) from `dir`, each step's
/// output separated by a marker; returns each step's output lines.
fn run_block(steps: &[Step], dir: &Path, base: &str) -> Vec<Vec<String>> {
    const MARK: &str = "@@readme-step@@";
    let bin = env!("CARGO_BIN_EXE_motorgear");
    let mut script = String::from("set -e\n");
    for s in steps {
        let cmd = s
            .command
            .replace("http://127.0.0.1:8080", base)
            .replace("cargo run --release -q --", bin);
        script.push_str(&cmd);
        script.push('\n');
        script.push_str(&format!("echo {MARK}\n"));
    }
    let out = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(dir)
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{script}\nfailed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
        .split(&format!("{MARK}\n"))
        .map(|chunk| chunk.lines().map(str::to_string).collect())
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_quick_start_gives_the_output_it_shows() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let md = std::fs::read_to_string(root.join("README.md")).unwrap();
    let blocks = console_blocks(&md);
    assert_eq!(blocks.len(), 3, "uploads, the trend, the CLI");
    // A scratch directory that sees the repository's tests/data as the README's paths do.
    let work = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(root.join("tests"), work.path().join("tests")).unwrap();
    let data = tempfile::tempdir().unwrap();
    let s = Server::start(data.path(), &[], &[]);
    let c = client();
    for (i, block) in blocks.iter().enumerate() {
        if i == 1 {
            // The README says the analyses take well under a second: wait for them.
            let start = Instant::now();
            loop {
                let busy = get_json(&c, &s.url("/v1/jobs?state=queued")).await["jobs"]
                    .as_array()
                    .unwrap()
                    .len()
                    + get_json(&c, &s.url("/v1/jobs?state=running")).await["jobs"]
                        .as_array()
                        .unwrap()
                        .len();
                if busy == 0 {
                    break;
                }
                assert!(start.elapsed() < Duration::from_secs(60));
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        }
        let got = run_block(block, work.path(), &s.url(""));
        for (step, out) in block.iter().zip(&got) {
            assert_eq!(
                out, &step.output,
                "the README's `{}` shows other output",
                step.command
            );
        }
    }
}
