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
//! The page's first script (`boot.js`: the routes, and the first API requests started while
//! `app.js` is still on its way) is put inline into `index.html` where it says
//! [`BOOT_MARKER`], so those requests leave as the document is parsed rather than a round
//! trip later; the page's policy allows that one script by its SHA-256 (`'sha256-…'` in
//! `script-src`), no other inline script.
//!
//! Each answer has an `ETag` (a hash of the file), so a browser revalidates its copy with
//! `If-None-Match` and gets a `304` without the body: it then keeps the script's compiled code
//! from one load of the page to the next, instead of downloading and compiling it again.

use std::sync::OnceLock;

use axum::extract::Path;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use base64::Engine;
use sha2::{Digest, Sha256};

use super::problem::Problem;

/// The page's policy.
pub const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; connect-src 'self'; form-action 'self'; frame-ancestors 'none'; base-uri 'none'";

/// Where `index.html` takes `boot.js` inline.
pub const BOOT_MARKER: &str = "<!-- boot.js -->";

/// The embedded `boot.js`.
const BOOT: &str = include_str!("../../assets/dashboard/boot.js");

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

/// A file as it is served: its body, entity tag and policy.
struct Served {
    body: String,
    etag: String,
    csp: String,
}

impl Served {
    fn of(name: &str, body: String, boot: &str) -> Served {
        if name != "index.html" {
            let etag = etag_of(&body);
            return Served {
                body,
                etag,
                csp: CSP.to_string(),
            };
        }
        let body = body.replacen(BOOT_MARKER, &format!("<script>{boot}</script>"), 1);
        let digest = base64::engine::general_purpose::STANDARD.encode(Sha256::digest(boot));
        let csp = CSP.replacen(
            "script-src 'self'",
            &format!("script-src 'self' 'sha256-{digest}'"),
            1,
        );
        Served {
            etag: etag_of(&body),
            body,
            csp,
        }
    }
}

/// The embedded files as served (assembled once), in the order of [`FILES`].
fn embedded() -> &'static [Served] {
    static SERVED: OnceLock<Vec<Served>> = OnceLock::new();
    SERVED.get_or_init(|| {
        FILES
            .iter()
            .map(|(name, _, body)| Served::of(name, body.to_string(), BOOT))
            .collect()
    })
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
    let content_type = FILES[i].1;
    let from_dir;
    let served = match std::env::var_os("MOTORGEAR_DASHBOARD_DIR") {
        Some(dir) => {
            let read = |n: &str| {
                std::fs::read_to_string(std::path::Path::new(&dir).join(n))
                    .map_err(Problem::internal)
            };
            from_dir = Served::of(name, read(name)?, &read("boot.js")?);
            &from_dir
        }
        None => &embedded()[i],
    };
    let mut resp = if not_modified(request, &served.etag) {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        ([(header::CONTENT_TYPE, content_type)], served.body.clone()).into_response()
    };
    let h = resp.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&served.etag) {
        h.insert(header::ETAG, v);
    }
    if let Ok(v) = HeaderValue::from_str(&served.csp) {
        h.insert(header::CONTENT_SECURITY_POLICY, v);
    }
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

    #[test]
    fn the_first_script_is_inline_and_allowed_by_its_hash_alone() {
        assert!(
            !BOOT.contains("</script"),
            "boot.js would end its inline element"
        );
        let page = &embedded()[0];
        assert!(!page.body.contains(BOOT_MARKER));
        let start = page.body.find("<script>").expect("the inline script") + "<script>".len();
        let end = start + page.body[start..].find("</script>").unwrap();
        assert_eq!(&page.body[start..end], BOOT);
        let digest = base64::engine::general_purpose::STANDARD.encode(Sha256::digest(BOOT));
        assert!(page
            .csp
            .contains(&format!("script-src 'self' 'sha256-{digest}';")));
        assert_eq!(page.csp.replace(&format!(" 'sha256-{digest}'"), ""), CSP);
        assert_eq!(
            page.body.matches("<script").count(),
            2,
            "boot inline, app.js"
        );
        // The other files keep the policy without the hash.
        assert_eq!(embedded()[1].csp, CSP);
    }
}
