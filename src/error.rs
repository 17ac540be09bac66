//! Errors: bad input (a field, its value and the rule it breaks), I/O, and failures to
//! produce an output (serialising a report, drawing a figure), which are not bad input.

use thiserror::Error;

/// Everything that can go wrong in corral, as data.
#[derive(Debug, Error)]
pub enum CorralError {
    /// A value breaks a rule of the scenario, state or property format.
    #[error("{field} = {value}: {rule}")]
    Invalid {
        /// The field, with indices (`agents.positions[2]`).
        field: String,
        /// The offending value as written.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A file that is not valid TOML/JSON for its format (unknown or missing keys too).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said, on one line.
        message: String,
    },
    /// An output could not be produced (a report that does not serialise, a figure that
    /// does not draw): a fault of corral or of the machine, not of the input.
    #[error("{what}: {message}")]
    Output {
        /// The output (file or figure).
        what: String,
        /// What failed.
        message: String,
    },
    /// SIGINT or SIGTERM stopped a run whose outputs are all or nothing before it could
    /// write them: nothing was written (a directory's earlier outputs are as they were).
    #[error("interrupted (SIGINT or SIGTERM): {what}")]
    Interrupted {
        /// what was not written, and what was kept
        what: String,
    },
    /// A control law of the library's user failed at a state (it returned an error, the
    /// wrong sizes or a non-finite number): the run stopped there; no verdict was formed.
    #[error("the control law {law} failed at t = {t} s: {message}")]
    Law {
        /// the law's name
        law: String,
        /// the time (s)
        t: f64,
        /// what went wrong
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

impl CorralError {
    /// A rule violation.
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> Self {
        let mut value = value.to_string();
        // a huge or tiny number written out in full says nothing: scientific notation
        if value.len() > 12 {
            if let Ok(v) = value.parse::<f64>() {
                if v.abs() >= 1e9 || (v != 0.0 && v.abs() < 1e-6) {
                    value = format!("{v:e}");
                }
            }
        }
        CorralError::Invalid { field: field.into(), value, rule: rule.into() }
    }
    /// An output that could not be produced.
    pub fn output(what: impl Into<String>, message: impl Into<String>) -> Self {
        CorralError::Output { what: what.into(), message: message.into() }
    }
    /// An I/O failure on a path.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        CorralError::Io { path: path.as_ref().display().to_string(), source }
    }
}

/// corral's result type.
pub type Result<T> = std::result::Result<T, CorralError>;
