//! `motorgear healthcheck [--url http://127.0.0.1:8080]`: exits 0 when the service's
//! `/healthz` answers 200, 1 otherwise; the Docker image's HEALTHCHECK (it has no curl).
//!
//! Written by hand on a TCP stream: one HTTP/1.1 GET to a plain-HTTP address, where a client
//! crate would bring TLS stacks into the binary for a request that never needs them.

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Arguments of `healthcheck`.
#[derive(clap::Args)]
pub struct HealthcheckArgs {
    /// The service's base URL (plain http).
    #[arg(
        long,
        env = "MOTORGEAR_HEALTHCHECK_URL",
        default_value = "http://127.0.0.1:8080"
    )]
    url: String,
    /// Longest wait for the answer (s).
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS")]
    timeout_seconds: f64,
}

/// Splits `http://host:port[/prefix]` into the address and the path of `/healthz`.
fn target(url: &str) -> Result<(String, String), String> {
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| format!("--url {url:?} must start with http://"))?;
    let (authority, prefix) = match rest.find('/') {
        Some(i) => (&rest[..i], rest[i..].trim_end_matches('/')),
        None => (rest, ""),
    };
    if authority.is_empty() {
        return Err(format!("--url {url:?} has no host"));
    }
    let authority = if authority
        .rsplit(':')
        .next()
        .is_some_and(|p| p.parse::<u16>().is_ok())
        && authority.contains(':')
    {
        authority.to_string()
    } else {
        format!("{authority}:80")
    };
    Ok((authority, format!("{prefix}/healthz")))
}

/// Runs `healthcheck`.
pub fn run(args: HealthcheckArgs) -> Result<(), String> {
    let t = args.timeout_seconds;
    if !(t.is_finite() && t > 0.0 && t <= 3600.0) {
        return Err(format!("--timeout-seconds must be in (0, 3600], got {t}"));
    }
    let timeout = Duration::from_secs_f64(t);
    let (authority, path) = target(&args.url)?;
    let addr = authority
        .to_socket_addrs()
        .map_err(|e| format!("{authority}: {e}"))?
        .next()
        .ok_or_else(|| format!("{authority}: no address"))?;
    let mut stream =
        TcpStream::connect_timeout(&addr, timeout).map_err(|e| format!("{authority}: {e}"))?;
    stream
        .set_read_timeout(Some(timeout))
        .and_then(|_| stream.set_write_timeout(Some(timeout)))
        .map_err(|e| e.to_string())?;
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {authority}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| format!("{authority}: {e}"))?;
    let mut head = Vec::with_capacity(256);
    // The status line is all that is needed; read at most 4 KiB.
    let _ = (&mut stream).take(4096).read_to_end(&mut head);
    let text = String::from_utf8_lossy(&head);
    let status = text.split_whitespace().nth(1).unwrap_or("");
    if status == "200" {
        Ok(())
    } else {
        let line = text.lines().next().unwrap_or("no answer");
        Err(format!("{}{path}: {line}", args.url.trim_end_matches('/')))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets() {
        assert_eq!(
            target("http://127.0.0.1:8080").unwrap(),
            ("127.0.0.1:8080".into(), "/healthz".into())
        );
        assert_eq!(
            target("http://localhost/mg/").unwrap(),
            ("localhost:80".into(), "/mg/healthz".into())
        );
        assert!(target("https://x").is_err());
        assert!(target("http://").is_err());
    }
}
