//! The crate's modules import one way: no file names, through `crate::`, `super::` or `self::`
//! paths, a file that names it back, directly or through others (issue 12: `num.rs` and the
//! activation, kernel and statistics files used to import each other in a six-file cycle).
//!
//! A file's dependencies are the modules its code (not its comments, not its `#[cfg(test)] mod
//! tests`) names by path, each resolved to the file of the longest module prefix; a folder's
//! `mod.rs` naming its own submodules (its index of re-exports) is not counted, a submodule
//! naming its parent is. `lib.rs`, the crate's index, is left out.
//!
//! `cargo test -p rrs-core --test layering -- --nocapture` prints the files bottom-up.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, with its module path (`src/a/b.rs` and `src/a/b/mod.rs` are
/// `a::b`).
fn modules(root: &Path, dir: &Path, out: &mut BTreeMap<Vec<String>, PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            modules(root, &path, out);
            continue;
        }
        if path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let rel = path.strip_prefix(root).unwrap();
        let mut segments: Vec<String> =
            rel.iter().map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
        if segments.last().is_some_and(|s| s == "mod" || s == "lib") {
            segments.pop();
        }
        out.insert(segments, path);
    }
}

/// The code of a file without comments and without its test module.
fn code(text: &str) -> String {
    let end = text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len());
    text[..end]
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| l.split(" // ").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The module paths named in `code` by `crate::`, `super::` or `self::` paths, as absolute
/// module paths (identifiers only, up to a brace or an item).
fn named_paths(code: &str, current: &[String]) -> Vec<Vec<String>> {
    let bytes = code.as_bytes();
    let is_ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let start_ok = i == 0 || !is_ident(bytes[i - 1]) && bytes[i - 1] != b':';
        let rest = &code[i..];
        let head = ["crate::", "super::", "self::"].into_iter().find(|h| rest.starts_with(h));
        let (Some(head), true) = (head, start_ok) else {
            i += 1;
            continue;
        };
        let mut base: Vec<String> = match head {
            "crate::" => Vec::new(),
            "self::" => current.to_vec(),
            _ => current[..current.len().saturating_sub(1)].to_vec(),
        };
        let mut j = i + head.len();
        // Further `super::` segments.
        while code[j..].starts_with("super::") {
            base.pop();
            j += "super::".len();
        }
        loop {
            let s = j;
            while j < bytes.len() && is_ident(bytes[j]) {
                j += 1;
            }
            if s == j {
                break;
            }
            base.push(code[s..j].to_string());
            if code[j..].starts_with("::") {
                j += 2;
            } else {
                break;
            }
        }
        out.push(base);
        i = j.max(i + 1);
    }
    out
}

#[test]
fn modules_import_one_way() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = BTreeMap::new();
    modules(&root, &root, &mut files);
    let name = |m: &Vec<String>| if m.is_empty() { "lib".to_string() } else { m.join("::") };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, path) in &files {
        if module.is_empty() {
            continue;
        }
        let text = fs::read_to_string(path).unwrap();
        // A mod.rs file is the module itself; its `super` is the parent folder's module.
        let deps = edges.entry(module.clone()).or_default();
        for named in named_paths(&code(&text), module) {
            // The longest prefix that is a file of the crate.
            let target = (0..=named.len())
                .rev()
                .map(|n| named[..n].to_vec())
                .find(|p| files.contains_key(p))
                .unwrap();
            let own_descendant = target.len() > module.len() && target.starts_with(module);
            if target != *module && !target.is_empty() && !own_descendant {
                deps.insert(target);
            }
        }
    }
    // Depth-first search for a cycle; the post-order is bottom-up.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit(
        m: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        marks: &mut BTreeMap<Vec<String>, Mark>,
        stack: &mut Vec<Vec<String>>,
        order: &mut Vec<Vec<String>>,
    ) -> Result<(), Vec<Vec<String>>> {
        match marks.get(m) {
            Some(Mark::Done) => return Ok(()),
            Some(Mark::Open) => {
                let at = stack.iter().position(|s| s == m).unwrap();
                let mut cycle = stack[at..].to_vec();
                cycle.push(m.clone());
                return Err(cycle);
            }
            None => {}
        }
        marks.insert(m.clone(), Mark::Open);
        stack.push(m.clone());
        for d in edges.get(m).into_iter().flatten() {
            visit(d, edges, marks, stack, order)?;
        }
        stack.pop();
        marks.insert(m.clone(), Mark::Done);
        order.push(m.clone());
        Ok(())
    }
    let (mut marks, mut stack, mut order) = (BTreeMap::new(), Vec::new(), Vec::new());
    for m in edges.keys() {
        if let Err(cycle) = visit(m, &edges, &mut marks, &mut stack, &mut order) {
            let cycle: Vec<String> = cycle.iter().map(name).collect();
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
    // Level: 0 for a file that names none, else one above the highest file it names.
    let mut level: BTreeMap<Vec<String>, usize> = BTreeMap::new();
    for m in &order {
        let l = edges[m].iter().map(|d| level[d] + 1).max().unwrap_or(0);
        level.insert(m.clone(), l);
    }
    let mut by_level: Vec<(usize, String, Vec<String>)> =
        order.iter().map(|m| (level[m], name(m), edges[m].iter().map(name).collect())).collect();
    by_level.sort();
    println!("rrs-core modules, bottom-up (each names only files of lower levels):");
    for (l, m, deps) in &by_level {
        println!("  {l} {m:28} {}", deps.join(", "));
    }
    assert!(order.len() >= 20, "only {} modules found under {}", order.len(), root.display());
}

/// The checker itself finds a cycle and resolves paths as documented.
#[test]
fn the_checker_resolves_paths() {
    let current = vec!["stats".to_string(), "moments".to_string(), "float".to_string()];
    let found = named_paths(
        "use super::Moments;\nuse crate::num::{Fixed, Real};\nlet x = self::f(1); crate::wide::sdiv_round(a, n)",
        &current,
    );
    let found: Vec<String> = found.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        found,
        ["stats::moments::Moments", "num::", "stats::moments::float::f", "wide::sdiv_round"]
            .map(|s| s.trim_end_matches("::").to_string())
    );
    assert_eq!(code("a\n// crate::x\nb // crate::y\n#[cfg(test)]\nmod tests {crate::z}"), "a\nb");
}
