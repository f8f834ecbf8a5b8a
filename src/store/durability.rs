//! How durable a commit is, as the `serve` command asks for it; each backend maps it to its
//! own setting (SQLite: `synchronous`).

/// Durability of commits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Durability {
    /// `synchronous=FULL`: a commit survives power loss (the default).
    Full,
    /// `synchronous=NORMAL`: the last commits may be lost on power loss (never on a crash
    /// of the process).
    Normal,
}
