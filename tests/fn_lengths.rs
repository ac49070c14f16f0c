//! Issue 8 ("the longest function in src/ is under ~120 lines"): no function in `src/` is
//! longer than [`LIMIT`] lines, counted from its `fn` line to its closing brace, both
//! included — the count of `scripts/fn-lengths.py`, which prints the longest ones. The scan
//! is textual: comments, string and char literals are blanked first so that braces in them
//! do not count.
//!
//! [`ALLOWED`] is empty: every split of issue 8 is merged. An entry is an exception that must
//! say why in the commit that adds it.

use std::path::Path;

/// The longest a function in `src/` may be (lines).
const LIMIT: usize = 120;

/// Functions allowed over [`LIMIT`] (none); keep in step with `ALLOWED` in
/// scripts/fn-lengths.py.
const ALLOWED: &[&str] = &[];

/// `text` with comments and string/char literals replaced by spaces (newlines kept).
fn strip(text: &str) -> Vec<char> {
    let c: Vec<char> = text.chars().collect();
    let n = c.len();
    let mut out = c.clone();
    let blank = |out: &mut Vec<char>, a: usize, b: usize| {
        for ch in &mut out[a..b.min(n)] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    };
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < n {
        let next = |k: usize| c.get(i + k).copied().unwrap_or('\0');
        if c[i] == '/' && next(1) == '/' {
            let j = (i..n).find(|&j| c[j] == '\n').unwrap_or(n);
            blank(&mut out, i, j);
            i = j;
        } else if c[i] == '/' && next(1) == '*' {
            let (mut depth, mut j) = (1, i + 2);
            while j < n && depth > 0 {
                if c[j] == '/' && c.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if c[j] == '*' && c.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            blank(&mut out, i, j);
            i = j;
        } else if c[i] == 'r' && (i == 0 || !ident(c[i - 1])) && matches!(next(1), '"' | '#') {
            let hashes = (i + 1..n).take_while(|&j| c[j] == '#').count();
            if c.get(i + 1 + hashes) != Some(&'"') {
                i += 1;
                continue;
            }
            let mut j = i + 2 + hashes;
            while j < n && !(c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#'))) {
                j += 1;
            }
            let end = j + 1 + hashes;
            blank(&mut out, i, end);
            i = end;
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < n && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            blank(&mut out, i, j + 1);
            i = j + 1;
        } else if c[i] == '\'' {
            // a char literal ('x', '\n', '\u{..}'), else a lifetime ('a)
            let end = if next(1) == '\\' {
                (i + 3..n).find(|&j| c[j] == '\'').map(|j| j + 1)
            } else if next(2) == '\'' {
                Some(i + 3)
            } else {
                None
            };
            match end {
                Some(e) => {
                    blank(&mut out, i, e);
                    i = e;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out
}

/// `(name, first line, lines)` of every function with a body in the stripped `code`.
fn functions(module: &str, code: &[char]) -> Vec<(String, usize, usize)> {
    let n = code.len();
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let line_of = |at: usize| 1 + code[..at].iter().filter(|&&ch| ch == '\n').count();
    let mut found = Vec::new();
    for i in 0..n.saturating_sub(2) {
        if code[i] != 'f' || code[i + 1] != 'n' || (i > 0 && ident(code[i - 1])) {
            continue;
        }
        let mut j = i + 2;
        if !code[j].is_whitespace() {
            continue;
        }
        while j < n && code[j].is_whitespace() {
            j += 1;
        }
        let start = j;
        while j < n && ident(code[j]) {
            j += 1;
        }
        if j == start {
            continue;
        }
        let name: String = code[start..j].iter().collect();
        // the body: the first `{` outside brackets after the name; a `;` first means none
        let mut depth = 0i32;
        let mut body = None;
        while j < n {
            let prev = if j > 0 { code[j - 1] } else { ' ' };
            match code[j] {
                '(' | '[' => depth += 1,
                '<' if prev != '-' => depth += 1,
                ')' | ']' => depth -= 1,
                '>' if prev != '-' && prev != '=' => depth -= 1,
                ';' if depth <= 0 => break,
                '{' if depth <= 0 => {
                    body = Some(j);
                    break;
                }
                _ => {}
            }
            j += 1;
        }
        let Some(open) = body else { continue };
        let mut braces = 0i32;
        let mut k = open;
        while k < n {
            match code[k] {
                '{' => braces += 1,
                '}' => {
                    braces -= 1;
                    if braces == 0 {
                        break;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        let (first, last) = (line_of(i), line_of(k.min(n - 1)));
        let full = if module.is_empty() {
            name
        } else {
            format!("{module}::{name}")
        };
        found.push((full, first, last - first + 1));
    }
    found
}

/// Every `.rs` file below `dir`.
fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src/ is readable") {
        let p = e.expect("a folder entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `refine::grid` for crates/sweep/src/refine/grid.rs, `cli` for src/cli/mod.rs (below one of the roots).
fn module_path(src: &Path, file: &Path) -> String {
    let rel = file
        .strip_prefix(src)
        .expect("below src/")
        .with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts.join("::")
}

#[test]
fn scanner_counts_a_function_from_fn_line_to_closing_brace() {
    let code = "fn a() {\n    let s = \"}\"; // }\n    let c = '}';\n}\n\nfn b<'x>(v: &'x str) -> impl Fn() -> usize {\n    move || v.len()\n}\n";
    let f = functions("m", &strip(code));
    println!("found: {f:?}; expected m::a 1..4 (4 lines), m::b 6..8 (3 lines)");
    assert_eq!(
        f,
        vec![("m::a".to_string(), 1, 4), ("m::b".to_string(), 6, 3)]
    );
}

#[test]
fn no_function_in_src_is_over_120_lines() {
    // The binary's src/ and every layer crate's crates/<name>/src/.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut roots = vec![root.join("src")];
    for e in std::fs::read_dir(root.join("crates")).expect("crates/ is readable") {
        roots.push(e.expect("a folder entry").path().join("src"));
    }
    roots.sort();
    let mut all = Vec::new();
    for src in &roots {
        let mut files = Vec::new();
        rust_files(src, &mut files);
        for f in &files {
            let text = std::fs::read_to_string(f).expect("a readable source file");
            for (name, line, len) in functions(&module_path(src, f), &strip(&text)) {
                all.push((len, name, format!("{}:{line}", f.display())));
            }
        }
    }
    all.sort_by_key(|f| std::cmp::Reverse(f.0));
    println!("longest functions in src/ (limit {LIMIT} lines):");
    for (len, name, place) in all.iter().take(10) {
        let note = if ALLOWED.contains(&name.as_str()) {
            "  (allowed for now)"
        } else {
            ""
        };
        println!("{len:5}  {name}  {place}{note}");
    }
    assert!(
        all.len() > 100,
        "the scan found only {} functions: it does not read src/",
        all.len()
    );
    let over: Vec<String> = all
        .iter()
        .filter(|(len, name, _)| *len > LIMIT && !ALLOWED.contains(&name.as_str()))
        .map(|(len, name, place)| format!("{name} ({place}): {len} lines"))
        .collect();
    assert!(
        over.is_empty(),
        "functions over {LIMIT} lines (split them into named steps): {over:#?}"
    );
}
