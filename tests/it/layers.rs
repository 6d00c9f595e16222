//! Source: issue 19 ("a test that checks the layering over the `use` statements").
//! Setup: every `src/**/*.rs` file is read; a file belongs to the top-level module `m` of its path
//! (`src/<m>/…` or `src/<m>.rs`; `src/lib.rs`, the crate root, declares the modules and belongs to
//! none). Each path `crate::<x>` in it (in `use` items, `use crate::{a, b}` groups included, and
//! inside code; comments, doc comments, string and char literals skipped) is an edge `m → x`;
//! in `src/main.rs`, the binary, the paths are `ocrtol::<x>`.
//! Goal: [`LAYERS`], one declared order, lowest first: a module imports only modules at its own
//! level or below, every existing top-level module has a level (a new one must be placed
//! deliberately), and the module graph has no cycle. docs/architecture.md ("Module graph") shows
//! the graph that `print_module_graph` prints:
//! `cargo test --release layers::print_module_graph -- --ignored --nocapture`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layer order, lowest first; modules in one level may import each other (without a
/// cycle). `progress` (the observer trait) and `units` (mm at the file edge) import nothing.
/// `study` sits below `stats`, `surrogate`, `tolerance` and `plan` because they read its
/// settings types (`Distribution`, `ErrorSettings`, `LimitSettings`); `results` holds the typed
/// result files of the domain values; `report` renders them (figures, report.html, terminal
/// tables); `cli` is the clap definition (with the domain enums as its value enums); `app`, the
/// edge that touches files and the terminal, is the only caller of `report` and `cli`.
const LAYERS: &[&[&str]] = &[
    &["progress", "units"],
    &["model"],
    &["sim"],
    &["study"],
    &["stats"],
    &["errors"],
    &["surrogate"],
    &["tolerance"],
    &["plan", "layout"],
    &["results"],
    &["report"],
    &["cli"],
    &["app"],
    &["main"],
];

/// One reference `crate::<to>` (or `ocrtol::<to>` in main.rs) at `file:line`.
struct Ref {
    file: String,
    line: usize,
    from: String,
    to: String,
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// `src` with comments, string and char literals blanked: every character of them becomes a
/// space, newlines stay, so line numbers and the code around them are unchanged.
fn code_only(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let at = |i: usize| b.get(i).copied().unwrap_or('\0');
    let mut out = String::with_capacity(src.len());
    let blank = |out: &mut String, c: char| out.push(if c == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == '/' && at(i + 1) == '/' {
            while i < b.len() && b[i] != '\n' {
                blank(&mut out, b[i]);
                i += 1;
            }
        } else if c == '/' && at(i + 1) == '*' {
            // Block comments nest in Rust.
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                } else if b[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                } else {
                    blank(&mut out, b[i]);
                    i += 1;
                    continue;
                }
                out.push_str("  ");
                i += 2;
                if depth == 0 {
                    break;
                }
            }
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    blank(&mut out, b[i]);
                    i += 1;
                }
                if i < b.len() {
                    blank(&mut out, b[i]);
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == 'r' && raw_string_hashes(&b, i).is_some() {
            // r"…", r#"…"#, br"…": ends at a quote followed by as many hashes.
            let hashes = raw_string_hashes(&b, i).unwrap_or(0);
            let open = 2 + hashes;
            (0..open).for_each(|_| out.push(' '));
            i += open;
            while i < b.len() && !(b[i] == '"' && (1..=hashes).all(|k| at(i + k) == '#')) {
                blank(&mut out, b[i]);
                i += 1;
            }
            (0..=hashes).for_each(|_| out.push(' '));
            i += 1 + hashes;
        } else if c == '\'' && (at(i + 1) == '\\' || at(i + 2) == '\'') {
            // A char literal ('a', '"', '\'', '\u{3c3}'); otherwise a lifetime or label.
            let mut j = if at(i + 1) == '\\' { i + 3 } else { i + 2 };
            while j < b.len() && b[j] != '\'' {
                j += 1;
            }
            (i..=j.min(b.len() - 1)).for_each(|k| blank(&mut out, b[k]));
            i = j + 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// Whether a raw string literal (`r"`, `r#"`, `br"`) starts at the `r` at `i`, and its hashes.
fn raw_string_hashes(b: &[char], i: usize) -> Option<usize> {
    let start = if i > 0 && b[i - 1] == 'b' { i - 1 } else { i };
    if start > 0 && is_ident(b[start - 1]) {
        return None;
    }
    let hashes = b[i + 1..].iter().take_while(|&&c| c == '#').count();
    (b.get(i + 1 + hashes) == Some(&'"')).then_some(hashes)
}

/// The first segment after every `root::` in `code` (already through [`code_only`]), with its
/// line: `root::x`, and `a`, `b` of a group `root::{a, b::{c}}`.
fn references(code: &str, root: &str) -> Vec<(usize, String)> {
    let b: Vec<char> = code.chars().collect();
    let r: Vec<char> = root.chars().collect();
    let line_of = |i: usize| 1 + b[..i].iter().filter(|&&c| c == '\n').count();
    let skip_ws = |mut i: usize| {
        while i < b.len() && b[i].is_whitespace() {
            i += 1;
        }
        i
    };
    let ident_at = |i: usize| {
        let n = b[i..].iter().take_while(|&&c| is_ident(c)).count();
        (n > 0).then(|| b[i..i + n].iter().collect::<String>())
    };
    let mut found = Vec::new();
    for i in 0..b.len() {
        if b[i..].len() < r.len() || b[i..i + r.len()] != r[..] {
            continue;
        }
        if (i > 0 && is_ident(b[i - 1])) || b.get(i + r.len()).is_some_and(|&c| is_ident(c)) {
            continue;
        }
        let j = skip_ws(i + r.len());
        if b.get(j) != Some(&':') || b.get(j + 1) != Some(&':') {
            continue;
        }
        let j = skip_ws(j + 2);
        if b.get(j) == Some(&'{') {
            // A group: the first segment of every item at depth 1.
            let (mut depth, mut k, mut item_start) = (1, j + 1, true);
            while k < b.len() && depth > 0 {
                match b[k] {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 1 => item_start = true,
                    c if item_start && !c.is_whitespace() => {
                        if let Some(x) = ident_at(k) {
                            found.push((line_of(k), x));
                        }
                        item_start = false;
                    }
                    _ => {}
                }
                k += 1;
            }
        } else if let Some(x) = ident_at(j) {
            found.push((line_of(j), x));
        }
    }
    found
}

/// The character ranges of the inline modules (`mod name { … }`) of `b`.
fn inline_modules(b: &[char]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for i in 0..b.len().saturating_sub(3) {
        if b[i..i + 3] != ['m', 'o', 'd'] || (i > 0 && is_ident(b[i - 1])) || is_ident(b[i + 3]) {
            continue;
        }
        let mut j = i + 3;
        while b.get(j).is_some_and(|c| c.is_whitespace() || is_ident(*c)) {
            j += 1;
        }
        if b.get(j) != Some(&'{') {
            continue;
        }
        let (mut depth, mut k) = (0, j);
        while k < b.len() {
            match b[k] {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
            if depth == 0 {
                break;
            }
            k += 1;
        }
        out.push((j, k));
    }
    out
}

/// The top-level modules named by `super::…::<x>` paths of `code` whose supers reach the crate
/// root from a file `depth` modules deep (`src/m.rs` and `src/m/mod.rs` are 1 deep, so one
/// `super` there is the crate root; each enclosing inline `mod … { }` adds one), with their
/// lines.
fn super_references(code: &str, depth: usize) -> Vec<(usize, String)> {
    let b: Vec<char> = code.chars().collect();
    let inline = inline_modules(&b);
    let line_of = |i: usize| 1 + b[..i].iter().filter(|&&c| c == '\n').count();
    let word_at = |i: usize, w: &str| {
        let w: Vec<char> = w.chars().collect();
        b.len() >= i + w.len()
            && b[i..i + w.len()] == w[..]
            && !b.get(i + w.len()).is_some_and(|&c| is_ident(c))
    };
    let skip_ws = |mut i: usize| {
        while b.get(i).is_some_and(|c| c.is_whitespace()) {
            i += 1;
        }
        i
    };
    let mut found = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if !word_at(i, "super") || (i > 0 && is_ident(b[i - 1])) {
            i += 1;
            continue;
        }
        let (start, mut k, mut j) = (i, 0, i);
        while word_at(j, "super") {
            let c = skip_ws(j + 5);
            if b.get(c) != Some(&':') || b.get(c + 1) != Some(&':') {
                break;
            }
            k += 1;
            j = skip_ws(c + 2);
        }
        let nested = inline
            .iter()
            .filter(|&&(a, z)| a < start && start < z)
            .count();
        if k >= depth + nested {
            let n = b[j..].iter().take_while(|&&c| is_ident(c)).count();
            if n > 0 {
                found.push((line_of(start), b[j..j + n].iter().collect()));
            }
        }
        i = j.max(i + 1);
    }
    found
}

/// The top-level modules named in serde's path attributes (`with = "crate::units::mm"`,
/// `serialize_with`, `deserialize_with`), which are string literals to the scan above.
fn attribute_references(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        for key in ["with = \"crate::", "with=\"crate::"] {
            let mut rest = line;
            while let Some(i) = rest.find(key) {
                let after = &rest[i + key.len()..];
                let name: String = after.chars().take_while(|&c| is_ident(c)).collect();
                if !name.is_empty() {
                    found.push((n + 1, name));
                }
                rest = after;
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for e in entries {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules (from the file tree) and every reference between them; a reference to
/// a module itself is left out.
fn scan() -> (BTreeSet<String>, Vec<Ref>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let module_of = |p: &Path| {
        let rel = p.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        match first.strip_suffix(".rs") {
            Some("lib") => None,
            Some(stem) => Some(stem.to_string()),
            None => Some(first.to_string()),
        }
    };
    let modules: BTreeSet<String> = files.iter().filter_map(|p| module_of(p)).collect();
    let mut refs = Vec::new();
    for p in &files {
        let Some(from) = module_of(p) else { continue };
        let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let path_root = if from == "main" { "ocrtol" } else { "crate" };
        let file = p.strip_prefix(root).unwrap().display().to_string();
        let rel = p.strip_prefix(&src).unwrap();
        let depth = rel.components().count() - usize::from(rel.ends_with("mod.rs"));
        let code = code_only(&text);
        let mut found = references(&code, path_root);
        found.extend(super_references(&code, depth));
        found.extend(attribute_references(&text));
        for (line, to) in found {
            if to != from {
                refs.push(Ref {
                    file: file.clone(),
                    line,
                    from: from.clone(),
                    to,
                });
            }
        }
    }
    (modules, refs)
}

fn level(m: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&m))
}

/// The module graph: importer → imported modules.
fn graph(refs: &[Ref]) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for r in refs {
        g.entry(r.from.clone()).or_default().insert(r.to.clone());
    }
    g
}

#[test]
fn every_import_goes_down_the_layer_order() {
    let listed: Vec<&str> = LAYERS.iter().flat_map(|l| l.iter().copied()).collect();
    let unique: BTreeSet<&str> = listed.iter().copied().collect();
    assert_eq!(
        unique.len(),
        listed.len(),
        "a module is listed twice in LAYERS"
    );

    let (modules, refs) = scan();
    let mut problems = Vec::new();
    for m in &modules {
        if level(m).is_none() {
            problems.push(format!(
                "src/{m}: top-level module without a layer; add it to LAYERS"
            ));
        }
    }
    for r in &refs {
        if !modules.contains(&r.to) {
            problems.push(format!(
                "{}:{}: {} imports {}, which is not a top-level module",
                r.file, r.line, r.from, r.to
            ));
        } else if let (Some(i), Some(j)) = (level(&r.from), level(&r.to))
            && j > i
        {
            problems.push(format!(
                "{}:{}: {} imports {} (layer {j} > layer {i})",
                r.file, r.line, r.from, r.to
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "imports against the layer order of tests/it/layers.rs (a line reads `file:line: from \
         imports to (layer of to > layer of from)`):\n{}",
        problems.join("\n")
    );
    // The scan found the imports at all (the binary's, through `ocrtol::`, included).
    let g = graph(&refs);
    assert!(
        g["app"].contains("layout") && g["main"].contains("cli"),
        "{g:?}"
    );
}

#[test]
fn the_module_graph_has_no_cycle() {
    let g = graph(&scan().1);
    // Depth-first search; `on_path` holds the modules of the current path, in order.
    fn visit<'a>(
        m: &'a str,
        g: &'a BTreeMap<String, BTreeSet<String>>,
        on_path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) -> Option<String> {
        if let Some(k) = on_path.iter().position(|&x| x == m) {
            return Some([&on_path[k..], &[m]].concat().join(" → "));
        }
        if !done.insert(m) {
            return None;
        }
        on_path.push(m);
        for to in g.get(m).into_iter().flatten() {
            if let Some(cycle) = visit(to, g, on_path, done) {
                return Some(cycle);
            }
        }
        on_path.pop();
        None
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        if let Some(cycle) = visit(m, &g, &mut Vec::new(), &mut done) {
            panic!("import cycle: {cycle}");
        }
    }
}

#[test]
fn the_scan_reads_groups_and_code_paths_and_skips_comments_and_literals() {
    let src = r####"
//! see crate::commented
/// and crate::doc
use crate::{
    a::X,
    b::{self, Y},
    c,
};
use crate::d as e;
/* crate::block /* nested crate::deeper */ crate::still */
fn f<'x>(s: &'x str) -> char {
    let _ = "crate::string \" crate::escaped";
    let _ = r#"crate::raw " crate::raw_still"#;
    let _ = '"'; let _ = crate::f::g(); let _ = '\'';
    crate :: h::i
}
"####;
    let found: Vec<(usize, String)> = references(&code_only(src), "crate");
    let expect = [(5, "a"), (6, "b"), (7, "c"), (9, "d"), (14, "f"), (15, "h")];
    let expect: Vec<(usize, String)> = expect.iter().map(|&(l, m)| (l, m.into())).collect();
    assert_eq!(found, expect);
}

/// The two blind spots a review found: `super::` paths that reach the crate root from a
/// top-level file, and serde's path attributes, which are string literals.
#[test]
fn the_scan_reads_super_paths_to_the_root_and_serde_path_attributes() {
    let src = "use super::app as _;\nuse super::sibling;\nfn f() { super::super::deep::x(); }\n";
    let one_deep = super_references(&code_only(src), 1);
    let want: Vec<(usize, String)> =
        vec![(1, "app".into()), (2, "sibling".into()), (3, "deep".into())];
    assert_eq!(one_deep, want);
    // two modules deep, one `super` stays inside the module; two reach the root
    assert_eq!(
        super_references(&code_only(src), 2),
        vec![(3, "deep".to_string())]
    );
    let attr = "#[serde(rename = \"x_mm\", with = \"crate::units::mm\")]\n#[serde(serialize_with=\"crate::app::f\")]\n";
    assert_eq!(
        attribute_references(attr),
        vec![(1, "units".to_string()), (2, "app".to_string())]
    );
}

/// Prints the module graph as a Mermaid block, for docs/architecture.md ("Module graph").
#[test]
#[ignore = "prints the graph for docs/architecture.md; run with --ignored --nocapture"]
fn print_module_graph() {
    let g = graph(&scan().1);
    let by_level = |m: &String| (std::cmp::Reverse(level(m)), m.clone());
    let mut from: Vec<&String> = g.keys().collect();
    from.sort_by_key(|m| by_level(m));
    let mut out = String::from("```mermaid\ngraph TD\n");
    for f in from {
        let mut to: Vec<&String> = g[f].iter().collect();
        to.sort_by_key(|m| by_level(m));
        for t in to {
            out += &format!("    {f} --> {t}\n");
        }
    }
    out += "```";
    println!("{out}");
}
