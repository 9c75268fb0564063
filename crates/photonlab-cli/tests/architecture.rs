//! The shape of the workspace, checked on the sources themselves so that it stays
//! true: crates depend only on the layers below them, no module import loop in any crate, no
//! library file over 800 lines of non-test code, no CLI flag text in the libraries' strings,
//! no command importing another command, every library source file on the map of
//! `ARCHITECTURE.md`, and no issue numbers in what users and maintainers read.
//!
//! A "module import" is a `crate::a::b` or `super::x` path in a file's non-test code, resolved
//! to the longest module it names. A child naming its own ancestor (`super::` in a submodule,
//! the usual Rust idiom for sharing a parent's private items) is not a loop; two siblings, or
//! two unrelated modules, naming each other directly or through others, are.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("readable directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `a::b` for `src/a/b.rs` or `src/a/b/mod.rs`; `""` for the crate root.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).expect("file under src");
    let mut parts: Vec<String> = rel
        .with_extension("")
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

/// The file's code before its `#[cfg(test)]` module (test modules sit at the end of a file;
/// files named `tests.rs` are test code as a whole).
fn non_test_code(file: &Path) -> String {
    if file.file_name().is_some_and(|n| n == "tests.rs") {
        return String::new();
    }
    let text = fs::read_to_string(file).expect("readable source");
    let mut out = String::new();
    let lines: Vec<&str> = text.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        // `#[cfg(test)]`, maybe more attributes, then `mod …`: the test module starts here.
        if line.trim() == "#[cfg(test)]" {
            let next = lines[i + 1..]
                .iter()
                .map(|l| l.trim_start())
                .find(|l| !l.starts_with("#["));
            if next.is_some_and(|l| l.starts_with("mod ")) {
                break;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The code of a line without its `//` comment (doc comments included), string literals kept.
fn code_part(line: &str) -> &str {
    let t = line.trim_start();
    if t.starts_with("//") {
        return "";
    }
    // A `//` inside a string literal is rare in this code base; a trailing comment after code
    // is cut at the first `//` outside quotes.
    let mut in_str = false;
    let b = line.as_bytes();
    for i in 0..b.len() {
        match b[i] {
            b'"' if i == 0 || b[i - 1] != b'\\' => in_str = !in_str,
            b'/' if !in_str && b.get(i + 1) == Some(&b'/') => return &line[..i],
            _ => {}
        }
    }
    line
}

fn identifier_paths(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let path: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        let parts: Vec<String> = path
            .split("::")
            .filter(|p| !p.is_empty())
            .map(str::to_string)
            .collect();
        if !parts.is_empty() {
            out.push(parts);
        }
    }
    out
}

struct Crate {
    name: String,
    modules: BTreeMap<String, PathBuf>,
}

fn crates() -> Vec<Crate> {
    let root = workspace().join("crates");
    let mut names: Vec<_> = fs::read_dir(&root)
        .expect("crates/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("src").is_dir())
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|dir| {
            let src = dir.join("src");
            let mut files = Vec::new();
            rust_files(&src, &mut files);
            Crate {
                name: dir
                    .file_name()
                    .expect("a crate directory name")
                    .to_string_lossy()
                    .into_owned(),
                modules: files
                    .iter()
                    .map(|f| (module_of(&src, f), f.clone()))
                    .collect(),
            }
        })
        .collect()
}

fn is_ancestor(anc: &str, m: &str) -> bool {
    anc.is_empty() || m.starts_with(&format!("{anc}::"))
}

/// Module → the modules its non-test code names.
fn import_graph(c: &Crate) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, file) in &c.modules {
        let code: String = non_test_code(file)
            .lines()
            .map(code_part)
            .collect::<Vec<_>>()
            .join("\n");
        let edges = g.entry(m.clone()).or_default();
        let mut add = |target: Vec<String>| {
            for k in (1..=target.len()).rev() {
                let cand = target[..k].join("::");
                if c.modules.contains_key(&cand) {
                    if cand != *m && !is_ancestor(&cand, m) {
                        edges.insert(cand);
                    }
                    return;
                }
            }
        };
        for p in identifier_paths(&code, "crate::") {
            add(p);
        }
        let parent: Vec<String> = if m.is_empty() {
            Vec::new()
        } else {
            let mut v: Vec<String> = m.split("::").map(str::to_string).collect();
            v.pop();
            v
        };
        for p in identifier_paths(&code, "super::") {
            let mut full = parent.clone();
            full.extend(p);
            add(full);
        }
    }
    g
}

/// The strongly connected components with more than one module (Tarjan).
fn loops(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let i = t.index.len();
        t.index.insert(v, i);
        t.low.insert(v, i);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().expect("v is on the stack");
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
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_crate_has_a_module_import_loop() {
    let mut found = Vec::new();
    for c in crates() {
        for l in loops(&import_graph(&c)) {
            found.push(format!("{}: {}", c.name, l.join(" <-> ")));
        }
    }
    assert!(
        found.is_empty(),
        "module import loops:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_loop_finder_finds_loops() {
    // The checker itself: a three-module loop and a child naming its parent.
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let e = |a: &str, b: &[&str]| (a.to_string(), b.iter().map(|s| s.to_string()).collect());
    g.extend([
        e("code", &["discretize"]),
        e("discretize", &["spectrum"]),
        e("spectrum", &["code"]),
        e("snr", &["code"]),
    ]);
    assert_eq!(loops(&g), vec![vec!["code", "discretize", "spectrum"]]);
    assert_eq!(
        identifier_paths("use crate::a::{b, c}; x::crate::y; super::z(1)", "crate::"),
        vec![vec!["a".to_string()]]
    );
    assert!(is_ancestor("mire", "mire::scan") && !is_ancestor("mire", "mirex"));
}

const LIBRARIES: [&str; 5] = [
    "photonlab-core",
    "photonlab-io",
    "photonlab-flutter",
    "photonlab-nuc",
    "photonlab-app",
];

/// The layers of the workspace, bottom first: a crate may depend only on crates of a lower
/// layer (its `[dependencies]`; tests and examples may use more through
/// `[dev-dependencies]`).
const LAYERS: [&[&str]; 4] = [
    &["photonlab-core"],
    &["photonlab-io", "photonlab-flutter", "photonlab-nuc"],
    &["photonlab-app"],
    &["photonlab-cli", "photonlab-py"],
];

fn layer_of(name: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&name))
}

/// The `photonlab-*` crates named in the `[dependencies]` table of a manifest.
fn photonlab_dependencies(manifest: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if in_deps && t.starts_with("photonlab-") {
            let name: String = t
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            out.push(name);
        }
    }
    out
}

#[test]
fn crates_depend_only_on_lower_layers() {
    let mut bad = Vec::new();
    let mut seen = 0;
    for c in crates() {
        let manifest =
            fs::read_to_string(workspace().join("crates").join(&c.name).join("Cargo.toml"))
                .expect("Cargo.toml");
        let Some(own) = layer_of(&c.name) else {
            bad.push(format!("{} is on no layer of LAYERS", c.name));
            continue;
        };
        seen += 1;
        for dep in photonlab_dependencies(&manifest) {
            match layer_of(&dep) {
                Some(l) if l < own => {}
                _ => bad.push(format!("{} -> {dep}", c.name)),
            }
        }
    }
    assert_eq!(seen, LAYERS.iter().map(|l| l.len()).sum::<usize>());
    assert!(
        bad.is_empty(),
        "dependencies against the layers:\n{}",
        bad.join("\n")
    );
    // The checker itself: dev-dependencies do not count, a same-layer dependency does.
    let m = "[dependencies]\nphotonlab-core.workspace = true\n[dev-dependencies]\nphotonlab-io = { path = \"x\" }\n";
    assert_eq!(photonlab_dependencies(m), vec!["photonlab-core"]);
}

#[test]
fn the_nuc_algorithms_use_no_io_or_front_end_code() {
    let manifest = fs::read_to_string(workspace().join("crates/photonlab-nuc/Cargo.toml"))
        .expect("Cargo.toml");
    assert_eq!(photonlab_dependencies(&manifest), vec!["photonlab-core"]);
}

/// The word `issue`, an optional space or hyphen, then a digit, in any case: a project's
/// history in a name or a text.
fn names_an_issue(line: &str) -> bool {
    let l = line.to_ascii_lowercase();
    let b = l.as_bytes();
    let mut from = 0;
    while let Some(i) = l[from..].find("issue") {
        let mut k = from + i + 5;
        if matches!(b.get(k), Some(b' ' | b'-')) {
            k += 1;
        }
        if b.get(k).is_some_and(u8::is_ascii_digit) {
            return true;
        }
        from += i + 5;
    }
    false
}

#[test]
fn no_issue_numbers_in_code_docs_or_tests() {
    // Built at run time so that this file does not name an issue itself.
    let w = "Issue";
    assert!(names_an_issue(&format!("see {w} 17")) && names_an_issue(&format!("rule {w}6")));
    assert!(
        names_an_issue(&format!("the {w}-6 rule")) && !names_an_issue("an issue with 6 frames")
    );
    let root = workspace();
    let mut files = Vec::new();
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(rd) = fs::read_dir(dir) else { return };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| {
                ["rs", "md", "py", "pyi", "toml", "sh"].contains(&&*x.to_string_lossy())
            }) {
                out.push(p);
            }
        }
    }
    for d in [
        "crates",
        "docs",
        "tests",
        "experiments",
        "tools",
        "examples",
        "scripts",
    ] {
        walk(&root.join(d), &mut files);
    }
    files.push(root.join("README.md"));
    files.push(root.join("ARCHITECTURE.md"));
    let mut hits = Vec::new();
    for f in files {
        let Ok(text) = fs::read_to_string(&f) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if names_an_issue(line) {
                hits.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(hits.is_empty(), "issue numbers:\n{}", hits.join("\n"));
}

#[test]
fn the_readme_is_short() {
    let readme = fs::read_to_string(workspace().join("README.md")).expect("README.md");
    let n = readme.lines().count();
    assert!(n <= 200, "README.md has {n} lines; depth goes to docs/");
    assert!(
        workspace().join("CHANGELOG.md").is_file(),
        "CHANGELOG.md carries the history"
    );
}

#[test]
fn no_library_file_is_over_800_lines_of_code() {
    let mut big = Vec::new();
    for c in crates()
        .into_iter()
        .filter(|c| LIBRARIES.contains(&c.name.as_str()))
    {
        for file in c.modules.values() {
            // Lines of code: comments (doc comments and their examples included) and blank
            // lines do not make a file hold more than one concern.
            let n = non_test_code(file)
                .lines()
                .filter(|l| !code_part(l).trim().is_empty())
                .count();
            if n > 800 {
                big.push(format!("{}: {n} lines", file.display()));
            }
        }
    }
    assert!(
        big.is_empty(),
        "library files over 800 lines of non-test code:\n{}",
        big.join("\n")
    );
}

#[test]
fn the_libraries_carry_no_flag_text() {
    // `--name` inside a string literal of library code: an error message or a result written
    // in the CLI's words. Doc comments may mention the CLI; the strings users get may not.
    let mut hits = Vec::new();
    for c in crates()
        .into_iter()
        .filter(|c| LIBRARIES.contains(&c.name.as_str()))
    {
        for file in c.modules.values() {
            for (i, line) in non_test_code(file).lines().enumerate() {
                let code = code_part(line);
                let mut in_str = false;
                let b = code.as_bytes();
                for k in 0..b.len() {
                    if b[k] == b'"' && (k == 0 || b[k - 1] != b'\\') {
                        in_str = !in_str;
                    } else if in_str
                        && b[k] == b'-'
                        && b.get(k + 1) == Some(&b'-')
                        && b.get(k + 2).is_some_and(u8::is_ascii_lowercase)
                        && (k == 0 || !b[k - 1].is_ascii_alphanumeric())
                    {
                        hits.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
                        break;
                    }
                }
            }
        }
    }
    assert!(
        hits.is_empty(),
        "flag text in library strings:\n{}",
        hits.join("\n")
    );
}

#[test]
fn no_command_imports_another_and_the_demo_calls_no_command() {
    let cli = crates()
        .into_iter()
        .find(|c| c.name == "photonlab-cli")
        .expect("the CLI crate");
    let g = import_graph(&cli);
    let mut bad = Vec::new();
    for (m, targets) in &g {
        for t in targets {
            let cmd_to_cmd = m.starts_with("commands::") && t.starts_with("commands::");
            let demo_to_cmd = m.starts_with("demo") && t.starts_with("commands");
            if cmd_to_cmd || demo_to_cmd {
                bad.push(format!("{m} -> {t}"));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "CLI modules importing commands:\n{}",
        bad.join("\n")
    );
}

/// `src/{a,b}.rs` → `src/a.rs src/b.rs` for every backticked token of the map (one brace
/// group per token, as the map writes them), appended to the map's text.
fn expand_braces(map: &str) -> String {
    let mut out = String::from(map);
    for token in map.split('`').skip(1).step_by(2) {
        if let (Some(a), Some(b)) = (token.find('{'), token.find('}')) {
            if a < b {
                for item in token[a + 1..b].split(',') {
                    out.push_str(&format!(
                        " {}{}{} ",
                        &token[..a],
                        item.trim(),
                        &token[b + 1..]
                    ));
                }
            }
        }
    }
    out
}

#[test]
fn the_architecture_map_names_every_library_file() {
    let map = fs::read_to_string(workspace().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let map = expand_braces(&map);
    assert!(expand_braces("`src/{a, b}.rs`").contains(" src/b.rs "));
    let mut missing = Vec::new();
    for c in crates() {
        let src = workspace().join("crates").join(&c.name).join("src");
        for file in c.modules.values() {
            let rel = file
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            let stem = Path::new(&rel)
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            // A file is on the map when its path under src/ or its own name (`scan.rs`,
            // `mire/`) appears there.
            let named = map.contains(&rel)
                || map.contains(&format!("{stem}.rs"))
                || (stem == "mod"
                    && Path::new(&rel)
                        .parent()
                        .and_then(|p| p.file_name())
                        .is_some_and(|d| map.contains(&format!("{}/", d.to_string_lossy()))))
                || matches!(stem.as_str(), "lib" | "main" | "tests")
                // One file per subcommand, named after it, is the map's own rule.
                || (rel.starts_with("commands/") && map.contains("commands/<cmd>.rs"));
            if !named {
                missing.push(format!("{}/src/{rel}", c.name));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "files missing from ARCHITECTURE.md:\n{}",
        missing.join("\n")
    );
}
