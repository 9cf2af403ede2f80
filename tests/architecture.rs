//! The layering the README promises, checked on the source tree itself: no import cycle
//! between the files of `src/`, layers that depend only downward, a command line that
//! uses nothing of the page (the binary imports nothing from `explorer`), JavaScript's
//! names only in the wasm boundary, and the browser crates linked only into the wasm32
//! build (the native CLI's dependency tree has no web-sys, js-sys or wasm-bindgen).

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

/// The layers from the bottom up: a module may import only from layers below its own
/// (cli and explorer are both above jobs; explorer, the page's state, is above cli).
const LAYERS: [&[&str]; 11] = [
    &["format"],
    &["error"],
    &["numerics"],
    &["model"],
    &["orbit"],
    &["report"],
    &["draw"],
    &["jobs"],
    &["cli"],
    &["explorer"],
    &["wasm"],
];

fn layer_of(m: &ModulePath) -> usize {
    let top = m.first().map(String::as_str).unwrap_or("");
    LAYERS
        .iter()
        .position(|layer| layer.contains(&top))
        .unwrap_or(LAYERS.len())
}

#[test]
fn layers_depend_only_downward() {
    let graph = import_graph();
    for layer in LAYERS {
        assert!(
            graph
                .keys()
                .any(|m| layer_of(m) < LAYERS.len()
                    && m.first().map(String::as_str) == Some(layer[0])),
            "the scan found the layer {}",
            layer[0]
        );
    }
    for (module, deps) in graph {
        for d in deps {
            if module.first() != d.first() {
                assert!(
                    layer_of(&d) < layer_of(&module),
                    "{} imports {}, a layer above it",
                    module.join("/"),
                    d.join("/")
                );
            }
        }
    }
}

/// The source files of the binaries (src/bin/).
fn binary_sources() -> Vec<(PathBuf, String)> {
    let bin = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("src")
        .join("bin");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&bin)
        .expect("src/bin/ is readable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|f| {
            let text = std::fs::read_to_string(&f).expect("source is readable");
            (f, text)
        })
        .collect()
}

#[test]
fn the_command_line_imports_nothing_of_the_page() {
    let sources = binary_sources();
    assert!(!sources.is_empty(), "the scan found the binary");
    for (file, text) in sources {
        let code = code_of(&text);
        assert!(
            code.contains("bristlebot::jobs"),
            "{} runs the jobs (the scan sees its imports)",
            file.display()
        );
        assert!(
            !code.contains("explorer"),
            "{} names the page's module explorer",
            file.display()
        );
    }
    // Nor does the command line's parser, below the page.
    for (module, deps) in import_graph() {
        if module.first().is_some_and(|m| m == "cli" || m == "jobs") {
            assert!(
                deps.iter()
                    .all(|d| d.first().is_none_or(|t| t != "explorer")),
                "{} imports the page's state",
                module.join("/")
            );
        }
    }
}

/// The JavaScript names the wasm boundary exports (its `js_name`s in camelCase) and the
/// class the page calls: no module below `wasm/` may name them, not even in its docs,
/// so that the solver does not know the page's wire format.
#[test]
fn only_the_wasm_boundary_names_javascript() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let (wasm, below): (Vec<&PathBuf>, Vec<&PathBuf>) =
        files.iter().partition(|f| f.starts_with(src.join("wasm")));
    let mut js_names = BTreeSet::from(["Explorer.".to_string()]);
    for file in wasm {
        let text = std::fs::read_to_string(file).expect("source is readable");
        for part in text.split("js_name").skip(1) {
            let name: String = part
                .trim_start_matches([' ', '=', '"'])
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if name.chars().any(|c| c.is_ascii_uppercase()) {
                js_names.insert(name);
            }
        }
    }
    assert!(
        js_names.len() > 20,
        "the scan found the exports ({})",
        js_names.len()
    );
    let is_word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
    let mut found = Vec::new();
    for file in below {
        let text = std::fs::read_to_string(file).expect("source is readable");
        for name in &js_names {
            let mut at = 0;
            while let Some(i) = text[at..].find(name.as_str()) {
                let (start, end) = (at + i, at + i + name.len());
                let before = text[..start].chars().next_back();
                let after = text[end..].chars().next();
                if !is_word(before) && (name.ends_with('.') || !is_word(after)) {
                    let line = text[..start].lines().count().max(1);
                    let rel = file.strip_prefix(&src).unwrap_or(file);
                    found.push(format!("src/{}:{line} names {name}", rel.display()));
                }
                at = end;
            }
        }
    }
    assert!(
        found.is_empty(),
        "JavaScript names below wasm/:\n{}",
        found.join("\n")
    );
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

/// `text` with the contents of comments, string literals (plain, raw and byte) and char
/// literals blanked out (newlines kept), so that the braces left are the code's own.
fn blank_comments_and_strings(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        // The end (exclusive) of a comment or literal starting at i, if one does.
        let end = if c == '/' && next == Some('/') {
            Some(
                chars[i..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(chars.len(), |p| i + p),
            )
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            let mut j = i;
            while j < chars.len() {
                if chars[j] == '/' && chars.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if chars[j] == '*' && chars.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            Some(j)
        } else if (c == 'r' || c == 'b') && (i == 0 || !is_ident(chars[i - 1])) {
            // r"..", r#".."#, br"..", b"..": the prefix, then hashes, then a quote.
            let mut j = i + 1;
            if c == 'b' && chars.get(j) == Some(&'r') {
                j += 1;
            }
            let raw = chars[i..j].contains(&'r');
            let hashes = chars[j..].iter().take_while(|&&c| c == '#').count();
            if chars.get(j + hashes) == Some(&'"') && (raw || hashes == 0) {
                let close: String = std::iter::once('"')
                    .chain("#".repeat(hashes).chars())
                    .collect();
                Some(string_end(&chars, j + hashes + 1, raw, &close))
            } else {
                None
            }
        } else if c == '"' {
            Some(string_end(&chars, i + 1, false, "\""))
        } else if c == '\'' && next == Some('\\') {
            Some(
                chars[i + 2..]
                    .iter()
                    .position(|&c| c == '\'')
                    .map_or(chars.len(), |p| i + 3 + p),
            )
        } else if c == '\'' && chars.get(i + 2) == Some(&'\'') {
            Some(i + 3)
        } else {
            None
        };
        match end {
            Some(end) => {
                out.extend(chars[i..end].iter().map(|&c| blank(c)));
                i = end;
            }
            None => {
                out.push(c);
                i += 1;
            }
        }
    }
    out
}

/// The end (exclusive) of a string literal whose contents start at `from` and which closes
/// with `close`; escapes skip a character unless the string is `raw`.
fn string_end(chars: &[char], from: usize, raw: bool, close: &str) -> usize {
    let close: Vec<char> = close.chars().collect();
    let mut j = from;
    while j < chars.len() {
        if !raw && chars[j] == '\\' {
            j += 2;
        } else if chars[j..].starts_with(&close) {
            return j + close.len();
        } else {
            j += 1;
        }
    }
    chars.len()
}

/// The functions with a body in `code` (comments and strings blanked): (name, first line,
/// line count from the `fn` line to the closing brace), lines counted from 1.
fn function_lengths(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let qualifiers = ["pub", "const", "async", "unsafe", "extern", "default"];
    let mut out = Vec::new();
    for (start, line) in lines.iter().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(at) = words.iter().position(|w| *w == "fn") else {
            continue;
        };
        let is_item = words[..at]
            .iter()
            .all(|w| qualifiers.iter().any(|q| w.starts_with(q)) || w.starts_with('"'));
        let name: String = words
            .get(at + 1)
            .map(|w| {
                w.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect()
            })
            .unwrap_or_default();
        if !is_item || name.is_empty() {
            continue;
        }
        // The body opens at the first `{` after the signature; a `;` first means none.
        let mut depth = 0usize;
        let mut opened = false;
        'lines: for (offset, body_line) in lines[start..].iter().enumerate() {
            for c in body_line.chars() {
                match c {
                    ';' if !opened => break 'lines,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' if opened => {
                        depth -= 1;
                        if depth == 0 {
                            out.push((name.clone(), start + 1, offset + 1));
                            break 'lines;
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

#[test]
fn no_function_longer_than_80_lines() {
    const MAX_LINES: usize = 80;
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    rust_files(&src.join("bin"), &mut files);
    let mut too_long = Vec::new();
    let mut functions = 0;
    for file in &files {
        let rel = file.strip_prefix(&src).expect("file under src/");
        let rel = rel.to_string_lossy().replace('\\', "/");
        let text = std::fs::read_to_string(file).expect("source is readable");
        for (name, line, length) in function_lengths(&blank_comments_and_strings(&text)) {
            functions += 1;
            if length > MAX_LINES {
                too_long.push(format!("src/{rel}:{line} fn {name} ({length} lines)"));
            }
        }
    }
    assert!(
        functions > 300,
        "the scan found the functions ({functions})"
    );
    assert!(
        too_long.is_empty(),
        "functions over {MAX_LINES} lines:\n{}",
        too_long.join("\n")
    );
}

/// The scanner itself: braces in strings, chars and comments do not count, a declaration
/// without a body is not a function, and the length runs from the `fn` line to its brace.
#[test]
fn function_scan_ignores_braces_in_strings_and_comments() {
    let code = "fn a() {\n    let s = \"}}\";\n    let c = '{';\n    // }\n    /* } */\n    let r = r#\"}\"#;\n}\n\
                trait T {\n    fn b(&self);\n}\n\
                pub(crate) fn c<F: Fn(u8) -> u8>(f: F) -> u8 {\n    f(1)\n}\n";
    let found = function_lengths(&blank_comments_and_strings(code));
    assert_eq!(
        found,
        vec![("a".to_string(), 1, 7), ("c".to_string(), 11, 3)]
    );
}

/// The wasm boundary is written by concern, none of its files longer than this.
#[test]
fn no_boundary_file_longer_than_400_lines() {
    const MAX_LINES: usize = 400;
    let wasm = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("src")
        .join("wasm");
    let mut files = Vec::new();
    rust_files(&wasm, &mut files);
    assert!(files.len() > 5, "the scan found the boundary's files");
    let too_long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let lines = std::fs::read_to_string(f).ok()?.lines().count();
            let name = f.file_name()?.to_string_lossy().into_owned();
            (lines > MAX_LINES).then(|| format!("src/wasm/{name} ({lines} lines)"))
        })
        .collect();
    assert!(
        too_long.is_empty(),
        "boundary files over {MAX_LINES} lines: {}",
        too_long.join(", ")
    );
}

#[test]
fn the_service_worker_caches_every_script_of_the_page() {
    // Offline, a module the service worker did not cache fails the page's imports: every
    // script under www/ and www/js/ must be in its app shell.
    let www = Path::new(env!("CARGO_MANIFEST_DIR")).join("www");
    let sw = std::fs::read_to_string(www.join("sw.js")).expect("www/sw.js");
    let shell = &sw[sw.find("const SHELL").expect("SHELL in sw.js")..];
    let shell = &shell[..shell.find("];").expect("the end of SHELL")];
    let mut missing = Vec::new();
    for (dir, prefix) in [(www.clone(), ""), (www.join("js"), "js/")] {
        for entry in std::fs::read_dir(&dir).expect("a www directory").flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if name.ends_with(".js") && name != "sw.js" {
                let listed = format!("\"{prefix}{name}\"");
                if !shell.contains(&listed) {
                    missing.push(listed);
                }
            }
        }
    }
    assert!(missing.is_empty(), "not in sw.js's SHELL: {missing:?}");
}
