//! Reading and writing files: inputs of bounded size, atomic writes (a temporary file in
//! the target's directory, renamed into place, so a failure never leaves a half-written
//! file where a good one was), output directories, JSON and TOML with the messages corral
//! prints for them.

use crate::error::{CorralError, Result};
use std::io::Write;
use std::path::Path;

/// The largest magnitude of a length, a coordinate or a time in any input (m or s): beyond
/// it the geometry (and the figures) lose all meaning in double precision.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// The largest input file corral reads (scenario, property spec, state, witness): 64 MiB.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Read a text input file, refusing one larger than [`MAX_INPUT_BYTES`] (a device that never
/// ends, such as /dev/urandom, is refused after that many bytes) or not UTF-8; a leading
/// UTF-8 byte-order mark is dropped.
pub fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(|e| CorralError::io(path, e))?;
    let mut bytes = Vec::new();
    f.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes).map_err(|e| CorralError::io(path, e))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(CorralError::invalid(
            path.display().to_string(),
            format!("more than {} MiB", MAX_INPUT_BYTES >> 20),
            "input files are read up to 64 MiB",
        ));
    }
    let text = String::from_utf8(bytes).map_err(|e| CorralError::Parse {
        path: path.display().to_string(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })?;
    // a byte-order mark (some editors write one) is not part of the text
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The most values (numbers, strings, booleans; keys of inline tables count too) a TOML
/// input may hold. Reading TOML takes about 170 bytes of memory per value (toml 0.8 and
/// 0.9 alike, measured on a table of one-digit numbers: benches/README.md), so the cap keeps
/// the reading of any accepted file under 200 MB; a pair table for many agents takes the
/// sparse form, whose size is that of its exceptions.
pub const MAX_TOML_VALUES: usize = 1 << 20;

/// Refuse TOML text with more than [`MAX_TOML_VALUES`] values before it is parsed, naming
/// the key that holds the most of them.
pub fn check_toml_size(src: &str, what: &str) -> Result<()> {
    let (total, key, most) = toml_values(src);
    if total <= MAX_TOML_VALUES {
        return Ok(());
    }
    Err(CorralError::Parse {
        path: what.into(),
        message: format!(
            "{key} = {most} values ({total} in the file): a TOML input holds at most {MAX_TOML_VALUES} values (reading one takes ~170 bytes of memory); a pair table for many agents takes the sparse form {{ default = c, pairs = [[i, j, c_ij], …] }} (docs/formats.md)"
        ),
    })
}

/// How many values TOML text holds (an upper bound: every number, string, boolean and key
/// inside an array or inline table counts), and the key (`table.key`) holding the most.
/// One pass over the bytes, no allocation per value; malformed text is counted as far as it
/// goes (the parser then says what is wrong with it).
pub fn toml_values(src: &str) -> (usize, String, usize) {
    let b = src.as_bytes();
    let (mut i, mut depth, mut in_value) = (0usize, 0usize, false);
    let (mut table, mut key) = (String::new(), String::new());
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut here = 0usize;
    let mut total = 0usize;
    let bare = |c: u8| c.is_ascii_alphanumeric() || matches!(c, b'+' | b'-' | b'.' | b'_' | b':');
    // the end of a string starting at i (a quote): past its closing quote(s)
    let skip_string = |i: usize| -> usize {
        let q = b[i];
        let triple = b.len() >= i + 3 && b[i + 1] == q && b[i + 2] == q;
        let mut k = if triple { i + 3 } else { i + 1 };
        while k < b.len() {
            if q == b'"' && b[k] == b'\\' {
                k += 2;
                continue;
            }
            if b[k] == q && (!triple || (k + 2 < b.len() && b[k + 1] == q && b[k + 2] == q)) {
                return k + if triple { 3 } else { 1 };
            }
            if !triple && b[k] == b'\n' {
                return k;
            }
            k += 1;
        }
        k
    };
    let flush = |counts: &mut std::collections::HashMap<String, usize>, key: &str, here: &mut usize| {
        if *here > 0 {
            *counts.entry(key.to_string()).or_default() += *here;
            *here = 0;
        }
    };
    while i < b.len() {
        let c = b[i];
        if !in_value {
            match c {
                b' ' | b'\t' | b'\r' | b'\n' => i += 1,
                b'#' => {
                    while i < b.len() && b[i] != b'\n' {
                        i += 1;
                    }
                }
                b'[' => {
                    let start = i;
                    while i < b.len() && b[i] != b'\n' && b[i] != b'#' {
                        i += 1;
                    }
                    table = src[start..i].trim().trim_matches(|c| c == '[' || c == ']').trim().to_string();
                }
                _ => {
                    let start = i;
                    while i < b.len() && b[i] != b'=' && b[i] != b'\n' {
                        i = if b[i] == b'"' || b[i] == b'\'' { skip_string(i) } else { i + 1 };
                    }
                    let k = src[start..i.min(b.len())].trim();
                    key = if table.is_empty() { k.to_string() } else { format!("{table}.{k}") };
                    in_value = i < b.len() && b[i] == b'=';
                    i += 1;
                }
            }
            continue;
        }
        match c {
            b'"' | b'\'' => {
                i = skip_string(i);
                here += 1;
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'[' | b'{' => {
                depth += 1;
                i += 1;
            }
            b']' | b'}' => {
                depth = depth.saturating_sub(1);
                i += 1;
            }
            b'\n' if depth == 0 => {
                in_value = false;
                flush(&mut counts, &key, &mut here);
                i += 1;
            }
            c if bare(c) => {
                while i < b.len() && bare(b[i]) {
                    i += 1;
                }
                here += 1;
                total += 1;
                continue;
            }
            _ => i += 1,
        }
        if matches!(c, b'"' | b'\'') {
            total += 1;
        }
    }
    flush(&mut counts, &key, &mut here);
    let (key, most) = counts.into_iter().max_by_key(|(k, n)| (*n, std::cmp::Reverse(k.clone()))).unwrap_or_default();
    (total, key, most)
}

/// Deserialise TOML text, naming the field path of an error (`gains.collision: line 12:
/// invalid type …`); `what` names the input in the error. Text with more than
/// [`MAX_TOML_VALUES`] values is refused before it is parsed.
pub fn from_toml<T: serde::de::DeserializeOwned>(src: &str, what: &str) -> Result<T> {
    check_toml_size(src, what)?;
    serde_path_to_error::deserialize(toml::Deserializer::new(src)).map_err(|e| {
        let path = e.path().to_string();
        // the key of the line only when serde could not say which field it was
        let message =
            if path.is_empty() || path == "." { toml_message(src, e.inner()) } else { line_message(src, e.inner()) };
        CorralError::Parse { path: what.into(), message: with_path(&path, message) }
    })
}

/// Deserialise JSON text, naming the field path of an error (`q[2][0]: invalid type …`).
pub fn from_json<T: serde::de::DeserializeOwned>(src: &str, what: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(src);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        CorralError::Parse { path: what.into(), message: with_path(&path, plain(&e.inner().to_string())) }
    })
}

/// serde's message in the words of the file formats (docs/formats.md): a value that fits no
/// form of an either-or field said as the forms the field takes, Rust's type names as the
/// kinds of value a file holds.
fn plain(msg: &str) -> String {
    let mut msg = msg.to_string();
    for (rust, said) in [
        ("expected f64", "expected a number"),
        ("expected i64", "expected an integer"),
        ("expected u64", "expected a non-negative integer"),
        ("expected usize", "expected a non-negative integer"),
        ("expected u32", "expected a non-negative integer"),
        ("expected a sequence", "expected a list"),
        ("expected a map", "expected a table"),
    ] {
        msg = msg.replace(rust, said);
    }
    if msg.starts_with("expected value") {
        // serde_json at NaN, Infinity or a stray character
        msg.push_str(" (JSON numbers are finite: no NaN or Infinity)");
    }
    if msg.starts_with("EOF while parsing") {
        msg.push_str(" (the file is cut short)");
    }
    msg.replace(
        "data did not match any variant of untagged enum ParamList",
        "expected a list of numbers (the same for every agent) or one list per agent",
    )
    .replace(
        "data did not match any variant of untagged enum GammaSpec",
        "expected a number γ (for γ·I) or a p×p matrix",
    )
}

fn with_path(path: &str, message: String) -> String {
    // "?": serde_path_to_error could not tell where (the text ended)
    if path.is_empty() || path == "." || path == "?" {
        message
    } else {
        format!("{path}: {message}")
    }
}

/// Write a file atomically: into a temporary file beside it, synced, then renamed over
/// it. On any error the temporary file is removed and the old file, if any, is untouched.
/// The file's mode is what the umask gives a new file (0644 under the usual 022).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let prefix = format!(".{}.", path.file_name().and_then(|n| n.to_str()).unwrap_or("out"));
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // created as any file is, rw for all less the umask (a temporary file is 0600 otherwise)
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(|e| CorralError::io(dir, e))?;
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

/// One line from a TOML error: `line L: message`.
pub fn toml_message(src: &str, e: &toml::de::Error) -> String {
    let msg = plain(&e.message().replace('\n', " "));
    if msg.starts_with("missing field") {
        // the parser points at the start of the enclosing table, not at a line of the key
        return format!("{msg} (a required table or key: docs/formats.md)");
    }
    match e.span().map(|s| s.start.min(src.len())).and_then(|at| key_at(src, at).map(|k| (at, k))) {
        Some((at, key)) => format!("line {} ({key}): {msg}", src[..at].matches('\n').count() + 1),
        None => line_message(src, e),
    }
}

/// `line L: message`.
fn line_message(src: &str, e: &toml::de::Error) -> String {
    let msg = plain(&e.message().replace('\n', " "));
    match e.span() {
        Some(span) => format!("line {}: {msg}", src[..span.start.min(src.len())].matches('\n').count() + 1),
        None => msg,
    }
}

/// The dotted key of the `key = value` line holding byte `at` of TOML text, with the
/// table header above it (`dynamics.theta`): what a lexing error (a number too large, a
/// broken value) is about when the parser names no field.
fn key_at(src: &str, at: usize) -> Option<String> {
    let start = src[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = src[start..].lines().next()?;
    let key = line.split_once('=')?.0.trim();
    if key.is_empty() || !key.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '-' || c == '.') {
        return None;
    }
    let table = src[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && l.ends_with(']'))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_string(),
    })
}

/// Deserialise a fixed-length array strictly: `toml` fills `[f64; N]` from the first N
/// elements of a longer array and drops the rest, so a field declared with
/// `#[serde(deserialize_with = "crate::io::exact")]` reads a list and refuses any other
/// length ("expected an array of N elements, found M").
pub fn exact<'de, D, T, const N: usize>(d: D) -> std::result::Result<[T; N], D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    use serde::de::Error;
    let v: Vec<T> = serde::Deserialize::deserialize(d)?;
    let len = v.len();
    v.try_into().map_err(|_| D::Error::invalid_length(len, &format!("an array of {N} elements").as_str()))
}

/// Serde for an f64 that may be infinite or NaN, which JSON numbers cannot hold: a finite
/// value is a number, the others the strings "inf", "-inf" and "nan".
pub mod nonfinite {
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Num {
        N(f64),
        S(String),
    }

    /// Write `v`.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("nan")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    /// Read a number, or "inf", "-inf", "nan".
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        use serde::de::Error;
        match Num::deserialize(d)? {
            Num::N(v) => Ok(v),
            Num::S(t) => match t.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(D::Error::custom(format!("\"{t}\" is not a number, \"inf\", \"-inf\" or \"nan\""))),
            },
        }
    }

    /// The same for a pair (value, time).
    pub mod pair {
        use serde::{Deserialize, Deserializer, Serialize, Serializer};

        #[derive(Serialize, Deserialize)]
        struct P(#[serde(with = "super")] f64, #[serde(with = "super")] f64);

        /// Write `v`.
        pub fn serialize<S: Serializer>(v: &(f64, f64), s: S) -> Result<S::Ok, S::Error> {
            P(v.0, v.1).serialize(s)
        }
        /// Read a pair.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(f64, f64), D::Error> {
            let P(a, b) = P::deserialize(d)?;
            Ok((a, b))
        }
    }
}
