//! The house rules of ARCHITECTURE.md, checked on the source: inside the core, a layer
//! imports only the layers before it; in every crate, no two files import each other,
//! directly or around a loop. Imports are the `crate::`, `super::` and `self::` paths of
//! the code (comments and the `tests` module at the end of a file are not imports).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The core's layers in order, each the folders and files of `src/` it holds.
const LAYERS: [(&str, &[&str]); 6] = [
    ("the model", &["model"]),
    ("the documents", &["documents"]),
    ("the simulation", &["simulation"]),
    ("encodings and campaigns", &["arrow", "campaign"]),
    ("benchmark and figures", &["benchmark", "figures"]),
    ("the program", &["cli", "main"]),
];

/// A module by its path below the crate root (`["simulation", "engine"]`).
type Module = Vec<String>;

/// The `.rs` files below `dir`, by module path.
fn modules(dir: &Path) -> BTreeMap<Module, PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<Module, PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let relative = path.strip_prefix(root).unwrap().with_extension("");
                let mut module: Module = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
                if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
                    module.pop();
                }
                out.insert(module, path);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// The code of a file without comments, string contents and its trailing test module.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if rest.starts_with("//") {
            rest = rest.find('\n').map_or("", |i| &rest[i..]);
        } else if rest.starts_with("/*") {
            rest = rest.find("*/").map_or("", |i| &rest[i + 2..]);
        } else if c == '"' {
            let end = rest[1..].char_indices().find(|&(i, ch)| ch == '"' && !rest[1..][..i].ends_with('\\'));
            rest = end.map_or("", |(i, _)| &rest[i + 2..]);
            out.push_str("\"\"");
        } else {
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// The paths `text` names from `crate`, `super` or `self`, each as its segments after the
/// root it starts from (the module it starts from resolved), braces expanded one level.
fn paths(text: &str, module: &Module) -> Vec<Module> {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = Vec::new();
    for root in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(at) = text[from..].find(root) {
            let start = from + at;
            from = start + root.len();
            if text[..start].chars().next_back().is_some_and(ident) {
                continue;
            }
            let base: Module = match root {
                "crate::" => Vec::new(),
                "super::" => module[..module.len().saturating_sub(1)].to_vec(),
                _ => module.clone(),
            };
            let tail: String = text[from..].chars().take_while(|&c| ident(c) || c == ':' || c == '{').collect();
            let mut segments: Vec<String> =
                tail.split("::").take_while(|s| !s.is_empty() && !s.contains('{')).map(str::to_owned).collect();
            let mut base = base;
            while segments.first().is_some_and(|s| s == "super") {
                base.pop();
                segments.remove(0);
            }
            if tail.starts_with('{') || tail.contains("::{") {
                let open = from + tail.find('{').unwrap();
                let close = open + text[open..].find('}').unwrap_or(0);
                for item in text[open + 1..close].split(',') {
                    let item: Vec<String> = item
                        .trim()
                        .split("::")
                        .map(|s| s.chars().take_while(|&c| ident(c)).collect::<String>())
                        .filter(|s| !s.is_empty())
                        .collect();
                    out.push([base.clone(), segments.clone(), item].concat());
                }
            } else {
                out.push([base, segments].concat());
            }
        }
    }
    out
}

/// The file-level imports of the crate below `dir`: each module to the modules it names
/// (the longest module prefix of each path), short paths resolved through `aliases`, a
/// module's own ancestors left out (they declare it), its children in where it uses them.
fn imports(dir: &Path, aliases: &BTreeMap<String, Module>) -> BTreeMap<Module, BTreeSet<Module>> {
    let files = modules(dir);
    let codes: BTreeMap<&Module, String> =
        files.iter().map(|(m, path)| (m, code(&std::fs::read_to_string(path).unwrap()))).collect();
    let mut graph = BTreeMap::new();
    for module in files.keys() {
        let mut names = BTreeSet::new();
        for mut target in paths(&codes[module], module) {
            if let Some(full) = target.first().and_then(|first| aliases.get(first)) {
                target.splice(0..1, full.iter().cloned());
            }
            let mut found = (1..=target.len()).rev().map(|n| target[..n].to_vec()).find(|m| files.contains_key(m));
            // An item a folder module re-exports (`crate::routes::FmiVersion`) comes from the
            // file below it that defines it.
            if let Some(item) = found.as_ref().and_then(|f| target.get(f.len())) {
                let folder = found.clone().unwrap();
                if !defines(&codes[&folder], item) {
                    let below =
                        codes.iter().find(|(m, text)| m.starts_with(&folder) && **m != &folder && defines(text, item));
                    found = below.map(|(m, _)| (*m).clone()).or(found);
                }
            }
            if let Some(found) = found.filter(|m| m != module && !module.starts_with(m)) {
                names.insert(found);
            }
        }
        // A folder module depends on the children it names by relative paths (`campaigns::create`).
        let children = files.keys().filter(|m| m.len() == module.len() + 1 && m.starts_with(module));
        names.extend(children.filter(|child| names_relative(&codes[module], child.last().unwrap())).cloned());
        graph.insert(module.clone(), names);
    }
    graph
}

/// Whether `code` names something of its child module `child` by a relative path
/// (`child::item`, not `self::child::item`, which [`paths`] sees).
fn names_relative(code: &str, child: &str) -> bool {
    code.match_indices(&format!("{child}::")).any(|(at, _)| {
        let before = code[..at].chars().next_back();
        !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
    })
}

/// Whether `code` defines an item called `name`.
fn defines(code: &str, name: &str) -> bool {
    ["struct", "enum", "fn", "trait", "type", "const", "static", "mod", "union"].iter().any(|kind| {
        code.match_indices(&format!("{kind} {name}")).any(|(at, found)| {
            let after = code[at + found.len()..].chars().next();
            !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
        })
    })
}

/// The groups of modules that import each other around a loop (Tarjan's components of
/// more than one module).
fn circles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    struct Search<'a> {
        graph: &'a BTreeMap<Module, BTreeSet<Module>>,
        index: BTreeMap<&'a Module, (usize, usize)>,
        stack: Vec<&'a Module>,
        found: Vec<Vec<Module>>,
    }
    impl<'a> Search<'a> {
        fn visit(&mut self, v: &'a Module) {
            let n = self.index.len();
            self.index.insert(v, (n, n));
            self.stack.push(v);
            for w in &self.graph[v] {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let low = self.index[w].1.min(self.index[v].1);
                    self.index.get_mut(v).unwrap().1 = low;
                } else if self.stack.contains(&w) {
                    let low = self.index[w].0.min(self.index[v].1);
                    self.index.get_mut(v).unwrap().1 = low;
                }
            }
            if self.index[v].0 == self.index[v].1 {
                let at = self.stack.iter().rposition(|m| *m == v).unwrap();
                let group: Vec<Module> = self.stack.drain(at..).cloned().collect();
                if group.len() > 1 {
                    self.found.push(group);
                }
            }
        }
    }
    let mut search = Search { graph, index: BTreeMap::new(), stack: Vec::new(), found: Vec::new() };
    for v in graph.keys() {
        if !search.index.contains_key(v) {
            search.visit(v);
        }
    }
    search.found
}

/// The short paths of the core's `lib.rs` (`pub use model::{plant, ...}`): `plant` -> `model::plant`.
fn core_aliases(lib: &str) -> BTreeMap<String, Module> {
    let mut aliases = BTreeMap::new();
    for line in lib.lines().filter_map(|l| l.strip_prefix("pub use ")) {
        let Some((folder, items)) = line.split_once("::{") else { continue };
        for item in items.trim_end_matches("};").split(',') {
            aliases.insert(item.trim().to_owned(), vec![folder.to_owned(), item.trim().to_owned()]);
        }
    }
    aliases
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn each_layer_of_the_core_imports_only_the_layers_before_it() {
    let src = root().join("src");
    let aliases = core_aliases(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    assert!(aliases.contains_key("plant") && aliases.contains_key("engine"), "{aliases:?}");
    let layer = |m: &Module| m.first().and_then(|top| LAYERS.iter().position(|(_, tops)| tops.contains(&top.as_str())));
    let graph = imports(&src, &aliases);
    let mut wrong = Vec::new();
    for (module, names) in &graph {
        let Some(own) = layer(module) else { continue };
        for name in names {
            if layer(name).is_some_and(|theirs| theirs > own) {
                wrong.push(format!(
                    "{} ({}) imports {} ({})",
                    module.join("/"),
                    LAYERS[own].0,
                    name.join("/"),
                    LAYERS[layer(name).unwrap()].0
                ));
            }
        }
    }
    for (module, _) in modules(&src) {
        let top = module.first().map(String::as_str).unwrap_or("lib");
        assert!(top == "lib" || layer(&module).is_some(), "src/{} is in no layer: add it to LAYERS", module.join("/"));
    }
    assert!(wrong.is_empty(), "imports against the layers:\n{}", wrong.join("\n"));
}

#[test]
fn no_two_files_import_each_other_in_any_crate() {
    let src = root().join("src");
    let aliases = core_aliases(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    for (dir, aliases) in [
        ("src", aliases),
        ("api/src", BTreeMap::new()),
        ("fmu/src", BTreeMap::new()),
        ("fmu/packager/src", BTreeMap::new()),
        ("python/src", BTreeMap::new()),
    ] {
        let graph = imports(&root().join(dir), &aliases);
        assert!(graph.len() > 5, "{dir}: {} modules found", graph.len());
        let found: Vec<String> = circles(&graph)
            .iter()
            .map(|group| group.iter().map(|m| m.join("/")).collect::<Vec<_>>().join(" <-> "))
            .collect();
        assert!(found.is_empty(), "{dir}: import circles:\n{}", found.join("\n"));
    }
}

#[test]
fn the_checks_see_a_circle_and_a_layer_broken() {
    let dir = tempfile_dir();
    std::fs::create_dir_all(dir.join("model")).unwrap();
    std::fs::write(dir.join("lib.rs"), "pub mod model;\npub mod a;\npub mod b;\npub use model::{plant};\n").unwrap();
    std::fs::write(dir.join("model/mod.rs"), "pub mod plant;\npub use plant::Plant;\n").unwrap();
    // The model reaching up into a module that is not a layer does not count as a layer
    // break, but a loop through a brace import and a `super::` path is a circle.
    std::fs::write(dir.join("model/plant.rs"), "// crate::a in a comment\nuse crate::{a::Thing, b};\n").unwrap();
    std::fs::write(dir.join("a.rs"), "use crate::plant::Plant;\n#[cfg(test)]\nmod tests { use crate::b; }\n").unwrap();
    std::fs::write(dir.join("b.rs"), "fn f() -> super::a::Thing { todo!() }\n").unwrap();
    let aliases = core_aliases(&std::fs::read_to_string(dir.join("lib.rs")).unwrap());
    let graph = imports(&dir, &aliases);
    let m = |s: &str| s.split('/').map(str::to_owned).collect::<Module>();
    assert_eq!(graph[&m("model/plant")], [m("a"), m("b")].into_iter().collect());
    assert_eq!(graph[&m("a")], [m("model/plant")].into_iter().collect(), "the test module and comments are no imports");
    assert_eq!(graph[&m("b")], [m("a")].into_iter().collect());
    assert!(graph[&m("model")].contains(&m("model/plant")), "a folder module depends on the children it uses");
    assert_eq!(circles(&graph).len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

/// A fresh directory for [`the_checks_see_a_circle_and_a_layer_broken`].
fn tempfile_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ftc-layers-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    dir
}
