//! Layering: no import circle between modules.
//!
//! Reads the crate's own source under `src/`, collects every module-to-module reference
//! (`crate::a::b…`, `super::…`, `self::…`, in `use` trees with `{…}` groups spanning lines and
//! in plain expression/type paths), and checks two rules:
//!
//! * no circle between the top-level modules of `src/` (`datapath`, `graph`, `model`, …);
//! * within any module that has submodules, no circle between its direct children
//!   (e.g. `verify::contract` ↔ `verify::energy`).
//!
//! A reference from anywhere inside a child (its own submodules included) counts as a
//! reference of that child. Comments (doc comments too), string and char literals, and
//! `#[cfg(test)]` items (the `mod tests { … }` blocks, and test-only module files) are
//! ignored: test code may import freely. Modules are found by following `mod` declarations
//! from `src/lib.rs` (and `src/main.rs`), honouring `#[path = "…"]`; a file no declaration
//! reaches is mapped by its path (`src/a/b.rs` and `src/a/b/mod.rs` → `a::b`).
//!
//! On failure every circle is printed as `a -> b -> c -> a`, with one `file:line` for each
//! edge that creates it. Only std is used.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// Lexing: identifiers and punctuation with their line; comments and literals dropped.

#[derive(Clone, Debug, PartialEq)]
struct Tok {
    text: String,
    line: usize,
}

fn is_ident_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

fn is_ident_char(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

/// Skips a (possibly raw) string literal starting at `i` (at `"` or at the `r`/`#` of a raw
/// string); returns the index after it and counts newlines into `line`.
fn skip_string(s: &[char], mut i: usize, raw: bool, line: &mut usize) -> usize {
    if raw {
        // r#*"…"#*
        let mut hashes = 0;
        while i < s.len() && s[i] == '#' {
            hashes += 1;
            i += 1;
        }
        i += 1; // the opening quote
        while i < s.len() {
            if s[i] == '\n' {
                *line += 1;
            }
            if s[i] == '"' && (0..hashes).all(|k| s.get(i + 1 + k) == Some(&'#')) {
                return i + 1 + hashes;
            }
            i += 1;
        }
        return i;
    }
    i += 1; // the opening quote
    while i < s.len() {
        match s[i] {
            '\\' => {
                if s.get(i + 1) == Some(&'\n') {
                    *line += 1;
                }
                i += 2;
                continue;
            }
            '\n' => *line += 1,
            '"' => return i + 1,
            _ => {}
        }
        i += 1;
    }
    i
}

fn lex(src: &str) -> Vec<Tok> {
    let s: Vec<char> = src.chars().collect();
    let mut toks = Vec::new();
    let mut i = 0;
    let mut line = 1;
    while i < s.len() {
        let c = s[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '/' && s.get(i + 1) == Some(&'/') {
            // line comment, doc comments included
            while i < s.len() && s[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && s.get(i + 1) == Some(&'*') {
            // block comment, nested
            let mut depth = 0;
            while i < s.len() {
                if s[i] == '/' && s.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if s[i] == '*' && s.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if s[i] == '\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
        } else if c == '"' {
            i = skip_string(&s, i, false, &mut line);
        } else if c == '\'' {
            // char literal or lifetime / label
            if s.get(i + 1) == Some(&'\\') {
                i += 3; // the quote, the backslash and the escaped char
                while i < s.len() && s[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if s.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < s.len() && is_ident_char(s[i]) {
                    i += 1;
                }
            }
        } else if is_ident_start(c) {
            let start = i;
            while i < s.len() && is_ident_char(s[i]) {
                i += 1;
            }
            let word: String = s[start..i].iter().collect();
            let next = s.get(i).copied();
            let raw_prefix = matches!(word.as_str(), "r" | "br" | "cr");
            let str_prefix = matches!(word.as_str(), "b" | "c");
            if raw_prefix && (next == Some('"') || next == Some('#')) {
                if next == Some('#')
                    && s.get(i + 1).is_some_and(|&c| is_ident_start(c))
                    && word == "r"
                {
                    // raw identifier r#name
                    let st = i + 1;
                    i = st;
                    while i < s.len() && is_ident_char(s[i]) {
                        i += 1;
                    }
                    toks.push(Tok {
                        text: s[st..i].iter().collect(),
                        line,
                    });
                } else {
                    i = skip_string(&s, i, true, &mut line);
                }
            } else if str_prefix && next == Some('"') {
                i = skip_string(&s, i, false, &mut line);
            } else if word == "b" && next == Some('\'') {
                // byte literal b'x' / b'\n'
                i += 1;
                if s.get(i + 1) == Some(&'\\') {
                    i += 2;
                }
                while i + 1 < s.len() && s[i + 1] != '\'' {
                    i += 1;
                }
                i += 2;
            } else {
                toks.push(Tok { text: word, line });
            }
        } else if c.is_ascii_digit() {
            while i < s.len() && (is_ident_char(s[i]) || s[i] == '.') {
                // stop at `..` ranges and method calls on literals
                if s[i] == '.' && !s.get(i + 1).is_some_and(|c| c.is_ascii_digit()) {
                    break;
                }
                i += 1;
            }
        } else if c == ':' && s.get(i + 1) == Some(&':') {
            toks.push(Tok {
                text: "::".into(),
                line,
            });
            i += 2;
        } else {
            toks.push(Tok {
                text: c.to_string(),
                line,
            });
            i += 1;
        }
    }
    toks
}

// ---------------------------------------------------------------------------------------
// Items: `#[cfg(test)]` skipping, `mod` declarations, inline modules, references.

/// A module path; the crate root is empty.
type ModPath = Vec<String>;

fn show(m: &[String]) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

/// A `mod name;` declaration found in a file: the module it declares and its `#[path]`.
#[derive(Debug)]
struct ModDecl {
    module: ModPath,
    path_attr: Option<String>,
    test_only: bool,
}

/// One reference from a (possibly inline) module to a path, at a line.
#[derive(Debug)]
struct Ref {
    from: ModPath,
    to: ModPath,
    line: usize,
}

#[derive(Debug, Default)]
struct FileScan {
    decls: Vec<ModDecl>,
    inline_mods: Vec<ModPath>,
    refs: Vec<Ref>,
    test_only_file: bool,
}

fn t(toks: &[Tok], i: usize) -> &str {
    toks.get(i).map_or("", |t| t.text.as_str())
}

/// Index after the balanced group opening at `i` (`(`, `[` or `{`).
/// The token after an optional `pub` or `pub(…)` at `k`.
fn after_visibility(toks: &[Tok], k: usize) -> usize {
    if t(toks, k) != "pub" {
        return k;
    }
    if t(toks, k + 1) == "(" {
        skip_group(toks, k + 1)
    } else {
        k + 1
    }
}

fn skip_group(toks: &[Tok], mut i: usize) -> usize {
    let mut depth = 0i32;
    while i < toks.len() {
        match t(toks, i) {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    i
}

/// Index after the item starting at `i`: up to a `;` at depth 0, or through the first
/// braced body (for `use` items only the `;` ends them).
fn skip_item(toks: &[Tok], mut i: usize) -> usize {
    let mut k = i;
    if t(toks, k) == "pub" {
        k += 1;
        if t(toks, k) == "(" {
            k = skip_group(toks, k);
        }
    }
    let is_use = matches!(t(toks, k), "use" | "const" | "static" | "type" | "let");
    while i < toks.len() {
        match t(toks, i) {
            ";" => return i + 1,
            "(" | "[" => i = skip_group(toks, i),
            "{" => {
                i = skip_group(toks, i);
                if !is_use {
                    return i;
                }
            }
            "}" => return i, // end of the enclosing block: do not consume it
            _ => i += 1,
        }
    }
    i
}

/// The attribute at `i` (`#[…]` or `#![…]`), if any: its end and whether it is exactly
/// `cfg(test)`.
fn attr_at(toks: &[Tok], i: usize) -> Option<(usize, bool)> {
    if t(toks, i) != "#" {
        return None;
    }
    let inner = t(toks, i + 1) == "!";
    let open = if inner { i + 2 } else { i + 1 };
    if t(toks, open) != "[" {
        return None;
    }
    let end = skip_group(toks, open);
    let body: Vec<&str> = (open + 1..end - 1).map(|k| t(toks, k)).collect();
    let cfg_test = body == ["cfg", "(", "test", ")"];
    Some((end, cfg_test))
}

/// The `#[path = "…"]` value of attributes between `from` and `to`, from the raw source line.
fn path_attr(lines: &[&str], toks: &[Tok], from: usize, to: usize) -> Option<String> {
    for k in from..to {
        if t(toks, k) == "path" && t(toks, k.saturating_sub(1)) == "[" {
            let l = lines.get(toks[k].line - 1)?;
            let q1 = l.find('"')?;
            let q2 = l[q1 + 1..].find('"')? + q1 + 1;
            return Some(l[q1 + 1..q2].to_string());
        }
    }
    None
}

/// Parses a path tree starting at `i` (just after a `::` that follows the prefix), pushing
/// each leaf's segments (appended to `base`) and the line of its last segment into `out`.
/// Returns the index after the tree.
fn parse_tree(
    toks: &[Tok],
    mut i: usize,
    base: &ModPath,
    line: usize,
    out: &mut Vec<(ModPath, usize)>,
) -> usize {
    let mut cur = base.clone();
    let mut line = line;
    loop {
        match t(toks, i) {
            "{" => {
                i += 1;
                loop {
                    if t(toks, i) == "}" {
                        return i + 1;
                    }
                    if i >= toks.len() {
                        return i;
                    }
                    i = parse_tree(toks, i, &cur, line, out);
                    if t(toks, i) == "," {
                        i += 1;
                    }
                }
            }
            "*" | "self" => {
                out.push((cur, toks[i].line));
                return i + 1;
            }
            w if w.chars().next().is_some_and(is_ident_start) => {
                cur.push(w.to_string());
                line = toks[i].line;
                i += 1;
                if t(toks, i) == "::" && t(toks, i + 1) != "<" {
                    i += 1;
                    continue;
                }
                if t(toks, i) == "as" {
                    i += 2;
                }
                out.push((cur, line));
                return i;
            }
            _ => {
                out.push((cur, line));
                return i;
            }
        }
    }
}

fn scan_file(src: &str, module: &ModPath) -> FileScan {
    let toks = lex(src);
    let lines: Vec<&str> = src.lines().collect();
    let mut scan = FileScan::default();
    // The stack of inline modules: (their path, the brace depth inside them).
    let mut stack: Vec<(ModPath, i32)> = vec![(module.clone(), 0)];
    let mut depth = 0i32;
    let mut i = 0;
    while i < toks.len() {
        // attributes: `#[cfg(test)]` drops the item it is on
        if let Some((end, cfg_test)) = attr_at(&toks, i) {
            let inner = t(&toks, i + 1) == "!";
            if cfg_test && inner && stack.len() == 1 && depth == 0 {
                scan.test_only_file = true;
                return scan;
            }
            let first = i;
            let mut j = end;
            let mut test = cfg_test && !inner;
            while let Some((e, ct)) = attr_at(&toks, j) {
                test |= ct && t(&toks, j + 1) != "!";
                j = e;
            }
            if test {
                // a test-only `mod name;` still declares a file, to be left out
                let k = after_visibility(&toks, j);
                if t(&toks, k) == "mod" && t(&toks, k + 2) == ";" {
                    let mut m = stack.last().unwrap().0.clone();
                    m.push(t(&toks, k + 1).to_string());
                    scan.decls.push(ModDecl {
                        module: m,
                        path_attr: path_attr(&lines, &toks, first, k),
                        test_only: true,
                    });
                }
                i = skip_item(&toks, j);
                continue;
            }
            // a `#[path]` on a following `mod` is read there
            if !inner {
                let k = after_visibility(&toks, j);
                if t(&toks, k) == "mod" && t(&toks, k + 2) == ";" {
                    let mut m = stack.last().unwrap().0.clone();
                    m.push(t(&toks, k + 1).to_string());
                    scan.decls.push(ModDecl {
                        module: m,
                        path_attr: path_attr(&lines, &toks, first, k),
                        test_only: false,
                    });
                    i = k + 3;
                    continue;
                }
            }
            i = j;
            continue;
        }
        let here = stack.last().unwrap().0.clone();
        match t(&toks, i) {
            "{" => {
                depth += 1;
                i += 1;
            }
            "}" => {
                if stack.len() > 1 && stack.last().unwrap().1 == depth {
                    stack.pop();
                }
                depth -= 1;
                i += 1;
            }
            "mod" if t(&toks, i + 2) == ";" && t(&toks, i.wrapping_sub(1)) != "::" => {
                let mut m = here.clone();
                m.push(t(&toks, i + 1).to_string());
                scan.decls.push(ModDecl {
                    module: m,
                    path_attr: None,
                    test_only: false,
                });
                i += 3;
            }
            "mod" if t(&toks, i + 2) == "{" => {
                let mut m = here.clone();
                m.push(t(&toks, i + 1).to_string());
                scan.inline_mods.push(m.clone());
                depth += 1;
                stack.push((m, depth));
                i += 3;
            }
            w @ ("crate" | "super" | "self")
                if t(&toks, i + 1) == "::"
                    && !matches!(t(&toks, i.wrapping_sub(1)), "::" | "$")
                    && !(t(&toks, i.wrapping_sub(1)) == "in"
                        && t(&toks, i.wrapping_sub(2)) == "(") =>
            {
                let line = toks[i].line;
                let mut base: ModPath = match w {
                    "crate" => Vec::new(),
                    _ => here.clone(),
                };
                let mut k = i;
                // super::super::…
                while t(&toks, k) == "super" && t(&toks, k + 1) == "::" {
                    base.pop();
                    k += 2;
                }
                if w != "super" {
                    k += 2;
                }
                let mut leaves = Vec::new();
                let end = parse_tree(&toks, k, &base, line, &mut leaves);
                for (to, line) in leaves {
                    scan.refs.push(Ref {
                        from: here.clone(),
                        to,
                        line,
                    });
                }
                i = end.max(i + 1);
            }
            _ => i += 1,
        }
    }
    scan
}

// ---------------------------------------------------------------------------------------
// The crate: files → modules → references between modules.

/// A source file under `src/`, relative (with `/`), and its text.
struct SourceFile {
    rel: String,
    text: String,
}

/// One module-to-module dependency and where it was seen.
#[derive(Debug)]
struct Dep {
    from: ModPath,
    to: ModPath,
    site: String,
}

fn module_by_path(rel: &str) -> ModPath {
    let p = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut segs: Vec<String> = p.split('/').map(String::from).collect();
    if segs.len() == 1 && (segs[0] == "lib" || segs[0] == "main") {
        return Vec::new();
    }
    if segs.last().is_some_and(|s| s == "mod") {
        segs.pop();
    }
    segs
}

/// Every dependency between modules of the crate made of `files`, and its module set.
fn analyse(files: &[SourceFile]) -> (BTreeSet<ModPath>, Vec<Dep>, Vec<String>) {
    let by_rel: BTreeMap<&str, &SourceFile> = files.iter().map(|f| (f.rel.as_str(), f)).collect();
    let mut notes = Vec::new();
    // file → module, by following `mod` declarations from the roots
    let mut assigned: BTreeMap<String, ModPath> = BTreeMap::new();
    let mut test_files: BTreeSet<String> = BTreeSet::new();
    let mut queue: Vec<(String, ModPath)> = ["lib.rs", "main.rs"]
        .iter()
        .filter(|r| by_rel.contains_key(**r))
        .map(|r| (r.to_string(), Vec::new()))
        .collect();
    let mut scans: BTreeMap<String, FileScan> = BTreeMap::new();
    while let Some((rel, module)) = queue.pop() {
        if assigned.contains_key(&rel) || test_files.contains(&rel) {
            continue;
        }
        let Some(file) = by_rel.get(rel.as_str()) else {
            continue;
        };
        let scan = scan_file(&file.text, &module);
        if scan.test_only_file {
            test_files.insert(rel.clone());
            continue;
        }
        // where this file's child modules live
        let dir = match rel.rsplit_once('/') {
            Some((d, _)) => format!("{d}/"),
            None => String::new(),
        };
        let stem = rel.rsplit('/').next().unwrap().trim_end_matches(".rs");
        let owns_dir = matches!(stem, "mod" | "lib" | "main");
        for d in &scan.decls {
            let name = d.module.last().unwrap();
            // inline modules between this file's module and the declaration
            let inner: Vec<String> = d.module[module.len()..d.module.len() - 1].to_vec();
            let base = if owns_dir {
                dir.clone()
            } else {
                format!("{dir}{stem}/")
            };
            let inner_dir: String = inner.iter().map(|s| format!("{s}/")).collect();
            let candidates = match &d.path_attr {
                Some(p) if inner.is_empty() => vec![format!("{dir}{p}")],
                Some(p) => vec![format!("{base}{inner_dir}{p}")],
                None => vec![
                    format!("{base}{inner_dir}{name}.rs"),
                    format!("{base}{inner_dir}{name}/mod.rs"),
                ],
            };
            if let Some(c) = candidates
                .into_iter()
                .find(|c| by_rel.contains_key(c.as_str()))
            {
                if d.test_only {
                    test_files.insert(c);
                } else {
                    queue.push((c, d.module.clone()));
                }
            }
        }
        assigned.insert(rel.clone(), module);
        scans.insert(rel, scan);
    }
    for f in files {
        if !assigned.contains_key(&f.rel) && !test_files.contains(&f.rel) {
            let module = module_by_path(&f.rel);
            let scan = scan_file(&f.text, &module);
            if scan.test_only_file {
                continue;
            }
            notes.push(format!(
                "src/{} is not reached by a `mod` declaration; taken as {}",
                f.rel,
                show(&module)
            ));
            assigned.insert(f.rel.clone(), module);
            scans.insert(f.rel.clone(), scan);
        }
    }

    let mut modules: BTreeSet<ModPath> = assigned.values().cloned().collect();
    for s in scans.values() {
        modules.extend(s.inline_mods.iter().cloned());
    }
    // every ancestor of a module is a module
    for m in modules.clone() {
        for k in 0..m.len() {
            modules.insert(m[..k].to_vec());
        }
    }

    let mut deps = Vec::new();
    for (rel, scan) in &scans {
        for r in &scan.refs {
            // the longest prefix of the path that names a module
            let mut to = r.to.clone();
            while !modules.contains(&to) {
                to.pop();
            }
            deps.push(Dep {
                from: r.from.clone(),
                to,
                site: format!("src/{rel}:{}", r.line),
            });
        }
    }
    (modules, deps, notes)
}

/// For one parent module: the edges between its direct children, each with its first site.
fn child_graph(parent: &ModPath, deps: &[Dep]) -> BTreeMap<(String, String), String> {
    let mut edges: BTreeMap<(String, String), String> = BTreeMap::new();
    let n = parent.len();
    for d in deps {
        if d.from.len() > n
            && d.to.len() > n
            && d.from[..n] == parent[..]
            && d.to[..n] == parent[..]
        {
            let (a, b) = (&d.from[n], &d.to[n]);
            if a != b {
                let site = edges
                    .entry((a.clone(), b.clone()))
                    .or_insert_with(|| d.site.clone());
                if site_key(&d.site) < site_key(site) {
                    *site = d.site.clone();
                }
            }
        }
    }
    edges
}

/// Orders sites by file, then numerically by line.
fn site_key(s: &str) -> (String, usize) {
    let (f, l) = s.rsplit_once(':').unwrap_or((s, "0"));
    (f.to_string(), l.parse().unwrap_or(0))
}

/// Strongly connected components with more than one node (Tarjan), each sorted.
fn circles_sccs(nodes: &BTreeSet<String>, adj: &BTreeMap<String, Vec<String>>) -> Vec<Vec<String>> {
    struct St<'a> {
        adj: &'a BTreeMap<String, Vec<String>>,
        index: BTreeMap<String, usize>,
        low: BTreeMap<String, usize>,
        on: BTreeSet<String>,
        stack: Vec<String>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(st: &mut St, v: &str) {
        st.index.insert(v.into(), st.next);
        st.low.insert(v.into(), st.next);
        st.next += 1;
        st.stack.push(v.into());
        st.on.insert(v.into());
        for w in st.adj.get(v).cloned().unwrap_or_default() {
            if !st.index.contains_key(&w) {
                visit(st, &w);
                let lw = st.low[&w];
                let lv = st.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if st.on.contains(&w) {
                let iw = st.index[&w];
                let lv = st.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if st.low[v] == st.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = st.stack.pop().unwrap();
                st.on.remove(&w);
                let done = w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                st.out.push(comp);
            }
        }
    }
    let mut st = St {
        adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        on: BTreeSet::new(),
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in nodes {
        if !st.index.contains_key(v) {
            visit(&mut st, v);
        }
    }
    st.out.sort();
    st.out
}

/// The elementary circles inside one component (each starting at its smallest node),
/// shortest first, at most `cap` of them.
fn elementary_circles(
    comp: &[String],
    adj: &BTreeMap<String, Vec<String>>,
    cap: usize,
) -> (Vec<Vec<String>>, bool) {
    let inside: BTreeSet<&String> = comp.iter().collect();
    let mut out = Vec::new();
    let mut truncated = false;
    for (si, start) in comp.iter().enumerate() {
        // circles whose smallest node is `start`: search among nodes >= start
        let allowed: BTreeSet<&String> = comp[si..].iter().collect();
        let mut path = vec![start.clone()];
        fn dfs(
            path: &mut Vec<String>,
            start: &str,
            adj: &BTreeMap<String, Vec<String>>,
            allowed: &BTreeSet<&String>,
            inside: &BTreeSet<&String>,
            out: &mut Vec<Vec<String>>,
            budget: &mut usize,
        ) {
            let v = path.last().unwrap().clone();
            for w in adj.get(&v).into_iter().flatten() {
                if *budget == 0 || !inside.contains(w) || !allowed.contains(w) {
                    continue;
                }
                if w == start {
                    out.push(path.clone());
                    *budget -= 1;
                } else if !path.contains(w) {
                    path.push(w.clone());
                    dfs(path, start, adj, allowed, inside, out, budget);
                    path.pop();
                }
            }
        }
        let mut budget = 10_000usize;
        dfs(
            &mut path,
            start,
            adj,
            &allowed,
            &inside,
            &mut out,
            &mut budget,
        );
        if budget == 0 {
            truncated = true;
        }
    }
    out.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    if out.len() > cap {
        out.truncate(cap);
        truncated = true;
    }
    (out, truncated)
}

/// A circle found: the parent whose children form it, its nodes, and each edge's site.
#[derive(Debug)]
struct Circle {
    parent: ModPath,
    nodes: Vec<String>,
    sites: Vec<String>,
}

/// Every circle among the children of every module, and a printable report.
fn find_circles(files: &[SourceFile], cap: usize) -> (Vec<Circle>, String) {
    let (modules, deps, notes) = analyse(files);
    let mut circles = Vec::new();
    let mut report = String::new();
    for n in &notes {
        report.push_str(&format!("note: {n}\n"));
    }
    for parent in &modules {
        let edges = child_graph(parent, &deps);
        if edges.is_empty() {
            continue;
        }
        let mut adj: BTreeMap<String, Vec<String>> = BTreeMap::new();
        let mut nodes = BTreeSet::new();
        for (a, b) in edges.keys() {
            adj.entry(a.clone()).or_default().push(b.clone());
            nodes.insert(a.clone());
            nodes.insert(b.clone());
        }
        let what = if parent.is_empty() {
            "the top-level modules of src/".to_string()
        } else {
            format!("the children of {}", show(parent))
        };
        for comp in circles_sccs(&nodes, &adj) {
            report.push_str(&format!(
                "import circle between {what}: {{{}}}\n",
                comp.join(", ")
            ));
            report.push_str("  edges inside it (one site each):\n");
            for ((a, b), site) in &edges {
                if comp.contains(a) && comp.contains(b) {
                    report.push_str(&format!("    {a} -> {b}    {site}\n"));
                }
            }
            let (list, truncated) = elementary_circles(&comp, &adj, cap);
            report.push_str(&format!(
                "  circles ({}{}):\n",
                list.len(),
                if truncated { ", list cut short" } else { "" }
            ));
            for c in list {
                let mut sites = Vec::new();
                let mut text = String::new();
                for (k, a) in c.iter().enumerate() {
                    let b = &c[(k + 1) % c.len()];
                    sites.push(edges[&(a.clone(), b.clone())].clone());
                }
                text.push_str(&format!("    {} -> {}\n", c.join(" -> "), c[0]));
                for (k, a) in c.iter().enumerate() {
                    let b = &c[(k + 1) % c.len()];
                    text.push_str(&format!("        {a} -> {b}: {}\n", sites[k]));
                }
                report.push_str(&text);
                circles.push(Circle {
                    parent: parent.clone(),
                    nodes: c,
                    sites,
                });
            }
        }
    }
    (circles, report)
}

fn read_tree(root: &Path) -> Vec<SourceFile> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<SourceFile>) {
        let mut entries: Vec<PathBuf> = fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let rel = p.strip_prefix(root).unwrap();
                let rel = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                let text = fs::read_to_string(&p)
                    .unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
                out.push(SourceFile { rel, text });
            }
        }
    }
    let mut out = Vec::new();
    walk(root, root, &mut out);
    out
}

#[test]
fn no_import_circles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = read_tree(&src);
    assert!(!files.is_empty(), "no source under {}", src.display());
    let (circles, report) = find_circles(&files, 50);
    if !circles.is_empty() {
        panic!(
            "{} import circle(s) between sibling modules (a reference from `a` to `b` is a \
             `crate::`/`super::` path in a's code, test modules excepted):\n{report}",
            circles.len()
        );
    }
}

// ---------------------------------------------------------------------------------------
// The detector itself, on synthetic crates.

#[cfg(test)]
mod detector {
    use super::*;

    fn crate_of(files: &[(&str, &str)]) -> Vec<SourceFile> {
        files
            .iter()
            .map(|(rel, text)| SourceFile {
                rel: rel.to_string(),
                text: text.to_string(),
            })
            .collect()
    }

    fn names(circles: &[Circle]) -> Vec<String> {
        circles
            .iter()
            .map(|c| format!("{}: {}", show(&c.parent), c.nodes.join(" -> ")))
            .collect()
    }

    #[test]
    fn finds_a_top_level_circle_with_its_sites() {
        let files = crate_of(&[
            ("lib.rs", "pub mod a;\npub mod b;\npub mod c;\n"),
            ("a.rs", "use crate::b::Thing;\n"),
            ("b/mod.rs", "mod inner;\n"),
            // multi-line group, reached through a child of b
            (
                "b/inner.rs",
                "use crate::{\n    a as _,\n    c::{self, X},\n};\n",
            ),
            ("c.rs", "fn f() { let _ = crate::a::g(); }\n"),
        ]);
        let (circles, report) = find_circles(&files, 50);
        let got = names(&circles);
        assert!(
            got.contains(&"crate: a -> b -> c".to_string()),
            "{got:?}\n{report}"
        );
        assert!(
            got.contains(&"crate: a -> b".to_string()),
            "{got:?}\n{report}"
        );
        let abc = circles.iter().find(|c| c.nodes == ["a", "b", "c"]).unwrap();
        assert_eq!(abc.sites, ["src/a.rs:1", "src/b/inner.rs:3", "src/c.rs:1"]);
        assert!(report.contains("a -> b -> c -> a"), "{report}");
    }

    #[test]
    fn finds_a_circle_between_children_through_super() {
        let files = crate_of(&[
            ("lib.rs", "pub mod core;\n"),
            ("core/mod.rs", "pub mod spec;\npub mod graph;\n"),
            ("core/spec.rs", "use super::graph::Node;\n"),
            (
                "core/graph.rs",
                "pub fn f() -> super::super::core::spec::Spec { todo!() }\n",
            ),
        ]);
        let (circles, report) = find_circles(&files, 50);
        assert_eq!(names(&circles), ["core: graph -> spec"], "{report}");
    }

    #[test]
    fn ignores_comments_strings_and_test_code() {
        let files = crate_of(&[
            ("lib.rs", "pub mod a;\npub mod b;\n"),
            ("a.rs", "use crate::b::X;\n"),
            (
                "b.rs",
                "//! see [`crate::a`]\n/// crate::a::f\n// use crate::a;\n/* crate::a:: /* nested */ */\n\
                 const S: &str = \"crate::a::x\";\nconst R: &str = r#\"crate::a::\"#;\n\
                 fn f<'a>(x: &'a str) -> char { 'c' }\n\
                 #[cfg(test)]\nmod tests {\n    use crate::a::*;\n    fn t() { crate::a::g(); }\n}\n\
                 #[cfg(test)]\nuse crate::a::Y;\n\
                 pub(in crate::b) fn h() {}\n",
            ),
        ]);
        let (circles, report) = find_circles(&files, 50);
        assert!(circles.is_empty(), "{report}");
        // the same reference outside a test module is a circle
        let files = crate_of(&[
            ("lib.rs", "pub mod a;\npub mod b;\n"),
            ("a.rs", "use crate::b::X;\n"),
            (
                "b.rs",
                "#[cfg(test)]\nmod tests {}\nfn f() { crate::a::g(); }\n",
            ),
        ]);
        let (circles, report) = find_circles(&files, 50);
        assert_eq!(names(&circles), ["crate: a -> b"], "{report}");
        assert_eq!(circles[0].sites, ["src/a.rs:1", "src/b.rs:3"]);
    }

    #[test]
    fn maps_files_to_modules_with_path_attributes() {
        let files = crate_of(&[
            ("lib.rs", "pub mod cli;\npub mod x;\n"),
            (
                "cli/mod.rs",
                "#[path = \"gen.rs\"]\nmod gen_cmd;\nmod other;\n",
            ),
            ("cli/gen.rs", "use super::other::A;\n"),
            ("cli/other.rs", "use super::gen_cmd::B;\n"),
            (
                "x.rs",
                "pub mod op { pub fn f() { super::g() } }\nfn g() {}\n",
            ),
        ]);
        let (modules, deps, notes) = analyse(&files);
        assert!(notes.is_empty(), "{notes:?}");
        assert!(modules.contains(&vec!["cli".to_string(), "gen_cmd".to_string()]));
        assert!(modules.contains(&vec!["x".to_string(), "op".to_string()]));
        assert!(
            deps.iter()
                .any(|d| show(&d.from) == "x::op" && show(&d.to) == "x")
        );
        let (circles, report) = find_circles(&files, 50);
        assert_eq!(names(&circles), ["cli: gen_cmd -> other"], "{report}");
    }
}
