//! The repository stands alone: no file it ships points to notes outside it (the team's
//! design notes, the paper's text); what a user needs of them is in docs/ and proofs/.

use std::path::Path;

fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name == "target" || name.starts_with('.') && name != ".ci" {
            continue;
        }
        if p.is_dir() {
            walk(&p, out);
        } else if ["rs", "md", "toml", "sh", "txt"].iter().any(|x| name.ends_with(&format!(".{x}"))) || name == "run" {
            out.push(p);
        }
    }
}

#[test]
fn no_file_points_outside_the_repository() {
    let mut files = Vec::new();
    walk(Path::new("."), &mut files);
    assert!(files.len() > 30, "the walk found the repository's files");
    // the patterns are assembled here so that this file does not contain them itself
    let up = "..";
    let forbidden: Vec<String> = vec![
        format!("{up}/{}", "shared"),
        format!("{}/{}", "shared", "design"),
        format!("{}/{}", "shared", "paper"),
        format!("{}.md", "math"),
        format!("{}.md", "contract"),
        format!("{}.md", "style"),
    ];
    let mut found = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        for (n, line) in text.lines().enumerate() {
            for pat in &forbidden {
                if line.contains(pat.as_str()) {
                    found.push(format!("{}:{}: {pat}", f.display(), n + 1));
                }
            }
        }
    }
    assert!(found.is_empty(), "references outside the repository:\n{}", found.join("\n"));
    // and the notation page they were replaced by is there, linked from README
    assert!(Path::new("docs/maths.md").exists());
    assert!(std::fs::read_to_string("README.md").unwrap().contains("docs/maths.md"));
}
