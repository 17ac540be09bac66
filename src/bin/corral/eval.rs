//! `corral eval`: u, θ̂̇, V, V̇ (by differentiating V_m) and V̇ claimed by (17) at one state.

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::error::{CorralError, Result};
use corral::io::StateFile;
use corral::lyapunov;
use corral::proof::tube::report::ends;
use corral::scalar::{abs, Interval, P2};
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
    // a number that is not finite is not an answer: the state lies outside the domain where
    // the controller or V_m is defined (an expression plant's sqrt of a negative, …)
    let quantities: [(&str, Vec<f64>); 5] = [
        ("u", c.u.iter().flatten().copied().collect()),
        ("theta_hat_dot", c.theta_hat_dot.clone()),
        ("V", vec![ev.v]),
        ("V_dot", vec![ev.v_dot, ev.v_dot_claimed]),
        ("z", c.z.iter().flatten().flatten().copied().collect()),
    ];
    if let Some((name, _)) = quantities.iter().find(|(_, v)| v.iter().any(|x| !x.is_finite())) {
        return Err(CorralError::invalid(
            "--state",
            state.display(),
            format!("{name} is not finite at this state: it lies outside the domain where the controller and V_m are defined"),
        ));
    }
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

fn plane(v: &[P2<Interval>]) -> Vec<serde_json::Value> {
    v.iter().map(|a| json!([ends(a[0]), ends(a[1])])).collect()
}

/// `corral eval --radius ρ`: every field of `eval` enclosed over the box of states within ρ
/// of the state file's in every coordinate (t exact).
pub fn enclose(args: &ScenarioArgs, state: &Path, radius: f64, compact: bool) -> Result<Outcome> {
    corral::proof::tube::request::radius("--radius", radius)?;
    let s = args.load()?;
    let sys = &s.system;
    if sys.custom.is_some() {
        return Err(CorralError::invalid(
            "--radius",
            radius,
            "needs the scenario's own law: a user's law is evaluated at points only",
        ));
    }
    let pt = StateFile::load(state)?.to_point(sys)?;
    let boxed = pt.within(radius);
    let ev = lyapunov::evaluate_over(sys, &boxed);
    let l = sys.layout();
    let c = &ev.control;
    let unbounded: Vec<&str> = [
        ("u", c.u.iter().flatten().copied().collect::<Vec<_>>()),
        ("theta_hat_dot", c.theta_hat_dot.clone()),
        ("V", vec![ev.v]),
        ("V_dot", vec![ev.v_dot]),
        ("V_dot_claimed", vec![ev.v_dot_claimed]),
        ("g", c.g.iter().flatten().copied().collect()),
        ("z", c.z.iter().flatten().flatten().copied().collect()),
    ]
    .into_iter()
    .filter(|(_, v)| v.iter().any(|x| !x.is_finite()))
    .map(|(name, _)| name)
    .collect();
    let residual = abs(ev.v_dot - ev.v_dot_claimed) / ev.scale;
    let out = json!({
        "radius": radius,
        "encloses": "each [lo, hi] contains the field's exact value at every state whose every coordinate (positions, higher states, estimates) lies within radius of the state file's, t exact; null: an end the arithmetic could not bound",
        "unbounded": unbounded,
        "u": plane(&c.u),
        "theta_hat_dot": (0..l.n).map(|i| c.theta_hat_dot[l.theta_range(i)].iter().map(|&x| ends(x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "V": ends(ev.v),
        "V_dot": ends(ev.v_dot),
        "V_dot_claimed": ends(ev.v_dot_claimed),
        "g": plane(&c.g),
        "z": (0..l.n).map(|i| c.z.iter().map(|zk| json!([ends(zk[i][0]), ends(zk[i][1])])).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "identity_residual": ends(residual),
        "identity_scale": ends(ev.scale),
        "footprint": (0..l.n).map(|i| sys.footprint(&boxed.x, i).iter().map(|j| j + 1).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    let text = if compact { serde_json::to_string(&out) } else { serde_json::to_string_pretty(&out) };
    crate::say!("{}", text.map_err(|e| CorralError::output("eval", e.to_string()))?);
    Ok(Outcome::Success)
}
