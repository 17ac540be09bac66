//! `corral eval`: u, θ̂̇, V, V̇ (by differentiating V_m) and V̇ claimed by (17) at one state.

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::error::{CorralError, Result};
use corral::io::StateFile;
use corral::lyapunov;
use serde_json::json;
use std::path::Path;

fn pairs(v: &[[f64; 2]]) -> Vec<Vec<f64>> {
    v.iter().map(|a| a.to_vec()).collect()
}

pub fn run(args: &ScenarioArgs, state: &Path, compact: bool) -> Result<Outcome> {
    let s = args.load()?;
    let sys = &s.system;
    let pt = StateFile::load(state)?.to_point(sys)?;
    let ev = lyapunov::evaluate(sys, &pt);
    let l = sys.layout();
    let c = &ev.control;
    let out = json!({
        "u": pairs(&c.u),
        "theta_hat_dot": (0..l.n).map(|i| c.theta_hat_dot[l.theta_range(i)].to_vec()).collect::<Vec<_>>(),
        "V": ev.v,
        "V_dot": ev.v_dot,
        "V_dot_claimed": ev.v_dot_claimed,
        "g": pairs(&c.g),
        "z": (0..l.n).map(|i| c.z.iter().map(|zk| zk[i].to_vec()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "identity_residual": ev.identity_residual(),
        "identity_scale": ev.scale,
        "footprint": (0..l.n).map(|i| sys.footprint(&pt.x, i).iter().map(|j| j + 1).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    let text = if compact { serde_json::to_string(&out) } else { serde_json::to_string_pretty(&out) };
    crate::say!("{}", text.map_err(|e| CorralError::output("eval", e.to_string()))?);
    Ok(Outcome::Success)
}
