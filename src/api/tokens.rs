//! Bearer tokens with read and write scopes, from `MOTORGEAR_TOKENS="write:S1,read:S2"`.
//! A write token may also read.
//!
//! Tokens are kept and compared as SHA-256 digests, in constant time over every configured
//! token: neither the length of a guess nor how many of its bytes match changes the time
//! the comparison takes.

use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

/// A token's scope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// GET requests.
    Read,
    /// Everything.
    Write,
}

/// Configured tokens (their digests).
#[derive(Debug, Clone, Default)]
pub struct Tokens(Vec<(Scope, [u8; 32])>);

fn digest(token: &str) -> [u8; 32] {
    Sha256::digest(token.as_bytes()).into()
}

impl Tokens {
    /// Parses `scope:token,scope:token`.
    pub fn parse(spec: &str) -> Result<Tokens, String> {
        let mut out = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (scope, token) = item
                .split_once(':')
                .ok_or_else(|| format!("token entry {item:?} is not scope:token"))?;
            let scope = match scope.trim() {
                "read" => Scope::Read,
                "write" => Scope::Write,
                other => return Err(format!("unknown token scope {other:?} (read or write)")),
            };
            let token = token.trim();
            if token.len() < 8 {
                return Err("tokens must be at least 8 characters".into());
            }
            out.push((scope, digest(token)));
        }
        Ok(Tokens(out))
    }

    /// Whether any token is configured.
    pub fn enabled(&self) -> bool {
        !self.0.is_empty()
    }

    pub fn scope_of(&self, token: &str) -> Option<Scope> {
        let given = digest(token);
        // Every entry is compared, whatever matched before.
        let mut read = subtle::Choice::from(0);
        let mut write = subtle::Choice::from(0);
        for (scope, d) in &self.0 {
            let same = d.ct_eq(&given);
            match scope {
                Scope::Read => read |= same,
                Scope::Write => write |= same,
            }
        }
        if bool::from(write) {
            Some(Scope::Write)
        } else if bool::from(read) {
            Some(Scope::Read)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_scopes() {
        let t = Tokens::parse("write:abcdefgh1, read:ijklmnop2").unwrap();
        assert_eq!(t.scope_of("abcdefgh1"), Some(Scope::Write));
        assert_eq!(t.scope_of("ijklmnop2"), Some(Scope::Read));
        assert_eq!(t.scope_of("nope"), None);
        assert!(Tokens::parse("admin:abcdefgh1").is_err());
        assert!(Tokens::parse("write:short").is_err());
        assert!(Tokens::parse("justatoken").is_err());
        assert!(!Tokens::parse("").unwrap().enabled());
        // The same secret with both scopes is a write token.
        let t = Tokens::parse("read:samesecret,write:samesecret").unwrap();
        assert_eq!(t.scope_of("samesecret"), Some(Scope::Write));
        assert_eq!(t.scope_of("samesecre"), None);
        assert_eq!(t.scope_of(""), None);
    }
}
