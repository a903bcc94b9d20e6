//! The repository stands alone: a user who has only a clone must be able to follow every
//! reference in it. This test reads every file that git tracks and fails if one
//!
//! - names a path outside the repository (a developer's home or work folder, the design
//!   folder that sat beside the repository, the files that lived there);
//! - cites the old external model file instead of `docs/model.md`, for example by a
//!   numbered "section N";
//! - cites a section of `docs/model.md`, `docs/verification.md`, `docs/systems.md` or
//!   `docs/fmi.md` by a name that is not a heading of that file;
//! - has a relative Markdown link that leaves the repository, points at a file that is not
//!   tracked, or at an anchor that the target's headings do not define.
//!
//! It checks the whole repository, not this crate. It lives here because `flexlink-model`
//! depends on no other crate of the workspace, so `cargo test -p flexlink-model` runs it
//! quickly. It needs a git checkout and fails without one: CI runs on a clone.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};
use std::process::Command;

/// Text that points outside the repository. Each needle is split with `concat!` so that
/// this file does not match itself.
const OUTSIDE: [&str; 9] = [
    concat!("..", "/shared"),
    concat!("shared", "/design"),
    concat!("shared", "/paper"),
    concat!("/ho", "me/"),
    concat!("/ro", "ot/"),
    concat!("/wo", "rk/"),
    concat!("/Us", "ers/"),
    concat!("performance", "-notes"),
    concat!("fmi2", "-checklist"),
];

/// The name of the old external model file, which only `docs/` has now.
const MODEL_FILE: &str = concat!("model", ".md");

/// The documents whose sections other files cite by name.
const CITED: [&str; 4] = [
    "docs/model.md",
    "docs/verification.md",
    "docs/systems.md",
    "docs/fmi.md",
];

fn repository_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crate lies inside the repository")
        .to_path_buf()
}

/// Every tracked file, as a path relative to the root with `/` separators.
fn tracked_files(root: &Path) -> Vec<String> {
    let output = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output()
        .expect("cannot run git: this check reads the tracked files of a git checkout");
    assert!(
        output.status.success(),
        "`git ls-files` failed in {}: {}; this check needs a git checkout (CI runs on a clone)",
        root.display(),
        String::from_utf8_lossy(&output.stderr).trim()
    );
    let files: Vec<String> = String::from_utf8(output.stdout)
        .expect("tracked paths are UTF-8")
        .split('\0')
        .filter(|path| !path.is_empty())
        .map(str::to_string)
        .collect();
    assert!(
        files.iter().any(|f| f == "Cargo.toml"),
        "git lists no Cargo.toml at the root"
    );
    files
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset].matches('\n').count() + 1
}

/// The headings of a Markdown text (outside fenced code), without the leading `#`s.
fn headings(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.push(line.trim_start_matches('#').trim().to_string());
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation other than `-` and `_` dropped,
/// spaces turned into `-`.
fn anchor(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// Markers that continue a wrapped comment on the next line.
const COMMENT_MARKERS: [&str; 3] = ["//!", "///", "//"];

/// Skips leading whitespace and comment markers.
fn skip_filler(text: &str) -> &str {
    let mut rest = text.trim_start();
    while let Some(after) = COMMENT_MARKERS.iter().find_map(|m| rest.strip_prefix(m)) {
        rest = after.trim_start();
    }
    rest
}

/// Drops trailing whitespace and comment markers.
fn trim_filler_end(text: &str) -> &str {
    let mut rest = text.trim_end();
    while let Some(before) = COMMENT_MARKERS.iter().find_map(|m| rest.strip_suffix(m)) {
        rest = before.trim_end();
    }
    rest
}

/// The quoted section names that follow `section` or `sections` at the start of `text`:
/// `'A'`, `'A' and 'B'`, `'A' to 'B'`, `'A', 'B'`. A name may wrap over comment lines.
fn cited_names(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut rest = skip_filler(text);
    while let Some(quoted) = rest.strip_prefix('\'') {
        let Some(end) = quoted.find('\'').filter(|&end| end <= 120) else {
            break;
        };
        let name = quoted[..end]
            .lines()
            .map(|line| skip_filler(line).trim())
            .collect::<Vec<_>>()
            .join(" ");
        names.push(name);
        rest = skip_filler(&quoted[end + 1..]);
        let separator = ["and", "to", ","]
            .iter()
            .find_map(|word| rest.strip_prefix(word));
        match separator {
            Some(after) => rest = skip_filler(after),
            None => break,
        }
    }
    names
}

/// `path` joined to the folder of `from`, normalised; `None` if it climbs out of the root.
fn resolve(from: &str, path: &str) -> Option<String> {
    let mut parts: Vec<String> = Path::new(from)
        .parent()
        .into_iter()
        .flat_map(|p| p.components())
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    for component in Path::new(path).components() {
        match component {
            Component::Normal(part) => parts.push(part.to_string_lossy().into_owned()),
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(parts.join("/"))
}

#[test]
fn no_tracked_file_points_outside_the_repository() {
    let root = repository_root();
    let files = tracked_files(&root);
    let tracked: BTreeSet<&str> = files.iter().map(String::as_str).collect();
    let read = |path: &str| {
        std::fs::read(root.join(path))
            .ok()
            .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
    };
    let cited_headings: Vec<(&str, Vec<String>)> = CITED
        .iter()
        .map(|doc| {
            let text = read(doc).unwrap_or_else(|| panic!("{doc} is missing"));
            (*doc, headings(&text))
        })
        .collect();
    let every_cited_heading: BTreeSet<&str> = cited_headings
        .iter()
        .flat_map(|(_, h)| h.iter().map(String::as_str))
        .collect();

    let mut problems = Vec::new();
    for path in &files {
        // A file deleted in the work tree but still in the index has nothing to check.
        let Some(text) = read(path) else { continue };
        let at = |offset: usize| format!("{path}:{}", line_of(&text, offset));

        for needle in OUTSIDE {
            for (offset, _) in text.match_indices(needle) {
                problems.push(format!(
                    "{}: points outside the repository ({needle})",
                    at(offset)
                ));
            }
        }

        for (offset, _) in text.match_indices(MODEL_FILE) {
            let before = &text[..offset];
            let in_repository =
                before.ends_with("docs/") || (path.starts_with("docs/") && before.ends_with("]("));
            if !in_repository {
                problems.push(format!(
                    "{}: cites {MODEL_FILE} without docs/ (the file outside the repository)",
                    at(offset)
                ));
            }
        }

        for (offset, _) in text.match_indices("section") {
            let after = text[offset..]
                .strip_prefix("sections")
                .or_else(|| text[offset..].strip_prefix("section"))
                .unwrap_or_default();
            let names = cited_names(after);
            if names.is_empty() {
                continue;
            }
            let before = trim_filler_end(&text[..offset]).trim_end_matches(',');
            let before = before.trim_end().trim_end_matches('`');
            let document = CITED.iter().find(|doc| before.ends_with(*doc));
            for name in names {
                let known = match document {
                    Some(doc) => cited_headings
                        .iter()
                        .any(|(d, h)| d == doc && h.contains(&name)),
                    None => every_cited_heading.contains(name.as_str()),
                };
                if !known {
                    problems.push(format!(
                        "{}: the cited name '{name}' is not a section heading of {}",
                        at(offset),
                        document.map_or("the cited documents", |d| d)
                    ));
                }
            }
        }

        if path.ends_with(".md") {
            for (offset, _) in text.match_indices("](") {
                let target = &text[offset + 2..];
                let Some(end) = target.find(')') else {
                    continue;
                };
                let target = target[..end].trim();
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                let (file, fragment) = match target.split_once('#') {
                    Some((file, fragment)) => (file, Some(fragment)),
                    None => (target, None),
                };
                let resolved = if file.is_empty() {
                    Some(path.clone())
                } else {
                    resolve(path, file)
                };
                let Some(resolved) = resolved else {
                    problems.push(format!(
                        "{}: link {target} leaves the repository",
                        at(offset)
                    ));
                    continue;
                };
                let folder = format!("{}/", resolved.trim_end_matches('/'));
                let exists = tracked.contains(resolved.as_str())
                    || tracked.iter().any(|f| f.starts_with(&folder));
                if !exists {
                    problems.push(format!(
                        "{}: link {target} points at {resolved}, which is not tracked",
                        at(offset)
                    ));
                    continue;
                }
                if let (Some(fragment), true) = (fragment, resolved.ends_with(".md")) {
                    let target_text = read(&resolved).unwrap_or_default();
                    if !headings(&target_text).iter().any(|h| anchor(h) == fragment) {
                        problems.push(format!(
                            "{}: link {target}: {resolved} has no heading with the anchor #{fragment}",
                            at(offset)
                        ));
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} reference(s) a clone cannot follow:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_reference_parsers_work() {
    assert_eq!(anchor("The p filter"), "the-p-filter");
    assert_eq!(anchor("s_consistency"), "s_consistency");
    assert_eq!(anchor("Errata of the paper"), "errata-of-the-paper");
    assert_eq!(
        cited_names(" 'Trajectories\n//! and disturbance' to 'Fuzzy scheduler'."),
        ["Trajectories and disturbance", "Fuzzy scheduler"]
    );
    assert_eq!(
        cited_names(" 'Collocated law' and 'Paper law';"),
        ["Collocated law", "Paper law"]
    );
    assert_eq!(trim_filler_end("docs/model.md,\n    ///"), "docs/model.md,");
    assert_eq!(cited_names(" 'Plant': N = 1..4"), ["Plant"]);
    assert_eq!(cited_names(" 4.2.4): the states").len(), 0);
    assert_eq!(
        resolve("docs/model.md", "../README.md").as_deref(),
        Some("README.md")
    );
    assert_eq!(resolve("README.md", "../outside.md"), None);
    assert_eq!(
        resolve("cosim-runner/SCENARIOS.md", "scenarios/").as_deref(),
        Some("cosim-runner/scenarios")
    );
}
