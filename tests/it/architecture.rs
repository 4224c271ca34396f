//! The shape of the code, checked: every file under `src/` opens with a
//! `//!` note, no file imports another in a cycle, and no module imports a
//! module of a higher layer (the order of ARCHITECTURE.md, "Layers").
//!
//! The imports are read from the source text, not from the compiler: every
//! path that starts with `crate::`, `super::` or `self::` (in `use` lines,
//! `use` groups and inline paths alike) and, in a file that declares
//! submodules, every path that starts with one of them. Comments, strings
//! and test-only code (`#[cfg(test)]` items and the test files they
//! declare) do not count: tests may use anything.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules from the lowest layer to the highest; a module may
/// import only modules before it (ARCHITECTURE.md, "Layers").
const LAYERS: &[&str] = &[
    "error", "json", "geometry", "world", "flight", "check", "plan", "generate", "city", "fleet",
    "source", "report", "stats", "dayplan", "crew", "render", "export", "view", "archive", "run",
    "serve", "cli",
];

/// Longest a file under `src/` may be, unless its `//!` note says why
/// (with the words "long file").
const MAX_LINES: usize = 1000;

#[test]
fn every_file_opens_with_a_module_note() {
    let code = Code::read(&src_dir());
    for f in &code.files {
        let first = f.text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        assert!(first.starts_with("//!"), "{} does not open with a //! note", f.rel);
    }
}

#[test]
fn no_file_is_longer_than_a_thousand_lines_without_saying_why() {
    let code = Code::read(&src_dir());
    for f in &code.files {
        let lines = f.text.lines().count();
        let says_why =
            f.text.lines().take_while(|l| l.starts_with("//!")).any(|l| l.contains("long file"));
        assert!(lines <= MAX_LINES || says_why, "{} has {lines} lines", f.rel);
    }
}

#[test]
fn no_import_goes_up_a_layer() {
    let code = Code::read(&src_dir());
    let bad = code.layer_violations();
    assert!(bad.is_empty(), "imports against the layer order:\n{}", bad.join("\n"));
}

#[test]
fn no_files_import_each_other_in_a_cycle() {
    let code = Code::read(&src_dir());
    let cycles = code.cycles();
    assert!(cycles.is_empty(), "import cycles between files:\n{}", cycles.join("\n"));
}

#[test]
fn the_checks_catch_the_cycles_and_layer_breaks_they_are_for() {
    // A tree with the five cycles issue 21 found, in miniature, plus the
    // things that must not count: comments, strings and test code.
    let tree = [
        (
            "lib.rs",
            "//! x\npub mod cli;\npub mod run;\npub mod world;\npub mod flight;\npub mod plan;\n\
             pub mod fleet;\npub mod dayplan;\npub mod export;\n",
        ),
        ("cli.rs", "//! x\nuse crate::run::shard::Shard;\npub fn parse_start() {}\n"),
        ("run/mod.rs", "//! x\npub mod shard;\npub mod batch;\n"),
        ("run/shard.rs", "//! x\nuse crate::cli::parse_start;\nuse super::batch::Row;\n"),
        ("run/batch.rs", "//! x\nuse super::shard::{self, Shard};\n"),
        ("dayplan.rs", "//! x\nuse crate::export::Route;\n"),
        ("export/mod.rs", "//! x\nfn f(d: &crate::dayplan::DayPlan) {}\n"),
        ("fleet/mod.rs", "//! x\npub mod corners;\npub mod costs;\n"),
        ("fleet/corners.rs", "//! x\nuse super::costs::PointGrid;\n"),
        ("fleet/costs.rs", "//! x\nuse super::corners::{Access, Corners};\n"),
        ("world.rs", "//! x\nuse crate::flight::Heading;\n"),
        ("flight.rs", "//! x\nuse crate::world::World;\n"),
        ("plan/mod.rs", "//! x\npub mod bound;\npub mod coupled;\n#[cfg(test)]\nmod tests;\n"),
        ("plan/bound.rs", "//! x\nfn f() { super::coupled::lower_bound(); }\n"),
        (
            "plan/coupled.rs",
            "//! x\n// use crate::cli; (a comment)\nuse super::bound::{self, LegMins};\n\
             const S: &str = \"crate::cli::x\";\n#[cfg(test)]\nmod tests { use crate::cli::x; }\n",
        ),
        ("plan/tests.rs", "//! x\nuse crate::cli::parse_start;\n"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (rel, text) in tree {
        let p = dir.path().join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    let code = Code::read(dir.path());
    let cycles = code.cycles();
    for want in [
        "cli.rs -> run/shard.rs",
        "run/shard.rs -> cli.rs",
        "run/batch.rs -> run/shard.rs",
        "dayplan.rs -> export/mod.rs",
        "fleet/corners.rs -> fleet/costs.rs",
        "flight.rs -> world.rs",
        "plan/bound.rs -> plan/coupled.rs",
    ] {
        assert!(cycles.iter().any(|c| c.contains(want)), "no cycle {want} in {cycles:?}");
    }
    assert_eq!(cycles.len(), 5, "{cycles:?}");
    assert!(!cycles.iter().any(|c| c.contains("plan/tests.rs")), "{cycles:?}");
    let bad = code.layer_violations();
    // world is below flight, run below cli, dayplan below export.
    for want in [
        "world.rs imports flight.rs",
        "run/shard.rs imports cli.rs",
        "dayplan.rs imports export/mod.rs",
    ] {
        assert!(bad.iter().any(|b| b.starts_with(want)), "no {want:?} in {bad:?}");
    }
    assert_eq!(bad.len(), 3, "{bad:?}");
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// One source file.
struct File {
    /// Path relative to `src/`, with `/`.
    rel: String,
    /// Its module path (`["run", "job"]`; empty for `lib.rs` and `main.rs`).
    module: Vec<String>,
    text: String,
}

/// The files of a source tree and the imports between them.
struct Code {
    files: Vec<File>,
    /// Per file, the files it imports (indices), with one path as evidence.
    imports: Vec<BTreeMap<usize, String>>,
}

impl Code {
    fn read(src: &Path) -> Code {
        let mut paths = Vec::new();
        walk(src, &mut paths);
        paths.sort();
        let mut files: Vec<File> = paths
            .iter()
            .map(|p| {
                let rel = p.strip_prefix(src).unwrap().to_string_lossy().replace('\\', "/");
                let mut module: Vec<String> =
                    rel.trim_end_matches(".rs").split('/').map(str::to_string).collect();
                if module.last().is_some_and(|m| m == "mod" || m == "lib" || m == "main") {
                    module.pop();
                }
                File { rel, module, text: std::fs::read_to_string(p).unwrap() }
            })
            .collect();
        // The binary is its own crate root: keep the library's.
        files.retain(|f| f.rel != "main.rs");
        // Test-only files: declared after `#[cfg(test)]` by their parent.
        let mut test_only: BTreeSet<Vec<String>> = BTreeSet::new();
        for f in &files {
            for child in declared_modules(&f.text, true) {
                let mut m = f.module.clone();
                m.push(child);
                test_only.insert(m);
            }
        }
        files.retain(|f| !test_only.iter().any(|t| f.module.starts_with(t)));
        let by_module: BTreeMap<Vec<String>, usize> =
            files.iter().enumerate().map(|(i, f)| (f.module.clone(), i)).collect();
        let mut imports = vec![BTreeMap::new(); files.len()];
        for (i, f) in files.iter().enumerate() {
            let code = strip_tests(&strip_comments_and_strings(&f.text));
            let children = declared_modules(&f.text, false);
            // `super` of a module file is its parent; of `a/mod.rs` too.
            for path in paths_in(&code) {
                let mut segs: Vec<String> = Vec::new();
                let mut rest = path.as_slice();
                match rest.first().map(String::as_str) {
                    Some("crate") => rest = &rest[1..],
                    Some("self") => {
                        segs = f.module.clone();
                        rest = &rest[1..];
                    }
                    Some("super") => {
                        segs = f.module.clone();
                        while rest.first().map(String::as_str) == Some("super") {
                            segs.pop();
                            rest = &rest[1..];
                        }
                    }
                    Some(first) if children.iter().any(|c| c == first) => segs = f.module.clone(),
                    _ => continue,
                }
                segs.extend(rest.iter().cloned());
                // The deepest module the path names.
                let target = (0..=segs.len())
                    .rev()
                    .find_map(|k| by_module.get(&segs[..k]).copied())
                    .expect("the crate root is a module");
                let root = by_module.get(&Vec::new()).copied();
                if target != i && Some(target) != root {
                    imports[i].entry(target).or_insert_with(|| path.join("::"));
                }
            }
        }
        Code { files, imports }
    }

    /// Imports from a top-level module to a later one in [`LAYERS`], or from
    /// or to a module the list does not name.
    fn layer_violations(&self) -> Vec<String> {
        let rank = |f: &File| f.module.first().and_then(|m| LAYERS.iter().position(|l| l == m));
        let mut out = Vec::new();
        for (i, f) in self.files.iter().enumerate() {
            if f.module.is_empty() {
                continue;
            }
            let Some(ri) = rank(f) else {
                out.push(format!("{} is in no layer of LAYERS", f.rel));
                continue;
            };
            for (&j, path) in &self.imports[i] {
                let g = &self.files[j];
                if g.module.first() == f.module.first() {
                    continue;
                }
                if rank(g).is_some_and(|rj| rj > ri) {
                    out.push(format!("{} imports {} ({path})", f.rel, g.rel));
                }
            }
        }
        out
    }

    /// Every set of files that import each other in a cycle, as one line:
    /// the files and one import of each edge.
    fn cycles(&self) -> Vec<String> {
        let n = self.files.len();
        // Tarjan's strongly connected components.
        struct State {
            index: Vec<Option<usize>>,
            low: Vec<usize>,
            on: Vec<bool>,
            stack: Vec<usize>,
            next: usize,
            out: Vec<Vec<usize>>,
        }
        fn visit(v: usize, g: &[BTreeMap<usize, String>], s: &mut State) {
            s.index[v] = Some(s.next);
            s.low[v] = s.next;
            s.next += 1;
            s.stack.push(v);
            s.on[v] = true;
            for &w in g[v].keys() {
                match s.index[w] {
                    None => {
                        visit(w, g, s);
                        s.low[v] = s.low[v].min(s.low[w]);
                    }
                    Some(iw) if s.on[w] => s.low[v] = s.low[v].min(iw),
                    _ => {}
                }
            }
            if Some(s.low[v]) == s.index[v] {
                let mut comp = Vec::new();
                while let Some(w) = s.stack.pop() {
                    s.on[w] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    s.out.push(comp);
                }
            }
        }
        let mut s = State {
            index: vec![None; n],
            low: vec![0; n],
            on: vec![false; n],
            stack: Vec::new(),
            next: 0,
            out: Vec::new(),
        };
        for v in 0..n {
            if s.index[v].is_none() {
                visit(v, &self.imports, &mut s);
            }
        }
        s.out
            .iter()
            .map(|comp| {
                let set: BTreeSet<usize> = comp.iter().copied().collect();
                let mut edges = Vec::new();
                for &a in &set {
                    for (&b, path) in &self.imports[a] {
                        if set.contains(&b) {
                            edges.push(format!(
                                "{} -> {} ({path})",
                                self.files[a].rel, self.files[b].rel
                            ));
                        }
                    }
                }
                edges.join("; ")
            })
            .collect()
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The submodules a file declares (`mod x;` / `pub mod x;` ...): those
/// behind `#[cfg(test)]` when `test_only`, else all of them.
fn declared_modules(text: &str, test_only: bool) -> Vec<String> {
    let mut out = Vec::new();
    let mut after_cfg_test = false;
    for line in text.lines() {
        let t = line.trim();
        if t == "#[cfg(test)]" {
            after_cfg_test = true;
            continue;
        }
        let decl = t
            .strip_prefix("pub(crate) mod ")
            .or_else(|| t.strip_prefix("pub(super) mod "))
            .or_else(|| t.strip_prefix("pub mod "))
            .or_else(|| t.strip_prefix("mod "))
            .and_then(|r| r.strip_suffix(';'));
        if let Some(name) = decl {
            if !test_only || after_cfg_test {
                out.push(name.trim().to_string());
            }
        }
        if !t.starts_with("#[") {
            after_cfg_test = false;
        }
    }
    out
}

/// The text with comments, string and character literals blanked out
/// (line breaks kept), so that only code is searched for paths.
fn strip_comments_and_strings(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if (c == 'r' || (c == 'b' && next == Some('r')))
            && !prev_is_ident(&b, i)
            && raw_string_start(&b, if c == 'b' { i + 1 } else { i }).is_some()
        {
            let start = if c == 'b' { i + 1 } else { i };
            let hashes = raw_string_start(&b, start).unwrap();
            i = start + 1 + hashes + 1;
            loop {
                if i >= b.len() {
                    break;
                }
                if b[i] == '"' && (0..hashes).all(|k| b.get(i + 1 + k) == Some(&'#')) {
                    i += 1 + hashes;
                    break;
                }
                out.push(blank(b[i]));
                i += 1;
            }
            out.push_str("\"\"");
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' {
            // A character literal ('a', '\n', '\u{1F600}', '\''), not a lifetime.
            let end = if next == Some('\\') {
                (i + 2..b.len().min(i + 12)).find(|&k| b[k] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    out.push_str("' '");
                    i = e + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn prev_is_ident(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// If `b[i..]` starts a raw string (`r"`, `r#"`, …), the number of `#`.
fn raw_string_start(b: &[char], i: usize) -> Option<usize> {
    if b.get(i) != Some(&'r') {
        return None;
    }
    let mut k = i + 1;
    while b.get(k) == Some(&'#') {
        k += 1;
    }
    (b.get(k) == Some(&'"')).then_some(k - i - 1)
}

/// The code without its `#[cfg(test)]` items (the attribute, then the item
/// up to its matching closing brace or its semicolon).
fn strip_tests(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let item = &rest[at..];
        let (mut depth, mut end) = (0usize, item.len());
        for (k, ch) in item.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = k + 1;
                        break;
                    }
                }
                ';' if depth == 0 => {
                    end = k + 1;
                    break;
                }
                _ => {}
            }
        }
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// Every path of two or more segments in the code (`a::b::c`), with `use`
/// groups expanded
/// (`use a::{b, c::d}` gives `a::b` and `a::c::d`; `self` in a group is the
/// group's prefix).
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let toks = tokens(code);
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if is_ident(&toks[i]) && (i == 0 || toks[i - 1] != "::") {
            i = path_at(&toks, i, Vec::new(), &mut out);
        } else {
            i += 1;
        }
    }
    out
}

/// Reads the path starting at `toks[i]` after `prefix`, pushing every full
/// path to `out`; returns the index after it.
fn path_at(
    toks: &[String],
    mut i: usize,
    prefix: Vec<String>,
    out: &mut Vec<Vec<String>>,
) -> usize {
    let mut segs = prefix;
    loop {
        if i < toks.len() && is_ident(&toks[i]) {
            if toks[i] != "self" || segs.is_empty() {
                segs.push(toks[i].clone());
            }
            i += 1;
        }
        if i + 1 < toks.len() && toks[i] == "::" && toks[i + 1] == "{" {
            i += 2;
            loop {
                if i >= toks.len() {
                    return i;
                }
                if toks[i] == "}" {
                    return i + 1;
                }
                if toks[i] == "," {
                    i += 1;
                    continue;
                }
                if is_ident(&toks[i]) || toks[i] == "*" {
                    if toks[i] == "*" {
                        out.push(segs.clone());
                        i += 1;
                    } else {
                        i = path_at(toks, i, segs.clone(), out);
                    }
                } else {
                    i += 1;
                }
            }
        }
        if i + 1 < toks.len() && toks[i] == "::" && is_ident(&toks[i + 1]) {
            i += 1;
            continue;
        }
        // A lone name (a variable, `mod x;`) is no import.
        if segs.len() > 1 {
            out.push(segs);
        }
        return i;
    }
}

fn is_ident(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// Identifiers, `::`, and single punctuation characters.
fn tokens(code: &str) -> Vec<String> {
    let b: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_alphabetic() || c == '_' {
            let s = i;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(b[s..i].iter().collect());
        } else if c == ':' && b.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() {
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_' || b[i] == '.') {
                i += 1;
            }
        } else {
            out.push(c.to_string());
            i += 1;
        }
    }
    out
}
