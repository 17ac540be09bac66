//! Files: atomic writes (a temporary file in the target's directory, renamed into place,
//! so a failure never leaves a half-written file where a good one was), output
//! directories, JSON, the trajectory CSV and the state file of `corral eval`.

pub mod csv;
pub mod state;

pub use state::StateFile;

use crate::error::{CorralError, Result};
use std::io::Write;
use std::path::Path;

/// Write a file atomically: into a temporary file beside it, synced, then renamed over
/// it. On any error the temporary file is removed and the old file, if any, is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", path.file_name().and_then(|n| n.to_str()).unwrap_or("out")))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| CorralError::io(dir, e))?;
    tmp.write_all(bytes).map_err(|e| CorralError::io(path, e))?;
    tmp.as_file().sync_all().map_err(|e| CorralError::io(path, e))?;
    tmp.persist(path).map_err(|e| CorralError::io(path, e.error))?;
    Ok(())
}

/// Create an output directory (and parents); refuse a path that is an existing file.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(CorralError::invalid("--out", dir.display(), "exists and is not a directory"));
    }
    std::fs::create_dir_all(dir).map_err(|e| CorralError::io(dir, e))
}

/// Pretty JSON of a value (what every file and every command's JSON output uses).
pub fn to_json<T: serde::Serialize>(what: &str, v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| CorralError::output(what, e.to_string()))
}

/// Write a value as pretty JSON, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<()> {
    write_atomic(path, to_json(&path.display().to_string(), v)?.as_bytes())
}
