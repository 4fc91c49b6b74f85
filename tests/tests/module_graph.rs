//! The house's structure, checked from the sources: no module imports a module that imports
//! it back (directly or through others), and no source file of the repository, tests
//! included, is over 800 lines.
//!
//! A crate boundary already makes a cycle between crates a compile error (cargo refuses a
//! dependency cycle); inside one crate the compiler allows cycles, so this test reads every
//! crate's `src/` and builds two graphs:
//! - between the top-level modules of a crate: an edge a → b when a file of `a` names
//!   `crate::b`;
//! - between the sibling modules of one folder module: an edge a → b when a file of `a` names
//!   `super::b` (or, from inside `a`'s own folder, `super::super::b`).
//!
//! A folder module and its own files count as one module (a `mod.rs` declaring its children
//! and a child naming `super::Item` of the `mod.rs` is how Rust spells one module in parts).
//! Comments are skipped, so a doc link is no import. Any strongly connected component with more
//! than one module is reported with the files and lines of its edges.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use fopid_test_support::workspace_root;

/// The repository's root and every folder below it, outside build outputs (`target/`),
/// hidden folders and `node_modules/`.
fn repository_dirs(root: &Path) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        if let Ok(entries) = fs::read_dir(&dir) {
            for entry in entries.flatten() {
                let path = entry.path();
                let name = entry.file_name().to_string_lossy().into_owned();
                if path.is_dir()
                    && !(name.starts_with('.') || name == "target" || name == "node_modules")
                {
                    stack.push(path);
                }
            }
        }
        dirs.push(dir);
    }
    dirs.sort();
    dirs
}

/// Every `src/` directory of the workspace's crates (the fuzz and `fmi` crate workspaces
/// included).
fn source_roots(root: &Path) -> Vec<PathBuf> {
    repository_dirs(root)
        .into_iter()
        .filter(|d| {
            d.file_name().is_some_and(|n| n == "src")
                && d.parent().is_some_and(|p| p.join("Cargo.toml").exists())
        })
        .collect()
}

/// All `.rs` files under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).unwrap().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The lines of a file with `//` comments removed (string literals holding `//` are rare in
/// paths and would only hide an edge, never invent one).
fn code_lines(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => l[..i].to_string(),
            None => l.to_string(),
        })
        .collect()
}

/// The identifiers that follow each occurrence of `prefix` in `line` (`crate::a::b` with
/// prefix `crate::` gives `a`; `crate::{a, b::c}` gives `a` and `b`).
fn names_after(line: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // part of a longer path (`super::super::`) or identifier
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for part in group[..end].split(',') {
                let id: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !id.is_empty() {
                    out.push(id);
                }
            }
        } else {
            let id: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !id.is_empty() {
                out.push(id);
            }
        }
    }
    out
}

/// An edge's evidence: file and line.
type Evidence = BTreeMap<(String, String), Vec<String>>;

/// Strongly connected components with more than one node (Tarjan).
fn cycles(nodes: &BTreeSet<String>, edges: &Evidence) -> Vec<Vec<String>> {
    struct T<'a> {
        adj: BTreeMap<&'a str, Vec<&'a str>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        t.index.insert(v, t.next);
        t.low.insert(v, t.next);
        t.next += 1;
        t.stack.push(v);
        t.on.insert(v);
        for w in t.adj.get(v).cloned().unwrap_or_default() {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut adj: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        adj.entry(a.as_str()).or_default().push(b.as_str());
    }
    let mut t = T {
        adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in nodes {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v.as_str());
        }
    }
    t.out
}

/// The module path of a file relative to its `src/` (`a/b/mod.rs` and `a/b.rs` are `a::b`;
/// `lib.rs`, `main.rs` are the root, empty).
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") || !parts.is_empty() && stem != "mod" {
        parts.push(stem.to_string());
    }
    parts
}

/// Every cycle of one crate, as readable lines.
fn crate_cycles(src: &Path, root: &Path) -> Vec<String> {
    let files = rust_files(src);
    let modules: Vec<(PathBuf, Vec<String>)> = files
        .iter()
        .map(|f| (f.clone(), module_path(src, f)))
        .collect();
    let known: BTreeSet<Vec<String>> = modules.iter().map(|(_, m)| m.clone()).collect();
    // Graphs keyed by the parent module ("" for the crate's top level).
    let mut graphs: BTreeMap<String, (BTreeSet<String>, Evidence)> = BTreeMap::new();
    let mut add = |parent: &[String], a: &str, b: &str, at: String| {
        let g = graphs.entry(parent.join("::")).or_default();
        g.0.insert(a.to_string());
        g.0.insert(b.to_string());
        if a != b {
            g.1.entry((a.to_string(), b.to_string()))
                .or_default()
                .push(at);
        }
    };
    for (file, module) in &modules {
        let text = fs::read_to_string(file).unwrap();
        let rel = file.strip_prefix(root).unwrap().display().to_string();
        // A file that is a folder's mod.rs or a plain file: `super` is the parent of `module`.
        for (n, line) in code_lines(&text).iter().enumerate() {
            let at = format!("{rel}:{}", n + 1);
            // The paths that can name a module from `module`: (the parent of both modules,
            // the one writing the path, the prefix before the other one's name).
            let mut scopes: Vec<(&[String], &String, String)> = Vec::new();
            if let Some(top) = module.first() {
                // crate::b names the top-level module b.
                scopes.push((&[], top, "crate::".to_string()));
            }
            if module.len() >= 2 {
                let (me, parent) = module.split_last().unwrap();
                // super:: from `module` names a sibling of `module` within its parent.
                scopes.push((parent, me, "super::".to_string()));
                // super::super:: from a file inside a folder module names a sibling of the
                // folder.
                let (folder, grandparent) = parent.split_last().unwrap();
                scopes.push((grandparent, folder, "super::super::".to_string()));
                // crate::a::b from inside a::c names the sibling b of c.
                for prefix_len in 1..module.len() {
                    let parent = &module[..prefix_len];
                    let prefix = format!("crate::{}::", parent.join("::"));
                    scopes.push((parent, &module[prefix_len], prefix));
                }
            }
            for (parent, me, prefix) in scopes {
                for b in names_after(line, &prefix) {
                    let mut sib = parent.to_vec();
                    sib.push(b.clone());
                    if known.contains(&sib) {
                        add(parent, me, &b, at.clone());
                    }
                }
            }
        }
    }
    let mut report = Vec::new();
    for (parent, (nodes, edges)) in &graphs {
        for comp in cycles(nodes, edges) {
            let inside: BTreeSet<&String> = comp.iter().collect();
            let mut lines = vec![format!(
                "{}: modules {} of {} import each other:",
                src.strip_prefix(root).unwrap().display(),
                comp.join(", "),
                if parent.is_empty() {
                    "the crate root".to_string()
                } else {
                    parent.clone()
                }
            )];
            for ((a, b), at) in edges {
                if inside.contains(a) && inside.contains(b) {
                    lines.push(format!("  {a} -> {b} at {}", at.join(", ")));
                }
            }
            report.push(lines.join("\n"));
        }
    }
    report
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let root = workspace_root();
    let roots = source_roots(&root);
    assert!(
        roots.len() >= 10,
        "found only {} crates under {}",
        roots.len(),
        root.display()
    );
    let report: Vec<String> = roots
        .iter()
        .flat_map(|src| crate_cycles(src, &root))
        .collect();
    assert!(report.is_empty(), "module cycles:\n{}", report.join("\n"));
}

#[test]
fn the_checker_finds_a_cycle_it_is_shown() {
    // Two top-level modules naming each other through `crate::` (one in a braced group), a
    // folder module naming one of them from inside (no cycle), and two modules of the folder
    // naming each other through `super::` and `crate::c::`: two cycles, and no self-loop.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    fs::create_dir_all(src.join("c")).unwrap();
    fs::write(src.join("lib.rs"), "mod a; mod b; mod c;").unwrap();
    fs::write(
        src.join("a.rs"),
        "use crate::b::X; use crate::a::Y; // crate::c::Z",
    )
    .unwrap();
    fs::write(src.join("b.rs"), "use crate::{a::Y, b::W};").unwrap();
    fs::write(src.join("c/mod.rs"), "mod d; mod e;").unwrap();
    fs::write(src.join("c/d.rs"), "use super::e::Q;").unwrap();
    fs::write(
        src.join("c/e.rs"),
        "use super::super::a::Y; fn f() { crate::c::d::g(); }",
    )
    .unwrap();
    let report = crate_cycles(&src, dir.path());
    assert_eq!(report.len(), 2, "{report:#?}");
    assert!(
        report[0].contains("modules a, b of the crate root"),
        "{}",
        report[0]
    );
    assert!(report[1].contains("modules d, e of c"), "{}", report[1]);
}

/// Every `.rs` file of the repository (tests, benches, examples and fuzz targets included)
/// in [`repository_dirs`].
fn every_rust_file(root: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = repository_dirs(root)
        .iter()
        .filter_map(|d| fs::read_dir(d).ok())
        .flat_map(|entries| entries.flatten().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    files
}

#[test]
fn no_source_file_is_over_800_lines() {
    let root = workspace_root();
    let files = every_rust_file(&root);
    // The walk reaches the test files too: this one among them.
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("tests/tests/module_graph.rs")),
        "the walk missed the tests"
    );
    let long: Vec<String> = files
        .iter()
        .filter_map(|file| {
            let n = fs::read_to_string(file).unwrap().lines().count();
            (n > 800).then(|| {
                format!(
                    "{} ({n} lines)",
                    file.strip_prefix(&root).unwrap().display()
                )
            })
        })
        .collect();
    assert!(
        long.is_empty(),
        "source files over 800 lines:\n{}",
        long.join("\n")
    );
}
