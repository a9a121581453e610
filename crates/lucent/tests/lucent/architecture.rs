//! The library's structure, checked: no import circle between its files or between its folders,
//! and no file over the size limit without a reason in its header. A module refers to another
//! by naming `crate::<path>` (in a `use`, a path or a doc link); `self::` and `super::` are
//! inside a folder, which may refer to its own files both ways. The same rules as
//! `../shared/tools/module_cycles.py`, here so that `cargo test` fails when a circle comes back.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Code lines (outside the `#[cfg(test)]` module, blank lines and comments aside) a file may
/// have without saying in its header why it is longer.
const MAX_CODE_LINES: usize = 800;
/// The phrase a longer file's `//!` header uses to say why.
const REASON: &str = "Longer than 800 code lines:";

/// Folder edges allowed against the order, each with its reason (docs/design.md, Layers). The
/// data is recursive here: a `shape::Group` (an instanced definition) holds an `Accel` over its
/// own shapes, and the scene's `Accel` holds `Shape`s. Cutting it takes a generic
/// `Accel<P: Primitive>` whose only `P` is `Shape`; measured, that cost up to 1.1% more
/// instructions (tetra). One file makes the edge: `shape/group.rs`.
const ALLOWED_FOLDER_EDGES: &[(&str, &str, &str)] = &[("shape", "accel", "shape::group")];

fn source_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            source_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `src/a/b.rs` and `src/a/b/mod.rs` are module `a::b`; `src/lib.rs` is the root.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let relative = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = relative
        .with_extension("")
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The text before the file's `#[cfg(test)] mod name {` (tests sit at the bottom). A test-only
/// module in a file of its own (`#[cfg(test)] mod name;`) does not end the code.
fn without_tests(text: &str) -> &str {
    let mut offset = 0;
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    for (i, line) in lines.iter().enumerate() {
        let next = lines.get(i + 1).map_or("", |l| l.trim_start());
        let inline_module = next.starts_with("mod ") && next.trim_end().ends_with('{');
        if line.trim() == "#[cfg(test)]" && inline_module {
            return &text[..offset];
        }
        offset += line.len();
    }
    text
}

fn code_lines(text: &str) -> usize {
    without_tests(text)
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .count()
}

/// Every `crate::a::b::{c, d::e}` path in `text`, as the paths it names.
fn crate_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("crate::") {
        let before = rest[..at].chars().last();
        rest = &rest[at + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let mut prefix = Vec::new();
        let mut s = rest;
        loop {
            let name: String = s
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if name.is_empty() {
                if s.starts_with('{') {
                    let group = &s[1..s.find('}').unwrap_or(s.len())];
                    for member in group.split(',') {
                        let first = member.trim().split("::").next().unwrap_or("").trim();
                        if !first.is_empty() {
                            let mut path = prefix.clone();
                            path.push(first.to_string());
                            out.push(path);
                        }
                    }
                }
                break;
            }
            s = &s[name.len()..];
            prefix.push(name);
            if let Some(next) = s.strip_prefix("::") {
                s = next;
            } else {
                out.push(prefix.clone());
                break;
            }
        }
    }
    out
}

/// The strongly connected components of more than one node (Tarjan's algorithm).
fn circles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(v: &'a str, s: &mut State<'a>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.edges.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(w, s);
                let low = s.low[v].min(s.low[w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.low[v].min(s.index[w]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.found.push(component);
            }
        }
    }
    let mut state = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !state.index.contains_key(v.as_str()) {
            visit(v, &mut state);
        }
    }
    state.found
}

struct Library {
    /// Module path (`a::b`) of each file, and its text.
    files: BTreeMap<String, (PathBuf, String)>,
}

fn library() -> Library {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut paths = Vec::new();
    source_files(&src, &mut paths);
    let files = paths
        .into_iter()
        .map(|p| {
            let text =
                std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (module_of(&src, &p).join("::"), (p, text))
        })
        .collect();
    Library { files }
}

/// File-level edges: each file to the files whose modules its `crate::` paths name (the
/// longest module prefix of each path).
fn file_edges(lib: &Library) -> BTreeMap<String, BTreeSet<String>> {
    let mut edges = BTreeMap::new();
    for (module, (_, text)) in &lib.files {
        let mut targets = BTreeSet::new();
        for mut path in crate_paths(without_tests(text)) {
            while !path.is_empty() && !lib.files.contains_key(&path.join("::")) {
                path.pop();
            }
            let target = path.join("::");
            if !path.is_empty() && target != *module {
                targets.insert(target);
            }
        }
        edges.insert(module.clone(), targets);
    }
    edges
}

#[test]
fn crate_paths_are_found_with_their_groups() {
    let found = crate_paths("use crate::a::{b, c::D};\nlet x = crate::e::f(); // scrate::no");
    assert_eq!(found, [vec!["a", "b"], vec!["a", "c"], vec!["e", "f"]]);
    let mut edges = BTreeMap::new();
    edges.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    edges.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    edges.insert("c".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(circles(&edges), [vec!["a".to_string(), "b".to_string()]]);
}

#[test]
fn no_import_circle_between_files() {
    let found = circles(&file_edges(&library()));
    assert!(found.is_empty(), "import circles between files: {found:?}");
}

#[test]
fn no_import_circle_between_folders() {
    // A folder is its top-level module: `format::native::spec` belongs to `format`. An edge
    // between two files of one folder stays inside it.
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let top = |m: &str| m.split("::").next().unwrap_or("").to_string();
    let allowed = |from: &str, to: &str| {
        ALLOWED_FOLDER_EDGES
            .iter()
            .any(|&(a, b, file)| top(from) == a && top(to) == b && from == file)
    };
    for (from, targets) in file_edges(&library()) {
        let entry = edges.entry(top(&from)).or_default();
        for to in targets {
            if top(&to) != top(&from) && !allowed(&from, &to) {
                entry.insert(top(&to));
            }
        }
    }
    let found = circles(&edges);
    assert!(
        found.is_empty(),
        "import circles between folders: {found:?}"
    );
}

#[test]
fn no_file_over_the_limit_without_a_reason() {
    let lib = library();
    let over: Vec<String> = lib
        .files
        .values()
        .filter(|(_, text)| code_lines(text) > MAX_CODE_LINES && !text.contains(REASON))
        .map(|(path, text)| format!("{} ({} code lines)", path.display(), code_lines(text)))
        .collect();
    assert!(
        over.is_empty(),
        "files over {MAX_CODE_LINES} code lines without \"{REASON}\" in their header: {over:?}"
    );
}
