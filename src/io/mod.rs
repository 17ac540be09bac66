//! Files: atomic writes (a temporary file in the target's directory, renamed into place,
//! so a failure never leaves a half-written file where a good one was), output
//! directories, JSON, the trajectory CSV and the state file of `corral eval`.

pub mod csv;
pub mod files;
pub mod staging;
pub mod state;

pub use files::{
    ensure_dir, exact, from_json, from_toml, nonfinite, read_text, to_json, toml_message, write_atomic, write_json,
    MAX_INPUT_BYTES,
};
pub use state::StateFile;
