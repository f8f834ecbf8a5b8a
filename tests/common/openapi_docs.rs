//! The API descriptions the tests check servers against: the public `openapi.yaml`, and the
//! same merged with `tests/openapi-test-jobs.yaml` (the test-only job kinds and their route,
//! which a server has only with `MOTORGEAR_TEST_JOBS=1`, as every [`super::server::Server`]
//! is started).
//!
//! The overlay only adds: a mapping is merged key by key, a list gets the overlay's items
//! appended (an `enum`, an `anyOf`), and a value of `openapi.yaml` that the overlay would
//! replace is a mistake of the overlay, refused with its place.

use serde_json::Value;

/// The text of a file of the repository.
fn text(relative: &str) -> String {
    let path = format!("{}/{relative}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn parse(relative: &str) -> Value {
    serde_yaml::from_str(&text(relative)).unwrap_or_else(|e| panic!("{relative} parses: {e}"))
}

/// The public `openapi.yaml`, as the server serves it.
pub fn public_text() -> String {
    text("openapi.yaml")
}

/// The public `openapi.yaml`.
pub fn public() -> Value {
    parse("openapi.yaml")
}

/// The overlay alone.
pub fn test_jobs_overlay() -> Value {
    parse("tests/openapi-test-jobs.yaml")
}

/// `openapi.yaml` with the overlay merged in: what a server with test jobs serves.
pub fn with_test_jobs() -> Value {
    let mut doc = public();
    merge(&mut doc, &test_jobs_overlay(), "");
    doc
}

/// Merges `add` into `base` (`at`: the JSON pointer of both, for the message).
pub fn merge(base: &mut Value, add: &Value, at: &str) {
    match (base, add) {
        (Value::Object(b), Value::Object(a)) => {
            for (key, value) in a {
                let here = format!("{at}/{key}");
                match b.get_mut(key) {
                    Some(existing) => merge(existing, value, &here),
                    None => {
                        b.insert(key.clone(), value.clone());
                    }
                }
            }
        }
        (Value::Array(b), Value::Array(a)) => b.extend(a.iter().cloned()),
        (b, a) => panic!("the overlay would replace {b} at {at} with {a}"),
    }
}
