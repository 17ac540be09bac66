//! The house keeps its shape: no import circle (scripts/module-cycles.py), certify never
//! imports figures, no file of src/ above 600 lines, no unit test left in the library, every internal link of the documents
//! resolves (to a file, and to a heading where it names one), and README's layout table
//! names what the tree holds.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || name == "target" || name == "katex" {
            continue;
        }
        if p.is_dir() {
            files(&p, ext, out);
        } else if name.ends_with(ext) {
            out.push(p);
        }
    }
}

#[test]
fn the_import_graph_has_no_circle_and_certify_never_imports_figures() {
    let out = Command::new("python3").args(["scripts/module-cycles.py", "--graph"]).output().expect("python3");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("circles: none"), "{text}");
    for line in text.lines().filter(|l| l.starts_with("certify")) {
        let (_, to) = line.split_once(" -> ").unwrap_or(("", ""));
        assert!(!to.split(", ").any(|m| m.starts_with("figures")), "{line}");
    }
    // the graph is not empty: the script read the tree
    assert!(text.lines().filter(|l| l.contains(" -> ")).count() > 60, "{text}");
}

#[test]
fn no_source_file_is_longer_than_600_lines() {
    let mut rs = Vec::new();
    files(Path::new("src"), ".rs", &mut rs);
    assert!(rs.len() > 80, "{} files", rs.len());
    let long: Vec<String> = rs
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).unwrap().lines().count();
            (n > 600).then(|| format!("{} ({n} lines)", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "{long:?}");
}

/// The library is not compiled as a unit-test binary (`[lib] test = false`): a test module
/// in src/ outside the binary would never run. Its tests live in tests/it/units.
#[test]
fn the_library_holds_no_unit_test_that_would_never_run() {
    let mut rs = Vec::new();
    files(Path::new("src"), ".rs", &mut rs);
    let manifest = std::fs::read_to_string("Cargo.toml").unwrap();
    assert!(manifest.contains("[lib]\ntest = false"), "Cargo.toml no longer says [lib] test = false");
    let stray: Vec<String> = rs
        .iter()
        .filter(|p| !p.starts_with("src/bin"))
        .filter(|p| {
            std::fs::read_to_string(p).unwrap().lines().any(|l| l.trim() == "#[cfg(test)]" || l.trim() == "#[test]")
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(stray.is_empty(), "unit tests in the library, which cargo test never runs: {stray:?}");
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut out = BTreeSet::new();
    let mut fence = false;
    for line in text.lines() {
        if line.starts_with("```") {
            fence = !fence;
        }
        if fence || !line.starts_with('#') {
            continue;
        }
        let base = slug(line.trim_start_matches('#'));
        let mut s = base.clone();
        let mut k = 1;
        while !seen.insert(s.clone()) {
            s = format!("{base}-{k}");
            k += 1;
        }
        out.insert(s);
    }
    out
}

/// The targets of the Markdown links `[text](target)` of a file, code spans and fences aside.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fence = false;
    for line in text.lines() {
        if line.starts_with("```") {
            fence = !fence;
            continue;
        }
        if fence {
            continue;
        }
        // drop code spans
        let mut plain = String::new();
        let mut code = false;
        for c in line.chars() {
            if c == '`' {
                code = !code;
            } else if !code {
                plain.push(c);
            }
        }
        let b = plain.as_bytes();
        let mut i = 0;
        while let Some(k) = plain[i..].find("](") {
            let start = i + k + 2;
            let mut depth = 1;
            let mut j = start;
            while j < b.len() && depth > 0 {
                match b[j] {
                    b'(' => depth += 1,
                    b')' => depth -= 1,
                    _ => {}
                }
                j += 1;
            }
            out.push(plain[start..j.saturating_sub(1)].to_string());
            i = j.min(plain.len());
        }
    }
    out
}

#[test]
fn every_internal_link_resolves() {
    let mut md = vec![PathBuf::from("README.md")];
    for d in ["docs", "proofs", "properties", "scenarios", "examples", "results"] {
        if Path::new(d).is_dir() {
            files(Path::new(d), ".md", &mut md);
        }
    }
    let mut broken = Vec::new();
    let mut checked = 0;
    for f in &md {
        let text = std::fs::read_to_string(f).unwrap();
        let dir = f.parent().unwrap_or(Path::new("."));
        for l in links(&text) {
            if l.starts_with("http://") || l.starts_with("https://") || l.starts_with("mailto:") || l.is_empty() {
                continue;
            }
            checked += 1;
            let (path, anchor) = match l.split_once('#') {
                Some((p, a)) => (p.to_string(), Some(a.to_string())),
                None => (l.clone(), None),
            };
            let target = if path.is_empty() { f.clone() } else { dir.join(&path) };
            if !target.exists() {
                broken.push(format!("{}: {l} (no file {})", f.display(), target.display()));
                continue;
            }
            if let Some(a) = anchor {
                if target.extension().is_some_and(|e| e == "md") {
                    let heads = anchors(&std::fs::read_to_string(&target).unwrap());
                    if !heads.contains(&a) {
                        broken.push(format!("{}: {l} (no heading #{a} in {})", f.display(), target.display()));
                    }
                }
            }
        }
    }
    assert!(checked > 50, "{checked} links checked");
    assert!(broken.is_empty(), "{} broken links:\n{}", broken.len(), broken.join("\n"));
}

#[test]
fn readme_layout_table_names_the_tree() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let start = readme.find("## What is here").expect("README has its layout table");
    let table: String =
        readme[start..].lines().skip(1).take_while(|l| !l.starts_with("## ")).collect::<Vec<_>>().join("\n");
    // every path it names exists
    let mut named = BTreeSet::new();
    for span in table.split('`').skip(1).step_by(2) {
        if span.contains('/') || span.ends_with(".rs") || span.ends_with(".py") || span.ends_with(".sh") {
            named.insert(span.to_string());
        }
    }
    let missing: Vec<&String> = named
        .iter()
        .filter(|p| {
            let p = p.trim_end_matches('/');
            !(Path::new(p).exists()
                || Path::new("src/certify").join(p).exists()
                || Path::new("scripts").join(p).exists())
        })
        .collect();
    assert!(missing.is_empty(), "README's layout table names what is not there: {missing:?}");
    // every top-level module of src/ and every room of src/certify/ is in it
    let mut absent = Vec::new();
    for e in std::fs::read_dir("src").unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let entry = if e.path().is_dir() { format!("src/{name}/") } else { format!("src/{name}") };
        if name != "lib.rs" && !table.contains(&entry) {
            absent.push(entry);
        }
    }
    for e in std::fs::read_dir("src/certify").unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let entry = if e.path().is_dir() { format!("`{name}/`") } else { format!("`{name}`") };
        if name != "mod.rs" && !table.contains(&entry) {
            absent.push(format!("src/certify/{name}"));
        }
    }
    for top in [
        "python/",
        "scenarios/",
        "properties/",
        "proofs/",
        "docs/",
        "tests/it/",
        "benches/",
        "examples/",
        "figures/",
        "results/",
        "scripts/",
    ] {
        if !table.contains(&format!("`{top}`")) {
            absent.push(top.to_string());
        }
    }
    assert!(absent.is_empty(), "README's layout table leaves out {absent:?}");
}
