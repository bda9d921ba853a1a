//! The documentation's examples are tests: every ```` ```console ```` (or ```` ```trycmd ````)
//! block of README.md and docs/*.md is run with trycmd against this build of `umbra`, and its
//! output must be the one the block shows (`[..]` elides within a line, `...` whole lines).
//!
//! The commands run from a fresh directory that links every top-level entry of the repository
//! (scenarios/, data/, docs/, …) but not out/ or target/, so paths read like the repository
//! root's, and what an example writes to a new path (`--out out/…`) lands in that directory, not
//! in the checkout.
//!
//! To rewrite the blocks to what the binary prints now:
//! `TRYCMD=overwrite cargo test --release -p umbra-cli --test docs_examples`.

#![cfg(unix)]

use std::path::{Path, PathBuf};

/// The repository's root.
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// A fenced block of a Markdown file, as trycmd sees it: a fence of three or more backticks at
/// the start of a line, closed by a line starting with the same backticks.
struct Block {
    /// The 1-based line of the opening fence.
    line: usize,
    /// The info string (language and attributes).
    info: String,
    /// The block's first line, if any.
    first: Option<String>,
}

impl Block {
    /// Whether trycmd runs it: info string `console` or `trycmd` without `ignore`, or none.
    fn runs(&self) -> bool {
        let mut words = self.info.split(',');
        match words.next().unwrap_or("") {
            "" => true,
            "console" | "trycmd" => !words.any(|w| w == "ignore"),
            _ => false,
        }
    }
}

/// The fenced blocks of `text`, and the lines of fences trycmd does not see (indented ones).
fn blocks(text: &str) -> (Vec<Block>, Vec<usize>) {
    let lines: Vec<&str> = text.lines().collect();
    let (mut found, mut indented) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let ticks = line.len() - line.trim_start_matches('`').len();
        if ticks >= 3 {
            let fence = &line[..ticks];
            found.push(Block {
                line: i + 1,
                info: line[ticks..].trim().to_owned(),
                first: lines.get(i + 1).map(|l| (*l).to_owned()),
            });
            i += 1;
            while i < lines.len() && !lines[i].starts_with(fence) {
                i += 1;
            }
        } else if line.trim_start().starts_with("```") {
            indented.push(i + 1);
        }
        i += 1;
    }
    (found, indented)
}

/// Whether `path`'s text holds at least one block trycmd runs.
fn has_examples(path: &Path) -> bool {
    blocks(&std::fs::read_to_string(path).unwrap()).0.iter().any(Block::runs)
}

/// The documents the examples are read from: README.md and every docs/*.md holding a console
/// block, found by listing docs/ (a new page with examples is read without any change here).
fn example_docs() -> Vec<PathBuf> {
    let root = repo();
    let mut docs = vec![root.join("README.md")];
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            docs.push(path);
        }
    }
    docs.retain(|p| has_examples(p));
    docs.sort();
    docs
}

/// Every Markdown file of the repository (outside target/ and hidden directories).
fn all_markdown(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let entry = entry.unwrap();
        let path = entry.path();
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') || name == "target" {
            continue;
        }
        let kind = entry.file_type().unwrap();
        if kind.is_dir() {
            all_markdown(&path, found);
        } else if (kind.is_file() || kind.is_symlink()) && name.ends_with(".md") {
            found.push(path);
        }
    }
}

/// A fresh working directory for the examples: a link to each top-level entry of the
/// repository, except target/, out/ and hidden ones.
fn sandbox() -> tempfile::TempDir {
    let dir = tempfile::Builder::new().prefix("umbra-docs-").tempdir().unwrap();
    for entry in std::fs::read_dir(repo()).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name();
        let text = name.to_string_lossy();
        if text.starts_with('.') || text == "target" || text == "out" {
            continue;
        }
        std::os::unix::fs::symlink(entry.path(), dir.path().join(&name)).unwrap();
    }
    dir
}

/// Each document's console blocks, run by trycmd from the scratch directory.
#[test]
fn docs_examples() {
    let docs = example_docs();
    let dir = sandbox();
    // trycmd runs a Markdown file's commands in the current directory.
    std::env::set_current_dir(dir.path()).unwrap();
    let cases = trycmd::TestCases::new();
    cases
        .register_bin("umbra", trycmd::cargo::cargo_bin!("umbra"))
        .env("NO_COLOR", "1")
        .timeout(std::time::Duration::from_secs(60));
    for doc in &docs {
        cases.case(doc);
    }
    cases.run();
    drop(cases);
    std::env::set_current_dir(repo()).unwrap();
}

/// Coverage cannot shrink silently: every Markdown file of the repository that holds a block
/// trycmd runs is one the examples are read from; no console block is indented (trycmd would
/// not see it); and no block of `$ ` commands has another info string (trycmd would skip it).
#[test]
fn every_console_block_is_read() {
    let read = example_docs();
    assert!(read.contains(&repo().join("README.md")), "README.md's console blocks are not read: {read:?}");
    let mut all = Vec::new();
    all_markdown(&repo(), &mut all);
    assert!(all.iter().any(|p| p.ends_with("docs/model.md")), "docs/ not listed: {all:?}");
    for path in &all {
        let text = std::fs::read_to_string(path).unwrap();
        let (found, indented) = blocks(&text);
        let lines: Vec<&str> = text.lines().collect();
        for line in indented {
            assert!(
                !lines[line - 1].contains("console") && !lines[line - 1].contains("trycmd"),
                "{}:{line}: an indented console block, which trycmd does not run",
                path.display()
            );
        }
        for block in &found {
            if block.runs() {
                assert!(
                    read.contains(path),
                    "{}:{}: a block that trycmd runs (```console, ```trycmd or no info string) \
                     in a file the docs_examples test does not read (it reads README.md and \
                     docs/*.md); give a block that is no example an info string such as text",
                    path.display(),
                    block.line
                );
            } else {
                assert!(
                    !block.first.as_deref().is_some_and(|l| l.starts_with("$ ")),
                    "{}:{}: a block of `$ ` commands that is not ```console, so it is not tested",
                    path.display(),
                    block.line
                );
            }
        }
    }
}
