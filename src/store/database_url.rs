//! [`DatabaseUrl`]: which database the store opens, parsed from a URL: `sqlite://PATH` (or
//! `sqlite:PATH`) for a SQLite file, `postgres://…` (or `postgresql://…`) for PostgreSQL.
//! A password in a URL is never shown: every message and `Display`/`Debug` masks it.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// What a database URL may look like, for messages.
const ACCEPTED: &str = "expected sqlite://PATH or sqlite:PATH (a SQLite file, relative or absolute), or postgres://[USER[:PASSWORD]@]HOST[:PORT]/DATABASE (postgresql:// too)";

/// A database to open.
#[derive(Clone, PartialEq, Eq)]
pub enum DatabaseUrl {
    /// A SQLite database file (created if missing).
    Sqlite(PathBuf),
    /// A PostgreSQL database.
    Postgres(PostgresUrl),
}

/// A PostgreSQL URL, checked by the driver's parser; shown with its password masked.
#[derive(Clone, PartialEq, Eq)]
pub struct PostgresUrl(String);

impl PostgresUrl {
    /// The URL as given (password included): for the driver only.
    pub(crate) fn expose(&self) -> &str {
        &self.0
    }
}

/// A database URL that cannot be used: what was given (password masked) and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid database URL `{given}`: {reason}; {ACCEPTED}")]
pub struct DatabaseUrlError {
    /// The URL, its password masked.
    pub given: String,
    /// What is wrong with it.
    pub reason: String,
}

impl FromStr for DatabaseUrl {
    type Err = DatabaseUrlError;

    fn from_str(s: &str) -> Result<DatabaseUrl, DatabaseUrlError> {
        let refuse = |reason: &str| DatabaseUrlError {
            given: mask(s),
            reason: reason.to_string(),
        };
        let Some((scheme, rest)) = s.split_once(':') else {
            return Err(refuse(if s.is_empty() {
                "it is empty"
            } else {
                "it has no scheme (for a SQLite file write sqlite://PATH)"
            }));
        };
        match scheme.to_ascii_lowercase().as_str() {
            "sqlite" => sqlite_path(rest).map_err(refuse),
            "postgres" | "postgresql" => {
                if !rest.starts_with("//") {
                    return Err(refuse("a PostgreSQL URL starts with postgres://"));
                }
                match sqlx::postgres::PgConnectOptions::from_str(s) {
                    Ok(_) => Ok(DatabaseUrl::Postgres(PostgresUrl(s.to_string()))),
                    Err(e) => Err(refuse(&e.to_string())),
                }
            }
            _ => Err(refuse(&format!("the scheme `{scheme}` is not supported"))),
        }
    }
}

/// The path of a `sqlite:` URL (what follows the scheme's colon).
fn sqlite_path(rest: &str) -> Result<DatabaseUrl, &'static str> {
    let path = rest.strip_prefix("//").unwrap_or(rest);
    if path.is_empty() {
        return Err("it names no file");
    }
    if path.contains('?') {
        return Err("SQLite URL options (`?…`) are not accepted: the store sets its own");
    }
    if path == ":memory:" {
        return Err("an in-memory SQLite database cannot be shared by the store's connections");
    }
    Ok(DatabaseUrl::Sqlite(PathBuf::from(path)))
}

/// The URL with the password of its user information (`user:PASSWORD@`) and any
/// `password=` query parameter replaced by `***`.
fn mask(url: &str) -> String {
    let mut out = url.to_string();
    if let Some(start) = url.find("://").map(|i| i + 3) {
        let end = url[start..]
            .find(['/', '?', '#'])
            .map_or(url.len(), |i| start + i);
        if let Some(at) = url[start..end].rfind('@').map(|i| start + i) {
            if let Some(colon) = url[start..at].find(':').map(|i| start + i) {
                out = format!("{}***{}", &url[..=colon], &url[at..]);
            }
        }
    } else if let (Some(colon), Some(at)) = (url.find(':'), url.rfind('@')) {
        // No `//`: whatever stands between the scheme and the last `@` may be a password.
        if colon < at {
            out = format!("{}***{}", &url[..=colon], &url[at..]);
        }
    }
    if let Some((head, query)) = out.clone().split_once('?') {
        let params: Vec<String> = query
            .split('&')
            .map(|p| match p.split_once('=') {
                Some((k, _)) if k.eq_ignore_ascii_case("password") => format!("{k}=***"),
                _ => p.to_string(),
            })
            .collect();
        out = format!("{head}?{}", params.join("&"));
    }
    out
}

impl fmt::Display for DatabaseUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DatabaseUrl::Sqlite(path) => write!(f, "sqlite://{}", path.display()),
            DatabaseUrl::Postgres(url) => write!(f, "{url}"),
        }
    }
}

impl fmt::Debug for DatabaseUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "DatabaseUrl({self})")
    }
}

impl fmt::Display for PostgresUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&mask(&self.0))
    }
}

impl fmt::Debug for PostgresUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PostgresUrl({self})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<DatabaseUrl, DatabaseUrlError> {
        s.parse()
    }

    #[test]
    fn sqlite_urls_name_a_relative_or_absolute_file() {
        for (url, path) in [
            ("sqlite://data/motorgear.db", "data/motorgear.db"),
            ("sqlite:///var/lib/m.db", "/var/lib/m.db"),
            ("sqlite:m.db", "m.db"),
            ("sqlite:/abs/m.db", "/abs/m.db"),
            ("SQLite://m.db", "m.db"),
        ] {
            assert_eq!(parse(url), Ok(DatabaseUrl::Sqlite(path.into())), "{url}");
        }
        assert_eq!(
            parse("sqlite://data/m.db").unwrap().to_string(),
            "sqlite://data/m.db"
        );
    }

    #[test]
    fn postgres_urls_are_checked_and_shown_without_their_password() {
        for url in [
            "postgres://motor:s3cret@db.example:5433/gear",
            "postgresql://motor:s3cret@db.example/gear?sslmode=disable",
        ] {
            let parsed = parse(url).unwrap();
            let DatabaseUrl::Postgres(pg) = &parsed else {
                panic!("{url} is not PostgreSQL")
            };
            assert_eq!(pg.expose(), url);
            for shown in [parsed.to_string(), format!("{parsed:?}")] {
                assert!(!shown.contains("s3cret"), "{shown}");
                assert!(shown.contains("motor:***@db.example"), "{shown}");
            }
        }
        let bare = parse("postgres://localhost/gear").unwrap();
        assert_eq!(bare.to_string(), "postgres://localhost/gear");
    }

    #[test]
    fn anything_else_is_refused_saying_what_was_given_and_what_is_accepted() {
        for (url, why) in [
            (
                "mysql://root:hunter2@h/db",
                "the scheme `mysql` is not supported",
            ),
            ("data/m.db", "it has no scheme"),
            ("", "it is empty"),
            ("sqlite://", "it names no file"),
            ("sqlite://m.db?mode=ro", "options"),
            ("sqlite::memory:", "in-memory"),
            ("postgres:db", "starts with postgres://"),
            ("postgres://u:hunter2@h:notaport/db", "port"),
        ] {
            let e = parse(url).unwrap_err();
            let text = e.to_string();
            assert!(text.contains(why), "{url}: {text}");
            assert!(text.contains("expected sqlite://PATH"), "{url}: {text}");
            assert!(text.contains("postgres://[USER"), "{url}: {text}");
            assert!(!text.contains("hunter2"), "{url}: {text}");
            assert_eq!(e.given, mask(url));
        }
        let e = parse("postgres://u:hunter2@h:notaport/db").unwrap_err();
        assert_eq!(e.given, "postgres://u:***@h:notaport/db");
    }

    #[test]
    fn masking_covers_user_information_and_password_parameters() {
        assert_eq!(mask("postgres://u:p@h/d"), "postgres://u:***@h/d");
        assert_eq!(mask("postgres://u@h/d"), "postgres://u@h/d");
        assert_eq!(
            mask("postgres://h/d?user=u&password=p&sslmode=disable"),
            "postgres://h/d?user=u&password=***&sslmode=disable"
        );
        assert_eq!(mask("postgres://u:p:q@x@h/d"), "postgres://u:***@h/d");
        assert_eq!(mask("user:secret@host"), "user:***@host");
    }
}
