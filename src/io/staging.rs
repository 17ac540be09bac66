//! All-or-nothing outputs: a run writes every file into a fresh staging directory inside
//! its output directory and [`Staging::commit`] moves the whole set into place at the end,
//! removes the files of the previous run that this one does not write again, and records
//! `manifest.json`, which lists every file of the run with its size and checksum. A run
//! that fails before the commit leaves the output directory as it was (the staging
//! directory is removed on drop); a directory never holds files of two runs without its
//! manifest saying which are whose.

use super::files::{ensure_dir, write_json};
use crate::error::{CorralError, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The name of the manifest in an output directory.
pub const MANIFEST: &str = "manifest.json";

/// One file of a run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    /// path relative to the output directory, `/`-separated
    pub path: String,
    /// size in bytes
    pub bytes: u64,
    /// FNV-1a 64 checksum, hexadecimal: tells files of two runs apart (not a
    /// cryptographic hash)
    pub fnv1a64: String,
}

/// manifest.json: the files of the last run that wrote the directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// the command that wrote them
    pub command: String,
    /// corral version
    pub corral_version: String,
    /// every file, sorted by path
    pub files: Vec<Entry>,
}

/// A staging directory for the outputs of one run.
pub struct Staging {
    out: PathBuf,
    dir: tempfile::TempDir,
    command: String,
    owned: Vec<String>,
    /// whether this run created the output directory (removed again if the run fails and
    /// leaves it empty)
    created: bool,
}

impl Drop for Staging {
    fn drop(&mut self) {
        // after a commit the staging directory is empty and the output directory is not
        let _ = std::fs::remove_dir_all(self.dir.path());
        if self.created {
            let _ = std::fs::remove_dir(&self.out);
        }
    }
}

/// The prefix of staging directories: `.corral-staging-PID-` and a random suffix.
const STAGING_PREFIX: &str = ".corral-staging-";

/// Remove the staging directories that processes no longer running left in `out` (a run
/// killed by SIGKILL or a power cut cannot clean up after itself); returns how many. A
/// staging directory of a live process (a concurrent run) is left alone. Where the process
/// table cannot be read (no `/proc`), nothing is removed.
fn remove_orphans(out: &Path) -> usize {
    if !Path::new("/proc/self").exists() {
        return 0;
    }
    let Ok(entries) = std::fs::read_dir(out) else { return 0 };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name.strip_prefix(STAGING_PREFIX).and_then(|r| r.split('-').next()) else { continue };
        let Ok(pid) = pid.parse::<u32>() else { continue };
        if pid != std::process::id()
            && !Path::new(&format!("/proc/{pid}")).exists()
            && std::fs::remove_dir_all(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// Refuse a path inside the output directory `out` that is, or passes through, a symbolic
/// link: `rel` (relative to `out`) is checked component by component without following
/// links, so that nothing outside `out` is read, written or removed through one (a link
/// `out/counterexamples -> ../elsewhere` would make a run write and delete there). A
/// component that does not exist yet is fine (it will be created as a plain directory).
pub fn no_link(out: &Path, rel: &Path) -> Result<()> {
    let mut at = out.to_path_buf();
    for c in rel.components() {
        at.push(c);
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => return Err(CorralError::invalid(
                "--out",
                at.display(),
                "is a symbolic link inside the output directory: corral reads, writes and removes nothing through one",
            )),
            Ok(_) => {}
            Err(_) => return Ok(()),
        }
    }
    Ok(())
}

/// Whether a path read from an earlier manifest stays inside the output directory: relative,
/// `/`-separated, every component a plain name (a forged manifest cannot remove `/etc/…`).
fn inside(path: &str) -> bool {
    !path.is_empty()
        && Path::new(path).components().all(|c| matches!(c, std::path::Component::Normal(_)))
        && !path.contains('\\')
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

fn fnv_step(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The FNV-1a 64 checksum of bytes.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv_step(FNV_OFFSET, bytes)
}

/// (size, FNV-1a 64 checksum) of a file, read in blocks (a trajectory may be gigabytes).
fn checksum(path: &Path) -> Result<(u64, u64)> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).map_err(|e| CorralError::io(path, e))?;
    let mut buf = vec![0u8; 1 << 16];
    let (mut n, mut h) = (0u64, FNV_OFFSET);
    loop {
        let k = file.read(&mut buf).map_err(|e| CorralError::io(path, e))?;
        if k == 0 {
            return Ok((n, h));
        }
        n += k as u64;
        h = fnv_step(h, &buf[..k]);
    }
}

fn files_under(root: &Path, dir: &Path, into: &mut Vec<String>) -> Result<()> {
    for e in std::fs::read_dir(dir).map_err(|e| CorralError::io(dir, e))? {
        let e = e.map_err(|e| CorralError::io(dir, e))?;
        let p = e.path();
        // the entry's own type: a link is listed as what it is, never followed
        let kind = e.file_type().map_err(|err| CorralError::io(&p, err))?;
        if kind.is_dir() {
            files_under(root, &p, into)?;
        } else if let Ok(rel) = p.strip_prefix(root) {
            into.push(rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"));
        }
    }
    Ok(())
}

impl Staging {
    /// A fresh staging directory inside `out` (created if missing) for the outputs of
    /// `command`. Files in the subdirectories `owned` (e.g. `counterexamples`) belong to
    /// the runs: those this run does not write are removed at the commit, listed in an
    /// earlier manifest or not.
    pub fn new(out: &Path, command: &str, owned: &[&str]) -> Result<Staging> {
        let created = !out.exists();
        ensure_dir(out)?;
        for d in owned {
            no_link(out, Path::new(d))?;
        }
        let orphans = remove_orphans(out);
        if orphans > 0 {
            let what = if orphans == 1 { "directory" } else { "directories" };
            eprintln!("{}: removed {orphans} staging {what} left by a killed run", out.display());
        }
        let prefix = format!("{STAGING_PREFIX}{}-", std::process::id());
        let dir = match tempfile::Builder::new().prefix(&prefix).tempdir_in(out) {
            Ok(d) => d,
            Err(e) => {
                if created {
                    let _ = std::fs::remove_dir(out);
                }
                return Err(CorralError::io(out, e));
            }
        };
        Ok(Staging {
            out: out.to_path_buf(),
            dir,
            command: command.into(),
            owned: owned.iter().map(|s| s.to_string()).collect(),
            created,
        })
    }

    /// Where the run writes its files.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Move every staged file into place, remove the earlier run's files this one does not
    /// write, and write the manifest; returns it. Everything that needs disk space (the
    /// files and the manifest) is written in the staging directory before the first file
    /// moves: after that only removals and renames within one file system remain.
    pub fn commit(self) -> Result<Manifest> {
        let stage = self.dir.path().to_path_buf();
        let mut files = Vec::new();
        files_under(&stage, &stage, &mut files)?;
        files.sort();
        let mut entries = Vec::new();
        for f in &files {
            let (bytes, sum) = checksum(&stage.join(f))?;
            entries.push(Entry { path: f.clone(), bytes, fnv1a64: format!("{sum:016x}") });
        }
        // nothing moves unless everything can: a destination that is a directory (or whose
        // parent is a file), or reached through a symbolic link, is refused before the first
        // rename
        for f in &files {
            no_link(&self.out, Path::new(f))?;
            let to = self.out.join(f);
            if to.is_dir() {
                return Err(CorralError::invalid(
                    "--out",
                    to.display(),
                    "holds a directory where the run writes a file: nothing was written",
                ));
            }
            if let Some(parent) = to.parent().filter(|p| p.exists() && !p.is_dir()) {
                return Err(CorralError::invalid(
                    "--out",
                    parent.display(),
                    "is a file where the run needs a directory: nothing was written",
                ));
            }
        }
        // the earlier run's files: those its manifest lists, and those in owned directories
        no_link(&self.out, Path::new(MANIFEST))?;
        let mut earlier: Vec<String> = std::fs::read_to_string(self.out.join(MANIFEST))
            .ok()
            .and_then(|t| serde_json::from_str::<Manifest>(&t).ok())
            .map(|m| m.files.into_iter().map(|e| e.path).collect())
            .unwrap_or_default();
        for d in &self.owned {
            let dir = self.out.join(d);
            if dir.is_dir() {
                let mut found = Vec::new();
                files_under(&self.out, &dir, &mut found)?;
                earlier.extend(found);
            }
        }
        let manifest = Manifest {
            command: self.command.clone(),
            corral_version: env!("CARGO_PKG_VERSION").into(),
            files: entries,
        };
        write_json(&stage.join(MANIFEST), &manifest)?;
        let stale: Vec<&String> =
            earlier.iter().filter(|p| !files.contains(p) && inside(p) && p.as_str() != MANIFEST).collect();
        for old in &stale {
            // a link as the last component is removed as the link it is; one on the way to it
            // would make the removal act outside the directory
            if let Some(parent) = Path::new(old.as_str()).parent() {
                no_link(&self.out, parent)?;
            }
        }
        for old in &stale {
            match std::fs::remove_file(self.out.join(old)) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(CorralError::io(self.out.join(old), e)),
            }
        }
        // the directories the stale files leave empty go too (deepest first; a directory
        // that still holds anything, or that this run writes into, stays)
        let mut dirs: Vec<&Path> = stale
            .iter()
            .flat_map(|old| Path::new(old.as_str()).ancestors().skip(1))
            .filter(|d| !d.as_os_str().is_empty())
            .collect();
        dirs.sort_by_key(|d| std::cmp::Reverse(d.components().count()));
        dirs.dedup();
        for d in dirs {
            if !files.iter().any(|f| Path::new(f).starts_with(d)) {
                let _ = std::fs::remove_dir(self.out.join(d));
            }
        }
        for f in &files {
            let to = self.out.join(f);
            if let Some(parent) = to.parent() {
                ensure_dir(parent)?;
            }
            std::fs::rename(stage.join(f), &to).map_err(|e| CorralError::io(&to, e))?;
        }
        let to = self.out.join(MANIFEST);
        std::fs::rename(stage.join(MANIFEST), &to).map_err(|e| CorralError::io(&to, e))?;
        Ok(manifest)
    }
}

/// A file path an output file names (a witness, a figure): relative, of plain names only
/// (no root, no `..`, no `.`), at most two deep (`counterexamples/NAME.json`). A report,
/// shard or checkpoint read back is input like any other, so a path in it that could reach
/// outside the directory is refused, naming `field`.
pub fn output_path<'a>(rel: &'a str, field: &str) -> Result<&'a Path> {
    use std::path::Component;
    let p = Path::new(rel);
    let plain = p.components().all(|c| matches!(c, Component::Normal(_)));
    if rel.is_empty() || !plain || p.components().count() > 2 {
        return Err(CorralError::invalid(
            field,
            format!("\"{rel}\""),
            "must be a file of the output directory (NAME or counterexamples/NAME, no root, no ..)",
        ));
    }
    Ok(p)
}

/// Copy the output files `files` (paths relative to the directories, checked by
/// [`output_path`]) from `from` into `to`, the staging directory of a run that carries them
/// over. A missing figure is left out; a missing witness (a `.json` file) is an error
/// naming `field`: the report that lists it would point at nothing.
pub fn carry(files: &[String], from: &Path, to: &Path, field: &str) -> Result<()> {
    for f in files {
        let rel = output_path(f, field)?;
        no_link(from, rel)?;
        let src = from.join(rel);
        if !src.is_file() {
            if f.ends_with(".json") {
                return Err(CorralError::invalid(
                    field,
                    f,
                    format!("is missing from {}: the finished claims cannot be carried over", from.display()),
                ));
            }
            continue;
        }
        let dst = to.join(rel);
        if let Some(parent) = dst.parent() {
            ensure_dir(parent)?;
        }
        std::fs::copy(&src, &dst).map_err(|e| CorralError::io(&dst, e))?;
    }
    Ok(())
}

/// Refuse an output directory that is one of the input directories `dirs` (a merge's
/// outputs would replace a shard's).
pub fn refuse_out_among(out: &Path, dirs: &[PathBuf]) -> Result<()> {
    let Ok(o) = out.canonicalize() else { return Ok(()) };
    for d in dirs {
        if d.canonicalize().is_ok_and(|c| c == o) {
            return Err(CorralError::invalid(
                "--out",
                out.display(),
                "is one of the shard directories: merge into a directory of its own",
            ));
        }
    }
    Ok(())
}
