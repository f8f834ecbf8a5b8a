//! `openapi.yaml` as a checker of real responses: the status must be declared for the
//! operation, the content type must be one the response declares, and a JSON (or YAML) body
//! must validate against its schema (JSON Schema 2020-12, as OpenAPI 3.1 uses).

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};

use serde_json::{json, Value};

/// The spec, with its compiled schemas.
pub struct Spec {
    doc: Value,
    validators: RefCell<HashMap<String, jsonschema::Validator>>,
    /// The (method, path, status) seen.
    pub seen: RefCell<BTreeSet<(String, String, u16)>>,
}

/// JSON pointer escaping of one token.
fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// A JSON pointer as a URI fragment (percent-encoding what a fragment may not hold).
fn uri_fragment(pointer: &str) -> String {
    let mut out = String::new();
    for b in pointer.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~!$&'()*+,;=:@/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

fn essence(content_type: &str) -> String {
    content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase()
}

impl Spec {
    /// The repository's `openapi.yaml`, as a server without test jobs answers.
    pub fn public() -> Spec {
        Spec::of(super::openapi_docs::public())
    }

    /// `openapi.yaml` with the test-only job kinds merged in, as a server started with
    /// `MOTORGEAR_TEST_JOBS=1` (every [`super::server::Server`]) answers.
    pub fn with_test_jobs() -> Spec {
        Spec::of(super::openapi_docs::with_test_jobs())
    }

    fn of(doc: Value) -> Spec {
        Spec {
            doc,
            validators: RefCell::new(HashMap::new()),
            seen: RefCell::new(BTreeSet::new()),
        }
    }

    /// Every (method, path) the spec declares.
    pub fn operations(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (path, item) in self.doc["paths"].as_object().unwrap() {
            for method in item.as_object().unwrap().keys() {
                if ["get", "post", "put", "patch", "delete"].contains(&method.as_str()) {
                    out.push((method.to_uppercase(), path.clone()));
                }
            }
        }
        out
    }

    /// Follows a `$ref` to a pointer into the document.
    fn deref(&self, pointer: String) -> String {
        match self.doc.pointer(&pointer).and_then(|v| v["$ref"].as_str()) {
            Some(r) => r.trim_start_matches('#').to_string(),
            None => pointer,
        }
    }

    fn validate(&self, schema_pointer: &str, instance: &Value) -> Result<(), String> {
        let mut cache = self.validators.borrow_mut();
        if !cache.contains_key(schema_pointer) {
            let mut root = self.doc.clone();
            root["$ref"] = json!(format!("#{}", uri_fragment(schema_pointer)));
            let v = jsonschema::validator_for(&root)
                .map_err(|e| format!("the schema at {schema_pointer} does not compile: {e}"))?;
            cache.insert(schema_pointer.to_string(), v);
        }
        let validator = &cache[schema_pointer];
        let errors: Vec<String> = validator
            .iter_errors(instance)
            .take(5)
            .map(|e| format!("{} at {}", e, e.instance_path()))
            .collect();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors.join("; "))
        }
    }

    /// Reads a response of `method path` and checks it as [`Spec::check`] does; returns its
    /// status and body.
    pub async fn check_response(
        &self,
        method: &str,
        path: &str,
        r: reqwest::Response,
    ) -> Result<(u16, Vec<u8>), String> {
        let status = r.status().as_u16();
        let ct = r
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string());
        let body = r.bytes().await.map_err(|e| e.to_string())?.to_vec();
        self.check(method, path, status, ct.as_deref(), &body)?;
        Ok((status, body))
    }

    /// Checks one response of `method path` (the path template as in the spec).
    pub fn check(
        &self,
        method: &str,
        path: &str,
        status: u16,
        content_type: Option<&str>,
        body: &[u8],
    ) -> Result<(), String> {
        self.seen
            .borrow_mut()
            .insert((method.to_uppercase(), path.to_string(), status));
        let op = format!("/paths/{}/{}", escape(path), method.to_lowercase());
        if self.doc.pointer(&op).is_none() {
            return Err(format!("{method} {path} is not in openapi.yaml"));
        }
        let declared = format!("{op}/responses/{status}");
        if self.doc.pointer(&declared).is_none() {
            return Err(format!("{method} {path}: status {status} is not declared"));
        }
        let response = self.deref(declared);
        let Some(content) = self
            .doc
            .pointer(&format!("{response}/content"))
            .and_then(Value::as_object)
        else {
            return if body.is_empty() {
                Ok(())
            } else {
                Err(format!(
                    "{method} {path} {status}: a body where none is declared"
                ))
            };
        };
        let got = essence(content_type.unwrap_or(""));
        let Some(key) = content.keys().find(|k| essence(k) == got) else {
            return Err(format!(
                "{method} {path} {status}: content type {got:?} is not declared ({:?})",
                content.keys().collect::<Vec<_>>()
            ));
        };
        let schema = format!("{response}/content/{}/schema", escape(key));
        if self.doc.pointer(&schema).is_none() {
            return Ok(());
        }
        let instance: Value = if got.ends_with("json") {
            serde_json::from_slice(body).map_err(|e| format!("{method} {path} {status}: {e}"))?
        } else if got.ends_with("yaml") {
            serde_yaml::from_slice(body).map_err(|e| format!("{method} {path} {status}: {e}"))?
        } else {
            // Text (CSV, metrics): the schema says `type: string`.
            Value::String(String::from_utf8_lossy(body).into_owned())
        };
        self.validate(&schema, &instance)
            .map_err(|e| format!("{method} {path} {status}: {e}"))
    }
}
