//! The layers of `src/` as its `use` lines state them: no two modules import each other,
//! `gear` and `motor` are pure physics, and `diagnostics` knows nothing of the service.
//!
//! A small parser reads the `use crate::…`, `use super::…`, `use self::…` (and `use child::…`
//! of a module's own children) lines of every file under `src/` (not the binary's
//! `main.rs`), up to its `#[cfg(test)] mod tests`. Each imported path is resolved to the
//! deepest module it names (`crate::a::b::{c, d}`: `a::b`, or `a::b::c` where `c` is a
//! module). The rules:
//!
//! - **No circles.** An import of `x::y` by `a::b` is lifted to the two modules under their
//!   nearest common parent (`a` imports `x`; `a::b` imports `a::c` stays as it is). Two
//!   modules under the same parent may not import each other both ways, nor may a module
//!   and its child (a parent that names `child::handler` while the child imports the
//!   parent's `State`): a child imports its siblings instead. Besides the `use` lines, the
//!   paths the code names (`jobs::list`, `crate::store::now_ms()`) count as imports. Known
//!   circles are in [`ALLOWED_CIRCLES`].
//! - **`gear` and `motor`** import nothing outside themselves but `crate::progress` and
//!   `crate::field_error`.
//! - **`diagnostics`** imports nothing of the layers above it (api, jobs, queue, store,
//!   serve, cli, scenario).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Circles that are known and kept, each as (module, module, reason). Any other fails the
/// test, and so does an entry here that is no longer a circle. There is none: a parent
/// module's file declares its children and re-exports them, and the items its children share
/// live in a child of their own (`ingest::options`, `jobs::kind`, `plot::size`,
/// `data_dir::layout`, ...).
const ALLOWED_CIRCLES: &[(&str, &str, &str)] = &[];

/// What `gear` and `motor` may import outside themselves.
const PHYSICS_MAY_USE: [&str; 2] = ["progress", "field_error"];

/// The layers `diagnostics` may not import.
const ABOVE_DIAGNOSTICS: [&str; 7] = ["api", "jobs", "queue", "store", "serve", "cli", "scenario"];

/// A module path, `""` for the crate root.
type Module = String;

/// The module path of a file under `src/` (`a/b.rs`, `a/b/mod.rs`: `a::b`; `lib.rs`: root).
fn module_of(relative: &Path) -> Option<Module> {
    let parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let (last, dirs) = parts.split_last()?;
    let stem = last.strip_suffix(".rs")?;
    let mut segments: Vec<&str> = dirs.iter().map(String::as_str).collect();
    match (dirs.is_empty(), stem) {
        (true, "lib") => {}
        (true, "main") => return None,
        (_, "mod") => {}
        // A test module in its own file (`#[cfg(test)] mod tests;`).
        (_, "tests") => return None,
        _ => segments.push(stem),
    }
    Some(segments.join("::"))
}

fn parent(m: &str) -> Option<&str> {
    if m.is_empty() {
        None
    } else {
        Some(m.rsplit_once("::").map_or("", |(p, _)| p))
    }
}

fn join(base: &str, segment: &str) -> Module {
    if base.is_empty() {
        segment.to_string()
    } else {
        format!("{base}::{segment}")
    }
}

/// Whether `m` is `ancestor` or inside it.
fn within(m: &str, ancestor: &str) -> bool {
    ancestor.is_empty() || m == ancestor || m.starts_with(&format!("{ancestor}::"))
}

/// The text of a file up to its test module.
fn product_part(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim() == "#[cfg(test)]" {
            let next = lines[i + 1..]
                .iter()
                .map(|l| l.trim())
                .find(|l| !l.is_empty());
            if next.is_some_and(|l| l.starts_with("mod tests")) {
                break;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The `use` declarations of a text, each as its tree (`a::b::{c, d::e}`), and the names of
/// the child modules it declares (`mod x;`).
fn declarations(text: &str) -> (Vec<String>, Vec<String>) {
    let mut uses = Vec::new();
    let mut mods = Vec::new();
    let mut pending: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        if let Some(p) = pending.as_mut() {
            p.push_str(t);
            if t.ends_with(';') {
                uses.push(pending.take().unwrap());
            }
            continue;
        }
        let t = t
            .strip_prefix("pub(crate) ")
            .or_else(|| t.strip_prefix("pub(super) "))
            .or_else(|| t.strip_prefix("pub "))
            .unwrap_or(t);
        if let Some(rest) = t.strip_prefix("use ") {
            if rest.ends_with(';') {
                uses.push(rest.to_string());
            } else {
                pending = Some(rest.to_string());
            }
        } else if let Some(name) = t.strip_prefix("mod ").and_then(|r| r.strip_suffix(';')) {
            mods.push(name.trim().to_string());
        }
    }
    let uses = uses
        .into_iter()
        .map(|u| normalize(u.trim_end_matches(';')))
        .collect();
    (uses, mods)
}

/// A use tree on one line, single spaces only where they separate words (`W as V`).
fn normalize(tree: &str) -> String {
    let words = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut out = String::new();
    for c in words.chars() {
        if c == ' ' && out.ends_with(|p| "{},:".contains(p)) {
            continue;
        }
        if "{},:".contains(c) && out.ends_with(' ') {
            out.pop();
        }
        out.push(c);
    }
    out
}

/// The paths of a use tree (`a::{b, c::{d, self}}`: `a::b`, `a::c::d`, `a::c`), renames
/// and globs dropped.
fn expand(tree: &str) -> Vec<Vec<String>> {
    fn split_top(s: &str) -> Vec<&str> {
        let (mut depth, mut start, mut out) = (0, 0, Vec::new());
        for (i, c) in s.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    out.push(&s[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        out.push(&s[start..]);
        out.into_iter().filter(|p| !p.is_empty()).collect()
    }
    let mut out = Vec::new();
    match tree.find('{') {
        Some(open) => {
            let prefix: Vec<String> = tree[..open]
                .trim_end_matches("::")
                .split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect();
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            for part in split_top(inner) {
                for rest in expand(part) {
                    let mut p = prefix.clone();
                    p.extend(rest.into_iter().filter(|s| s != "self"));
                    out.push(p);
                }
            }
        }
        None => out.push(
            tree.split(" as ")
                .next()
                .unwrap_or(tree)
                .split("::")
                .filter(|s| !s.is_empty() && *s != "*")
                .map(str::to_string)
                .collect(),
        ),
    }
    out
}

/// An import of `to` by `from` (the deepest module the path names), as written in `tree`.
#[derive(Debug, Clone)]
struct Edge {
    from: Module,
    to: Module,
    tree: String,
}

/// The deepest module that `path` (as written in module `m`) names, or None for another
/// crate's path.
fn resolve(m: &str, path: &[String], modules: &BTreeSet<&str>) -> Option<Module> {
    let (first, rest) = path.split_first()?;
    let (mut base, rest): (Module, &[String]) = match first.as_str() {
        "crate" => (String::new(), rest),
        "self" => (m.to_string(), rest),
        "super" => {
            let mut base = parent(m).unwrap_or("").to_string();
            let mut rest = rest;
            while rest.first().is_some_and(|s| s == "super") {
                base = parent(&base).unwrap_or("").to_string();
                rest = &rest[1..];
            }
            (base, rest)
        }
        child if modules.contains(join(m, child).as_str()) => (m.to_string(), path),
        _ => return None, // another crate (std, axum, ...)
    };
    for segment in rest {
        let next = join(&base, segment);
        if !modules.contains(next.as_str()) {
            break;
        }
        base = next;
    }
    Some(base)
}

/// The paths the code of a text names outside its `use` lines (`jobs::list`,
/// `crate::store::now_ms()`, `super::tokens::Tokens`), comments and strings left out.
fn code_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("//") || t.starts_with("use ") || t.contains(" use ") {
            continue;
        }
        let code = t.split("//").next().unwrap_or(t);
        let mut in_string = false;
        let mut chunk = String::new();
        let mut preceded_by_colon_or_dot = false;
        for c in code.chars().chain(std::iter::once(' ')) {
            if c == '"' {
                in_string = !in_string;
            }
            if !in_string && (c.is_alphanumeric() || c == '_' || c == ':') {
                chunk.push(c);
                continue;
            }
            if chunk.contains("::") && !chunk.starts_with(':') && !preceded_by_colon_or_dot {
                out.push(
                    chunk
                        .trim_end_matches(':')
                        .split("::")
                        .map(str::to_string)
                        .collect(),
                );
            }
            preceded_by_colon_or_dot = c == '.';
            chunk.clear();
        }
    }
    out
}

/// The imports of every module (its `use` lines and the paths its code names); `files` maps
/// each module to its source text.
fn edges(files: &BTreeMap<Module, String>) -> Vec<Edge> {
    let modules: BTreeSet<&str> = files.keys().map(String::as_str).collect();
    let mut out = Vec::new();
    for (m, text) in files {
        let text = product_part(text);
        let (uses, _) = declarations(&text);
        let named = uses
            .iter()
            .flat_map(|tree| expand(tree).into_iter().map(move |p| (p, tree.clone())))
            .chain(code_paths(&text).into_iter().map(|p| {
                let written = p.join("::");
                (p, written)
            }));
        for (path, tree) in named {
            if let Some(to) = resolve(m, &path, &modules) {
                if to != *m {
                    out.push(Edge {
                        from: m.clone(),
                        to,
                        tree,
                    });
                }
            }
        }
    }
    out
}

/// The two modules under the nearest common parent of `a` and `b` that contain them (one of
/// them is that parent when the other is inside it).
fn lift(a: &str, b: &str) -> (Module, Module) {
    let (sa, sb): (Vec<&str>, Vec<&str>) = (
        a.split("::").filter(|s| !s.is_empty()).collect(),
        b.split("::").filter(|s| !s.is_empty()).collect(),
    );
    let common = sa.iter().zip(&sb).take_while(|(x, y)| x == y).count();
    let cut = |s: &[&str]| s[..s.len().min(common + 1)].join("::");
    (cut(&sa), cut(&sb))
}

/// Every broken rule, as a sentence naming the modules, with the circles of `allowed`
/// accepted (and named when they are no longer circles).
fn violations(files: &BTreeMap<Module, String>, allowed: &[(&str, &str, &str)]) -> Vec<String> {
    let all = edges(files);
    let mut out = Vec::new();
    // Lifted imports, with one line that makes each.
    let mut lifted: BTreeMap<(Module, Module), String> = BTreeMap::new();
    for e in &all {
        let (a, b) = lift(&e.from, &e.to);
        lifted
            .entry((a, b))
            .or_insert_with(|| format!("{} uses {}", e.from, e.tree));
    }
    let is_allowed = |a: &str, b: &str| {
        allowed
            .iter()
            .any(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
    };
    for ((a, b), why) in &lifted {
        if a < b {
            if let Some(back) = lifted.get(&(b.clone(), a.clone())) {
                if !is_allowed(a, b) {
                    out.push(format!("import circle `{a}` <-> `{b}`: {why}; {back}"));
                }
            }
        }
    }
    for e in &all {
        for physics in ["gear", "motor"] {
            if within(&e.from, physics)
                && !within(&e.to, physics)
                && !PHYSICS_MAY_USE.iter().any(|ok| within(&e.to, ok))
            {
                out.push(format!(
                    "`{}` imports `{}` ({}): {physics} is pure physics",
                    e.from, e.to, e.tree
                ));
            }
        }
        if within(&e.from, "diagnostics") && ABOVE_DIAGNOSTICS.iter().any(|up| within(&e.to, up)) {
            out.push(format!(
                "`{}` imports `{}` ({}): diagnostics may not use the layers above it",
                e.from, e.to, e.tree
            ));
        }
    }
    for (a, b, _) in allowed {
        let (a, b) = (a.to_string(), b.to_string());
        if !(lifted.contains_key(&(a.clone(), b.clone()))
            && lifted.contains_key(&(b.clone(), a.clone())))
        {
            out.push(format!(
                "`{a}` <-> `{b}` is allowed but no longer a circle: remove it from ALLOWED_CIRCLES"
            ));
        }
    }
    out
}

fn read_tree(root: &Path, dir: &Path, out: &mut BTreeMap<Module, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            read_tree(root, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            if let Some(m) = module_of(path.strip_prefix(root).unwrap()) {
                out.insert(m, std::fs::read_to_string(&path).unwrap());
            }
        }
    }
}

#[test]
fn the_modules_keep_their_layers() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/src"));
    let mut files = BTreeMap::new();
    read_tree(root, root, &mut files);
    assert!(files.contains_key("api::state") && files.contains_key(""));
    let found = violations(&files, ALLOWED_CIRCLES);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

fn planted(files: &[(&str, &str)]) -> BTreeMap<Module, String> {
    files
        .iter()
        .map(|(m, t)| (m.to_string(), t.to_string()))
        .collect()
}

#[test]
fn the_parser_resolves_paths() {
    let files = planted(&[
        ("", "pub mod a;\npub mod x;\n"),
        ("a", "pub mod b;\npub mod c;\nuse b::Thing;\n"),
        (
            "a::b",
            "use super::c::{self, D};\nuse crate::x::{y::{Z, W as V}, *};\nuse std::fmt;\n",
        ),
        ("a::c", "pub(crate) use super::super::x::y::Q;\n#[cfg(test)]\nmod tests {\n    use crate::a::b::Thing;\n}\n"),
        ("x", "pub mod y;\n"),
        ("x::y", ""),
    ]);
    let got: BTreeSet<(String, String)> =
        edges(&files).into_iter().map(|e| (e.from, e.to)).collect();
    let want: BTreeSet<(String, String)> = [
        ("a", "a::b"),
        ("a::b", "a::c"),
        ("a::b", "x::y"),
        ("a::b", "x"),
        ("a::c", "x::y"),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    assert_eq!(got, want);
    assert!(
        violations(&files, &[]).is_empty(),
        "{:?}",
        violations(&files, &[])
    );
}

#[test]
fn planted_breaks_are_found() {
    // Siblings both ways, lifted: `a::b` -> `x::y` and `x` -> `a::c` make `a` <-> `x`.
    let files = planted(&[
        ("", "pub mod a;\npub mod x;\n"),
        ("a", "pub mod b;\npub mod c;\n"),
        ("a::b", "use crate::x::y::Q;\n"),
        ("a::c", ""),
        ("x", "pub mod y;\nuse crate::a::c::R;\n"),
        ("x::y", ""),
    ]);
    let v = violations(&files, &[]);
    assert!(
        v.len() == 1 && v[0].starts_with("import circle `a` <-> `x`"),
        "{v:?}"
    );
    // A child importing an item of its parent's file, the parent naming the child's.
    let files = planted(&[
        ("", "pub mod a;\n"),
        (
            "a",
            "pub mod b;\npub struct S;\nfn f() { b::g(\"x::y\"); } // b::h\n",
        ),
        ("a::b", "use super::S;\n"),
    ]);
    let v = violations(&files, &[]);
    assert!(
        v.len() == 1 && v[0].starts_with("import circle `a` <-> `a::b`"),
        "{v:?}"
    );
    // Physics reaching up, diagnostics reaching up.
    let files = planted(&[
        ("", "pub mod gear;\npub mod motor;\npub mod progress;\npub mod diagnostics;\npub mod store;\n"),
        ("gear", "use crate::progress::Progress;\nuse crate::motor::Motor;\n"),
        ("motor", ""),
        ("progress", ""),
        ("diagnostics", "use crate::store::Store;\n"),
        ("store", ""),
    ]);
    let v = violations(&files, &[]);
    assert_eq!(v.len(), 2, "{v:?}");
    assert!(
        v.iter().any(|x| x.starts_with("`gear` imports `motor`")),
        "{v:?}"
    );
    assert!(
        v.iter()
            .any(|x| x.starts_with("`diagnostics` imports `store`")),
        "{v:?}"
    );
}
