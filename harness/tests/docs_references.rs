//! The repository's references point into the repository: no source, script, scenario or
//! document cites a Markdown document that is not in it, an issue tracker entry or the
//! absolute path of a checkout, and every repository path they name (`docs/design.md`,
//! `plant/tests/surface.rs`, `tests/robust_leaks.rs` inside a crate, a Markdown link) exists,
//! as does every function and test that `docs/equations.md` names.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use std::path::{Path, PathBuf};

use support::workspace;

/// The top-level directories of the repository: a path naming one of them is a reference.
const ROOTS: &[&str] = &[
    "controller_fmu",
    "deploy",
    "docs",
    "fmi",
    "fmi_export",
    "fmi_import",
    "fmu_docs",
    "harness",
    "models",
    "plant",
    "plant_fmu",
    "scripts",
    "test_fmus",
    "tests",
];

/// The project's own files: sources, scripts, scenarios and documents (not the build output,
/// the venv, nor the licence texts, which are quoted verbatim).
fn project_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                let skipped = name.starts_with('.')
                    || name.starts_with("target")
                    || name == "out"
                    || name == "licenses"
                    || name == "__pycache__";
                if !skipped {
                    walk(&path, out);
                }
            } else {
                let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
                if ["rs", "md", "py", "sh", "toml", "yaml", "yml", "html", "js"].contains(&ext)
                    && !name.starts_with("LICENSE")
                {
                    out.push(path);
                }
            }
        }
    }
    let mut files = Vec::new();
    walk(&workspace(), &mut files);
    files.sort();
    assert!(files.len() > 100, "only {} files found", files.len());
    files
}

fn relative(path: &Path) -> String {
    path.strip_prefix(workspace())
        .unwrap()
        .display()
        .to_string()
}

/// Where `text` names an entry of an issue tracker, by its number or as "the" one: something
/// the reader of a clone cannot open.
fn issue_references(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let bytes = lower.as_bytes();
    let mut found = Vec::new();
    for (at, _) in lower.match_indices("issue") {
        let word_start = at == 0 || !bytes[at - 1].is_ascii_alphanumeric();
        let rest = &lower[at + "issue".len()..];
        let numbered = rest
            .trim_start_matches([' ', '#'])
            .starts_with(|c: char| c.is_ascii_digit())
            && rest.starts_with([' ', '#']);
        let the_issue =
            lower[..at].ends_with("the ") && !rest.starts_with(|c: char| c.is_ascii_alphanumeric());
        if word_start && (numbered || the_issue) {
            let end = (at + 40).min(text.len());
            let start = at.saturating_sub(20);
            found.push(text.get(start..end).unwrap_or(&text[at..]).to_owned());
        }
    }
    found
}

/// Whether `line` is a comment of Rust, Python, shell or TOML (prose, where a document is
/// cited; code and string literals name attributes and temporary files of their own).
fn is_comment(line: &str) -> bool {
    let line = line.trim_start();
    line.starts_with("//")
        || line.starts_with('#') && !line.starts_with("#[") && !line.starts_with("#!")
}

/// The Markdown document names in `text`: words ending in `.md`.
fn markdown_names(text: &str) -> Vec<String> {
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let mut found = Vec::new();
    for (at, _) in text.match_indices(".md") {
        if text[at + 3..].starts_with(word) {
            continue;
        }
        let start = text[..at].rfind(|c: char| !word(c)).map_or(0, |i| i + 1);
        if start < at {
            found.push(text[start..at + 3].to_owned());
        }
    }
    found
}

#[test]
fn nothing_cites_documents_outside_the_repository() {
    let files = project_files();
    // The documents there are, by file name.
    let documents: Vec<String> = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // This checkout's own directory: a file naming it names one machine's copy.
    let checkout = format!("{}/", workspace().display());
    let mut bad = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let prose_file = matches!(
            file.extension().and_then(|e| e.to_str()),
            Some("md" | "html")
        );
        for (n, line) in text.lines().enumerate() {
            if line.contains(checkout.as_str()) {
                bad.push(format!("{}:{}: {}", relative(&file), n + 1, line.trim()));
            }
            if prose_file || is_comment(line) {
                for doc in markdown_names(line) {
                    if !documents.contains(&doc) {
                        bad.push(format!("{}:{}: {doc}", relative(&file), n + 1));
                    }
                }
            }
            for hit in issue_references(line) {
                bad.push(format!("{}:{}: ...{hit}...", relative(&file), n + 1));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "references outside the repository:\n{}",
        bad.join("\n")
    );
}

/// Candidate repository paths in `text`: runs of path characters that start with one of
/// [`ROOTS`] and a slash, without placeholders (`<NAME>`, `*`, `{..}`, `...`).
fn named_paths(text: &str) -> Vec<String> {
    let path_char = |c: char| c.is_ascii_alphanumeric() || "_-./".contains(c);
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_alphabetic()) {
        let before = &rest[..start];
        let tail = &rest[start..];
        let len = tail.find(|c: char| !path_char(c)).unwrap_or(tail.len());
        let token = &tail[..len];
        let after = tail[len..].chars().next();
        let glued = before
            .chars()
            .last()
            .is_some_and(|c| path_char(c) || c == '$' || c == '~' || c == ':' || c == '@');
        let placeholder = matches!(after, Some('<' | '*' | '{' | '$'))
            || token.contains("...")
            || token.contains("NAME")
            || token.contains("XXXX");
        let rooted = ROOTS
            .iter()
            .any(|r| token.starts_with(r) && token[r.len()..].starts_with('/'));
        if rooted && !glued && !placeholder {
            let trimmed = token.trim_end_matches(['.', ',', ':']);
            if trimmed.len() > trimmed.find('/').unwrap() + 1 {
                found.push(trimmed.to_owned());
            }
        }
        rest = &tail[len.max(1)..];
    }
    found
}

/// The targets of Markdown links `[text](target)` that are not web addresses or anchors.
fn markdown_links(text: &str) -> Vec<String> {
    text.match_indices("](")
        .filter_map(|(at, _)| {
            let target = &text[at + 2..];
            let end = target.find(')')?;
            let target = target[..end].split('#').next().unwrap_or("");
            let web = target.contains("://") || target.starts_with("mailto:");
            (!target.is_empty() && !web).then(|| target.to_owned())
        })
        .collect()
}

#[test]
fn every_repository_path_that_is_named_exists() {
    let root = workspace();
    let mut missing = Vec::new();
    // This file's scanner samples name paths that do not exist, on purpose.
    let scanner = |f: &PathBuf| f.ends_with("harness/tests/docs_references.rs");
    for file in project_files().into_iter().filter(|f| !scanner(f)) {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        // The crate (or top-level directory) the file belongs to: `tests/x.rs` in a crate's
        // source is that crate's test.
        let first = file
            .strip_prefix(&root)
            .unwrap()
            .components()
            .next()
            .unwrap();
        let crate_dir = root.join(first);
        let mut names = named_paths(&text);
        if file.extension().is_some_and(|e| e == "md") {
            names.extend(markdown_links(&text));
        }
        for name in names {
            let name = name.trim_end_matches('/');
            let exists = [root.join(name), dir.join(name), crate_dir.join(name)]
                .iter()
                .any(|p| p.exists());
            if !exists {
                missing.push(format!("{} names {name}", relative(&file)));
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_function_and_test_the_equation_index_names_exists() {
    let index = std::fs::read_to_string(workspace().join("docs/equations.md")).unwrap();
    let sources: Vec<(PathBuf, String)> = project_files()
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "rs"))
        .map(|f| {
            let text = std::fs::read_to_string(&f).unwrap();
            (f, text)
        })
        .collect();
    let mut named = 0;
    let mut missing = Vec::new();
    for code in index.split('`').skip(1).step_by(2) {
        if code.contains('/') {
            continue; // a path: every_repository_path_that_is_named_exists
        }
        if let Some(file) = code.strip_suffix(".rs") {
            let found = sources
                .iter()
                .any(|(f, _)| f.file_stem().is_some_and(|s| s == file));
            if !found {
                missing.push(format!("file {code}"));
            }
            continue;
        }
        // `Type::method`: the type is declared and the method defined.
        let mut segments = code.rsplit("::");
        let function = segments.next().unwrap();
        let owner = segments.next();
        // `needle` followed by a character that cannot continue a name.
        let defined = |needle: &str, after: &[char]| {
            sources.iter().any(|(_, text)| {
                text.match_indices(needle).any(|(at, _)| {
                    text[at + needle.len()..]
                        .chars()
                        .next()
                        .is_some_and(|c| after.contains(&c))
                })
            })
        };
        let has_fn = defined(&format!("fn {function}"), &['(', '<']);
        let has_owner = owner.is_none_or(|o| {
            ["struct", "enum", "mod"]
                .iter()
                .any(|kind| defined(&format!("{kind} {o}"), &[' ', '<', ';', '(', '{']))
        });
        if !(has_fn && has_owner) {
            missing.push(code.to_owned());
        }
        named += 1;
    }
    assert!(named > 30, "only {named} names found in docs/equations.md");
    assert!(
        missing.is_empty(),
        "docs/equations.md names what does not exist: {missing:?}"
    );
}

#[test]
fn the_scanners_find_what_they_look_for() {
    // The samples are put together here, so that this file cites no tracker entry itself.
    let word = "issue";
    let numbered = format!("see {word} 11 and {}{} #7", "I", &word[1..]);
    assert_eq!(issue_references(&numbered).len(), 2);
    assert_eq!(
        issue_references(&format!("the figures of the {word}.")).len(),
        1
    );
    assert!(issue_references("issues a warning; reissue 3").is_empty());
    assert_eq!(
        markdown_names("see docs/design.md, NOTES.md and README.mdx"),
        ["design.md", "NOTES.md"]
    );
    assert!(is_comment("  /// see x") && is_comment("# see x") && !is_comment("#[test]"));
    assert_eq!(
        named_paths("in `docs/design.md`, (plant/tests/surface.rs). models/<NAME>.toml"),
        ["docs/design.md", "plant/tests/surface.rs"]
    );
    assert!(named_paths("$CARGO_TARGET_DIR/fmu/x target/fmu/x.fmu").is_empty());
    assert_eq!(
        markdown_links("[a](docs/x.md#top) [b](https://e.org/)"),
        ["docs/x.md"]
    );
}
