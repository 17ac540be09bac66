//! The checkpoint a campaign keeps while it runs, so that a run killed outright can be
//! resumed: its finished runs, under the checksum of its inputs and its shard.

use super::records::{Runs, Shard};
use crate::error::{CorralError, Result};
use serde::{Deserialize, Serialize};

/// The file a campaign keeps its finished runs in while it runs, in the output directory
/// itself (not the staging directory), so that a run killed outright (SIGKILL, a node
/// lost) can be resumed from it: `certify --resume DIR` reads it when the run wrote no
/// report. A run that commits its outputs removes it.
pub const CHECKPOINT_FILE: &str = "campaign.checkpoint.json";

/// Seconds between two writes of the checkpoint, at least (unless the environment says
/// otherwise: [`checkpoint_every`]).
pub const CHECKPOINT_EVERY: f64 = 2.0;

/// The environment variable that sets the seconds between two writes of the checkpoint.
pub const CHECKPOINT_EVERY_VAR: &str = "CORRAL_CHECKPOINT_EVERY";

/// The seconds between two writes of the checkpoint: [`CHECKPOINT_EVERY`], or
/// `CORRAL_CHECKPOINT_EVERY` (seconds, finite and ≥ 0, at most a day; 0 writes it after
/// every chunk of runs: what a test that stops a campaign at a point of its own progress,
/// not of the clock's, sets). Any other value is refused naming the variable.
pub fn checkpoint_every() -> Result<f64> {
    match std::env::var(CHECKPOINT_EVERY_VAR) {
        Err(std::env::VarError::NotPresent) => Ok(CHECKPOINT_EVERY),
        Err(std::env::VarError::NotUnicode(v)) => {
            Err(CorralError::invalid(CHECKPOINT_EVERY_VAR, format!("{v:?}"), "must be a number of seconds"))
        }
        Ok(v) => match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() && (0.0..=86_400.0).contains(&x) => Ok(x),
            _ => Err(CorralError::invalid(
                CHECKPOINT_EVERY_VAR,
                format!("\"{v}\""),
                "must be a number of seconds from 0 to 86400",
            )),
        },
    }
}

/// campaign.checkpoint.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// "corral-checkpoint/1"
    pub format: String,
    /// the inputs' checksum of the run that wrote it ([`crate::certify::report::report::Report::inputs`])
    pub inputs: String,
    /// the shard it ran
    pub shard: Shard,
    /// the runs finished so far
    pub runs: Runs,
    /// their checksum ([`super::records::records_checksum`])
    pub records_checksum: String,
}

impl Checkpoint {
    /// The checkpoint of `runs` (of `shard`, for `inputs`).
    pub fn of(inputs: &str, shard: Shard, runs: Runs) -> Checkpoint {
        Checkpoint {
            format: "corral-checkpoint/1".into(),
            inputs: inputs.into(),
            shard,
            records_checksum: super::records::records_checksum(&runs),
            runs,
        }
    }

    /// Read `dir`'s checkpoint, if it has one, refusing one of other inputs or another shard.
    pub fn read(dir: &std::path::Path, inputs: &str, shard: Shard, n: usize) -> Result<Option<Runs>> {
        let path = dir.join(CHECKPOINT_FILE);
        if !path.is_file() {
            return Ok(None);
        }
        let c: Checkpoint = crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
        if c.format != "corral-checkpoint/1" {
            return Err(CorralError::invalid(
                format!("{}: format", path.display()),
                format!("\"{}\"", c.format),
                "must be \"corral-checkpoint/1\"",
            ));
        }
        super::records::same_part(CHECKPOINT_FILE, &c.inputs, c.shard, inputs, shard)?;
        super::records::check_records_checksum(
            &c.runs,
            &c.records_checksum,
            &format!("{CHECKPOINT_FILE} records_checksum"),
        )?;
        c.runs.check(CHECKPOINT_FILE, n, shard)?;
        Ok(Some(c.runs))
    }
}

/// Where and for what a campaign writes its checkpoint.
#[derive(Debug, Clone)]
pub struct CheckpointTo {
    /// the file
    pub path: std::path::PathBuf,
    /// the inputs' checksum
    pub inputs: String,
    /// seconds between two writes, at least
    pub every: f64,
}
