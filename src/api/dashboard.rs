//! The dashboard: plain HTML, CSS and JavaScript embedded in the binary (`assets/dashboard`),
//! served at `/` and `/ui/{file}`, working offline (no CDN, nothing built at `cargo build`).
//! The page calls the API with the token the user gives it (kept in the tab's session
//! storage, sent as `Authorization: Bearer`), so the page itself needs none.
//!
//! Every answer carries a strict `Content-Security-Policy` (scripts, styles, requests only
//! from this origin, no inline script or style, images from here or the page's own blob
//! URLs), `X-Content-Type-Options: nosniff` and no referrer. With
//! `MOTORGEAR_DASHBOARD_DIR=assets/dashboard` the files are read from that directory at each
//! request instead, so they can be edited without rebuilding.
//!
//! Each answer has an `ETag` (a hash of the file), so a browser revalidates its copy with
//! `If-None-Match` and gets a `304` without the body: it then keeps the script's compiled code
//! from one load of the page to the next, instead of downloading and compiling it again.

use std::sync::OnceLock;

use axum::extract::Path;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};

use super::problem::Problem;

/// The page's policy.
pub const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; connect-src 'self'; form-action 'self'; frame-ancestors 'none'; base-uri 'none'";

/// The embedded files: name, content type, content.
const FILES: [(&str, &str, &str); 3] = [
    (
        "index.html",
        "text/html; charset=utf-8",
        include_str!("../../assets/dashboard/index.html"),
    ),
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_str!("../../assets/dashboard/app.js"),
    ),
    (
        "style.css",
        "text/css; charset=utf-8",
        include_str!("../../assets/dashboard/style.css"),
    ),
];

/// A strong entity tag of a file's content: the first 128 bits of its SHA-256, in hex.
fn etag_of(body: &str) -> String {
    let digest = Sha256::digest(body.as_bytes());
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!("\"{hex}\"")
}

/// The entity tags of the embedded files (computed once), in the order of [`FILES`].
fn embedded_etags() -> &'static [String] {
    static TAGS: OnceLock<Vec<String>> = OnceLock::new();
    TAGS.get_or_init(|| FILES.iter().map(|(_, _, body)| etag_of(body)).collect())
}

/// Whether `If-None-Match` names `etag` (or is `*`).
fn not_modified(request: &HeaderMap, etag: &str) -> bool {
    request
        .get_all(header::IF_NONE_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(|t| t.trim().trim_start_matches("W/"))
        .any(|t| t == etag || t == "*")
}

fn serve(name: &str, request: &HeaderMap) -> Result<Response, Problem> {
    let i = FILES
        .iter()
        .position(|(n, _, _)| *n == name)
        .ok_or_else(|| Problem::not_found(format!("no dashboard file {name:?}")))?;
    let (_, content_type, embedded) = FILES[i];
    let (body, etag): (String, String) = match std::env::var_os("MOTORGEAR_DASHBOARD_DIR") {
        Some(dir) => {
            let body = std::fs::read_to_string(std::path::Path::new(&dir).join(name))
                .map_err(Problem::internal)?;
            let etag = etag_of(&body);
            (body, etag)
        }
        None => (embedded.to_string(), embedded_etags()[i].clone()),
    };
    let mut resp = if not_modified(request, &etag) {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        ([(header::CONTENT_TYPE, content_type)], body).into_response()
    };
    let h = resp.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&etag) {
        h.insert(header::ETAG, v);
    }
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CSP),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    Ok(resp)
}

/// `GET /`: the page.
pub async fn index(request: HeaderMap) -> Result<Response, Problem> {
    serve("index.html", &request)
}

/// `GET /ui/{file}`: its script and style.
pub async fn file(Path(name): Path<String>, request: HeaderMap) -> Result<Response, Problem> {
    if name == "index.html" {
        return Err(Problem::not_found("the page is at /"));
    }
    serve(&name, &request)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn revalidation_by_entity_tag() {
        let tag = etag_of("body");
        assert_eq!(tag.len(), 34);
        assert_ne!(tag, etag_of("body2"));
        let mut h = HeaderMap::new();
        assert!(!not_modified(&h, &tag));
        h.insert(header::IF_NONE_MATCH, HeaderValue::from_static("\"other\""));
        assert!(!not_modified(&h, &tag));
        h.append(
            header::IF_NONE_MATCH,
            HeaderValue::from_str(&format!("\"x\", W/{tag}")).unwrap(),
        );
        assert!(not_modified(&h, &tag));
        let r = serve("app.js", &h).unwrap();
        assert_eq!(r.status(), StatusCode::OK);
        let etag = r.headers()[header::ETAG].to_str().unwrap().to_string();
        h.insert(header::IF_NONE_MATCH, HeaderValue::from_str(&etag).unwrap());
        let r = serve("app.js", &h).unwrap();
        assert_eq!(r.status(), StatusCode::NOT_MODIFIED);
        assert_eq!(r.headers()[header::CONTENT_SECURITY_POLICY], CSP);
    }
}
