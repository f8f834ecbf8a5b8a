//! The Docker image's recipe, checked without a Docker engine: the build stage copies every
//! file the crate embeds at compile time (a missing one fails only at `docker build`), the
//! dependency layer comes before the sources, and the HEALTHCHECK runs the binary's own
//! `healthcheck` subcommand (the image has no curl), which exists.

use std::path::Path;

fn read(p: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(p)).unwrap()
}

/// The paths `include_str!`/`include_bytes!` name under `src/`, relative to the crate root.
fn embedded(dir: &Path, out: &mut Vec<String>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            embedded(&p, out);
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap_or_default();
        for part in text.split("include_").skip(1) {
            let Some(rest) = part
                .strip_prefix("str!(\"")
                .or_else(|| part.strip_prefix("bytes!(\""))
            else {
                continue;
            };
            let rel = &rest[..rest.find('"').unwrap()];
            let full = p.parent().unwrap().join(rel);
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            let canon = full.canonicalize().unwrap();
            let inside = canon.strip_prefix(root.canonicalize().unwrap()).unwrap();
            out.push(inside.to_string_lossy().into_owned());
        }
    }
}

#[test]
fn the_image_copies_what_the_build_embeds_and_checks_its_health() {
    let docker = read("docker/Dockerfile");
    let copied: Vec<&str> = docker
        .lines()
        .filter_map(|l| l.strip_prefix("COPY "))
        .filter(|l| !l.starts_with("--from"))
        .flat_map(|l| {
            let parts: Vec<&str> = l.split_whitespace().collect();
            parts[..parts.len() - 1].to_vec()
        })
        .collect();
    let mut files = Vec::new();
    embedded(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    assert!(files.iter().any(|f| f.starts_with("assets/")), "{files:?}");
    for f in files.iter().map(String::as_str).chain(["migrations/0001"]) {
        let top = f.split('/').next().unwrap();
        assert!(
            copied
                .iter()
                .any(|c| c.trim_end_matches('/') == top || *c == f),
            "the Dockerfile does not copy {f} (copies {copied:?})"
        );
    }
    let deps = docker.find("COPY Cargo.toml Cargo.lock").unwrap();
    let sources = docker.find("COPY src ").unwrap();
    assert!(deps < sources, "dependencies are built in an earlier layer");
    let health = docker
        .lines()
        .skip_while(|l| !l.starts_with("HEALTHCHECK"))
        .take(2)
        .collect::<String>();
    assert!(health.contains("\"healthcheck\""), "{health}");
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_motorgear"))
        .args(["healthcheck", "--help"])
        .output()
        .unwrap();
    assert!(help.status.success());
    let ignore = read(".dockerignore");
    assert!(ignore.lines().any(|l| l.trim() == "target"));
}
