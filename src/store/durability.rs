//! How durable a commit is, as the `serve` command asks for it; each backend maps it to its
//! own setting (SQLite: `synchronous`; PostgreSQL: `synchronous_commit`).

/// Durability of commits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Durability {
    /// `synchronous=FULL` (PostgreSQL: `synchronous_commit=on`): a commit survives power
    /// loss (the default).
    Full,
    /// `synchronous=NORMAL` (PostgreSQL: `synchronous_commit=off`): the last commits may be
    /// lost on power loss (PostgreSQL: on a crash of the server too), never on a crash of
    /// the process.
    Normal,
}
