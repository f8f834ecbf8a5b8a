//! Progress on stderr for the long commands (`campaign`, `simulate`, large `analyze` runs):
//! an `indicatif` bar behind the library's [`Progress`] trait, drawn only when stderr is a
//! terminal, so piped and logged runs stay silent.

use std::io::IsTerminal;

use motorgear::progress::{Progress, Silent};

/// Inputs above this total size (bytes) get a bar in `analyze`.
const LARGE_ANALYSIS_BYTES: u64 = 32 << 20;

/// Steps of the bar (the fraction is reported in [0, 1]).
const STEPS: u64 = 1000;

/// A bar on a terminal, or nothing.
pub struct ProgressBar(Option<Bar>);

struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn report(&self, fraction: f64, phrase: &str) {
        self.0
            .set_position((fraction.clamp(0.0, 1.0) * STEPS as f64) as u64);
        self.0.set_message(phrase.to_string());
    }
}

impl ProgressBar {
    /// A bar titled `what` when stderr is a terminal.
    pub fn start(what: &str) -> ProgressBar {
        if !std::io::stderr().is_terminal() {
            return ProgressBar(None);
        }
        let bar = indicatif::ProgressBar::new(STEPS);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {bar:32} {percent:>3}% {msg}",
        ) {
            bar.set_style(style);
        }
        bar.set_prefix(what.to_string());
        ProgressBar(Some(Bar(bar)))
    }

    /// What the computation reports to.
    pub fn progress(&self) -> &dyn Progress {
        match &self.0 {
            Some(bar) => bar,
            None => &Silent,
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(Bar(bar)) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

/// A bar for `analyze` when its files are large together.
pub fn for_files(files: &[String]) -> ProgressBar {
    let total: u64 = files
        .iter()
        .filter_map(|f| std::fs::metadata(f).ok())
        .map(|m| m.len())
        .sum();
    if total >= LARGE_ANALYSIS_BYTES {
        ProgressBar::start("analyze")
    } else {
        ProgressBar(None)
    }
}
