//! Subcommands of the binary.

pub mod analyze;
pub mod campaign;
pub mod frequencies;
pub mod healthcheck;
pub mod mesh_stiffness;
pub mod plots;
pub mod progress_bar;
pub mod simulate;
pub mod torque_speed;

/// Writes `text` and a newline to stdout; a reader that closed the pipe early (`| head`)
/// ends the output quietly instead of a panic.
pub fn emit(text: &str) -> Result<(), String> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(format!("writing to stdout: {e}")),
    }
}
