//! The documents against the tree, so that they cannot go stale: ARCHITECTURE.md names every
//! source file and script (its "Every file" list), every repository path that README.md,
//! ARCHITECTURE.md or `docs/` names exists, and no committed text file holds an absolute
//! path of one machine.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The files of the tree: tracked, or new and not ignored (what the next commit holds).
fn files() -> Vec<String> {
    let out = Command::new("git")
        .args(["ls-files", "--cached", "--others", "--exclude-standard"])
        .current_dir(root())
        .output()
        .expect("git lists the tree");
    assert!(out.status.success(), "git ls-files: {}", String::from_utf8_lossy(&out.stderr));
    let mut files: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter(|f| root().join(f).is_file())
        .map(str::to_owned)
        .collect();
    files.sort();
    files.dedup();
    files
}

/// The extensions of source files.
const CODE: [&str; 8] = ["rs", "py", "c", "sh", "lua", "js", "html", "css"];

/// Whether a name ends in a source extension.
fn is_code_name(name: &str) -> bool {
    Path::new(name).extension().and_then(|e| e.to_str()).is_some_and(|e| CODE.contains(&e))
}

/// Source files and scripts: code by its extension, and files without one that start with `#!`.
fn is_source(path: &str) -> bool {
    if Path::new(path).extension().is_some() {
        return is_code_name(path);
    }
    std::fs::read(root().join(path)).map(|b| b.starts_with(b"#!")).unwrap_or(false)
}

/// The documents whose paths are checked.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![root().join("README.md"), root().join("ARCHITECTURE.md")];
    let mut dir: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    dir.extend(
        std::fs::read_dir(root().join("docs/figures"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    dir.sort();
    docs.extend(dir);
    docs
}

/// `(folder, rest of the line)` of each line `- `folder/`: ...` of ARCHITECTURE.md's file list.
fn file_list(architecture: &str) -> Vec<(String, String)> {
    let list = architecture.split("\n## Every file\n").nth(1).expect("ARCHITECTURE.md has an \"Every file\" section");
    list.lines()
        .filter_map(|line| line.strip_prefix("- `"))
        .filter_map(|line| line.split_once("`: "))
        .map(|(folder, rest)| (folder.to_owned(), rest.to_owned()))
        .collect()
}

/// The code spans of a text (between single backticks).
fn spans(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// The code spans of a line of the file list outside parentheses: the files, not what
/// their descriptions mention.
fn listed(rest: &str) -> Vec<&str> {
    let (mut depth, mut start, mut names) = (0usize, None, Vec::new());
    for (i, c) in rest.char_indices() {
        match (c, start) {
            ('`', None) => start = Some(i + 1),
            ('`', Some(from)) => {
                if depth == 0 {
                    names.push(&rest[from..i]);
                }
                start = None;
            }
            ('(', None) => depth += 1,
            (')', None) => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    names
}

#[test]
fn architecture_names_every_source_file() {
    let architecture = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let list = file_list(&architecture);
    let missing: Vec<_> = files()
        .into_iter()
        .filter(|f| is_source(f))
        .filter(|f| {
            !list
                .iter()
                .any(|(folder, rest)| f.strip_prefix(folder.as_str()).is_some_and(|name| listed(rest).contains(&name)))
        })
        .collect();
    assert!(missing.is_empty(), "ARCHITECTURE.md (\"Every file\") does not name {missing:#?}");
    let absent: Vec<_> = list
        .iter()
        .flat_map(|(folder, rest)| listed(rest).into_iter().map(move |s| format!("{folder}{s}")))
        .filter(|p| !p.contains(' ') && is_code_name(p) && !root().join(p).exists())
        .collect();
    assert!(absent.is_empty(), "ARCHITECTURE.md lists files that do not exist: {absent:#?}");
}

/// `{a,b}` alternatives expanded: `x-{T,n}.json` is `x-T.json` and `x-n.json`.
fn expand(path: &str) -> Vec<String> {
    match (path.find('{'), path.find('}')) {
        (Some(open), Some(close)) if open < close => path[open + 1..close]
            .split(',')
            .flat_map(|alt| expand(&format!("{}{alt}{}", &path[..open], &path[close + 1..])))
            .collect(),
        _ => vec![path.to_owned()],
    }
}

/// The repository paths a document names: code spans that start with a top-level folder or
/// are a top-level file, and the targets of its relative links (from the document's folder).
fn named_paths(doc: &Path, text: &str) -> Vec<PathBuf> {
    const TOP: [&str; 10] =
        ["src/", "api/", "fmu/", "tests/", "docs/", "examples/", "studies/", "benches/", "benchmarks/", ".ci/"];
    const FILES: [&str; 6] =
        ["README.md", "ARCHITECTURE.md", "openapi.yaml", "Cargo.toml", "Cargo.lock", "rustfmt.toml"];
    let mut paths = Vec::new();
    for span in spans(text) {
        let Some(token) = span.split_whitespace().next() else { continue };
        let token = token.split(['#', ':']).next().unwrap().trim_end_matches([',', ')', '.', ';']);
        let is_path = TOP.iter().any(|t| token.starts_with(t)) || FILES.contains(&token);
        // What the tests and the programs write, not the tree.
        const WRITTEN: [&str; 2] = ["tests/.venv", "tests/explorer/artifacts"];
        if WRITTEN.iter().any(|w| token.starts_with(w)) {
            continue;
        }
        // Placeholders and patterns name no one file.
        if !is_path
            || token.contains(['*', '<', '$', '['])
            || token.chars().any(|c| c.is_ascii_uppercase() && token.contains("NAME"))
        {
            continue;
        }
        paths.extend(expand(token).into_iter().map(|p| root().join(p)));
    }
    let dir = doc.parent().unwrap();
    for link in text.split("](").skip(1) {
        let target = link.split(')').next().unwrap().split('#').next().unwrap();
        if target.is_empty()
            || target.contains(char::is_whitespace)
            || target.contains("://")
            || target.starts_with("mailto:")
        {
            continue;
        }
        paths.push(dir.join(target));
    }
    paths
}

#[test]
fn every_path_the_documents_name_exists() {
    let names: BTreeSet<String> =
        files().iter().filter_map(|f| Path::new(f).file_name().and_then(|n| n.to_str()).map(str::to_owned)).collect();
    let mut missing = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        let shown = doc.strip_prefix(root()).unwrap().display().to_string();
        for path in named_paths(&doc, &text) {
            if !path.exists() {
                missing.push(format!("{shown}: {}", path.strip_prefix(root()).unwrap_or(&path).display()));
            }
        }
        // A file named alone (`instance.rs`) must be a file of the tree somewhere.
        for span in spans(&text) {
            let name = span.trim_end_matches(['.', ',']);
            let is_file = !name.contains(['/', ' ', '*', '<', ':'])
                && [".rs", ".py", ".c"].iter().any(|ext| name.ends_with(ext) && name.len() > ext.len());
            if is_file && !names.contains(name) {
                missing.push(format!("{shown}: {name}"));
            }
        }
    }
    assert!(missing.is_empty(), "the documents name paths that do not exist:\n{}", missing.join("\n"));
}

#[test]
fn no_committed_file_holds_an_absolute_machine_path() {
    // Spelled in two parts, so that this file does not hold them.
    let machine = [["/wo", "rk/"].concat(), ["/ro", "ot/"].concat(), ["/ho", "me/"].concat()];
    let mut found = Vec::new();
    for file in files() {
        let Ok(text) = std::fs::read_to_string(root().join(&file)) else { continue }; // binary
        for (n, line) in text.lines().enumerate() {
            if machine.iter().any(|m| line.contains(m.as_str())) {
                found.push(format!("{file}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "absolute paths of one machine:\n{}", found.join("\n"));
}
