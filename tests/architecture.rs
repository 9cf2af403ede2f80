//! The layering the README promises, checked on the source tree itself: no import cycle
//! between the files of `src/`, and the browser crates linked only into the wasm32 build
//! (the native CLI's dependency tree has no web-sys, js-sys or wasm-bindgen).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path such as `["orbit", "collocation", "newton"]` (empty for lib.rs).
type ModulePath = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "bin") {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn module_path(src: &Path, file: &Path) -> ModulePath {
    let rel = file.strip_prefix(src).expect("file under src/");
    let mut parts: ModulePath = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The code of a file without comments and without its `#[cfg(test)] mod tests` block.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `crate::a::b::c` and `super::x` path in `code`, as module paths relative to `here`.
fn referenced_paths(code: &str, here: &ModulePath) -> Vec<ModulePath> {
    let mut out = Vec::new();
    let parent: ModulePath = here[..here.len().saturating_sub(1)].to_vec();
    let segments = |rest: &str| -> Vec<String> {
        rest.split("::")
            .map(|s| {
                s.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect::<String>()
            })
            .take_while(|s| !s.is_empty())
            .collect()
    };
    for (prefix, base) in [("crate::", ModulePath::new()), ("super::", parent)] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let after = &rest[i + prefix.len()..];
            let is_word_start = i == 0 || !rest[..i].ends_with(|c: char| c.is_alphanumeric());
            if is_word_start {
                if let Some(group) = after.strip_prefix('{') {
                    // use super::{a, b::c};
                    let end = group.find('}').unwrap_or(group.len());
                    for item in group[..end].split(',') {
                        let mut p = base.clone();
                        p.extend(segments(item.trim()));
                        out.push(p);
                    }
                } else {
                    let mut p = base.clone();
                    p.extend(segments(after));
                    out.push(p);
                }
            }
            rest = after;
        }
    }
    out
}

fn is_ancestor(a: &ModulePath, b: &ModulePath) -> bool {
    a.len() < b.len() && b[..a.len()] == a[..]
}

fn import_graph() -> BTreeMap<ModulePath, BTreeSet<ModulePath>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeMap<ModulePath, PathBuf> = files
        .iter()
        .map(|f| (module_path(&src, f), f.clone()))
        .collect();
    let resolve = |path: &ModulePath| -> Option<ModulePath> {
        (1..=path.len())
            .rev()
            .map(|i| path[..i].to_vec())
            .find(|p| modules.contains_key(p))
    };
    let mut graph = BTreeMap::new();
    for (module, file) in &modules {
        let code = code_of(&std::fs::read_to_string(file).expect("source is readable"));
        let deps: BTreeSet<ModulePath> = referenced_paths(&code, module)
            .iter()
            .filter_map(resolve)
            // A mod.rs re-exports its children and they see their parents' re-exports:
            // those edges are the module tree, not imports between files.
            .filter(|d| d != module && !is_ancestor(module, d) && !is_ancestor(d, module))
            .collect();
        graph.insert(module.clone(), deps);
    }
    graph
}

fn find_cycle(graph: &BTreeMap<ModulePath, BTreeSet<ModulePath>>) -> Option<Vec<ModulePath>> {
    fn visit(
        node: &ModulePath,
        graph: &BTreeMap<ModulePath, BTreeSet<ModulePath>>,
        state: &mut BTreeMap<ModulePath, u8>,
        stack: &mut Vec<ModulePath>,
    ) -> Option<Vec<ModulePath>> {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next) {
                Some(1) => {
                    let start = stack.iter().position(|m| m == next).unwrap_or(0);
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if !state.contains_key(node) {
            if let Some(c) = visit(node, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_import_cycle_between_source_files() {
    let graph = import_graph();
    assert!(graph.len() > 30, "the scan found the source files");
    // The scan sees real imports: the solver uses the model's right-hand side.
    let collocation = graph
        .iter()
        .find(|(m, _)| m.join("/") == "orbit/collocation")
        .map(|(_, deps)| deps)
        .expect("orbit/collocation is scanned");
    assert!(collocation.iter().any(|d| d.join("/") == "model/rhs"));
    if let Some(cycle) = find_cycle(&graph) {
        let names: Vec<String> = cycle.iter().map(|m| m.join("/")).collect();
        panic!("import cycle: {}", names.join(" -> "));
    }
}

#[test]
fn layers_depend_only_downward() {
    // model < orbit < report < draw < explorer < wasm; numerics below all; cli beside explorer.
    let rank = |m: &ModulePath| match m.first().map(String::as_str) {
        Some("error") => 0,
        Some("numerics") => 1,
        Some("model") => 2,
        Some("orbit") => 3,
        Some("report") => 4,
        Some("draw") => 5,
        Some("explorer" | "cli") => 6,
        Some("wasm") => 7,
        _ => 8,
    };
    for (module, deps) in import_graph() {
        for d in deps {
            if module.first() != d.first() {
                assert!(
                    rank(&d) < rank(&module),
                    "{} imports {}, a layer above it",
                    module.join("/"),
                    d.join("/")
                );
            }
        }
    }
}

#[test]
fn browser_crates_are_linked_only_into_the_wasm_build() {
    let manifest =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
            .expect("Cargo.toml is readable");
    let mut section = String::new();
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            section = line.to_string();
            continue;
        }
        for krate in ["web-sys", "js-sys", "wasm-bindgen", "plotters-canvas"] {
            if line.starts_with(&format!("{krate} ")) || line.starts_with(&format!("{krate}=")) {
                assert!(
                    section.contains("cfg(target_arch = \"wasm32\")"),
                    "{krate} is declared in {section}, not only for wasm32"
                );
            }
        }
    }
}
