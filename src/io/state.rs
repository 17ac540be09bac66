//! The state file of `corral eval` and its checks.
//!
//! `{"t": 0.0, "q": [[[x,y], …m orders…], …N agents…], "theta_hat": [[…p…], …N…]}`

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::System;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A state as written in JSON.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    /// t (s)
    pub t: f64,
    /// `q[i][k] = [x, y]` for agent i, order k+1
    pub q: Vec<Vec<Vec<f64>>>,
    /// `theta_hat[i][l]` = θ̂_{i,l}
    pub theta_hat: Vec<Vec<f64>>,
}

impl StateFile {
    /// The file for a point.
    pub fn from_point<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> StateFile {
        let l = sys.layout();
        StateFile {
            t: pt.t,
            q: (0..l.n).map(|i| (1..=l.m).map(|k| pt.x[l.q(i, k)].to_vec()).collect()).collect(),
            theta_hat: (0..l.n).map(|i| pt.th[l.theta_range(i)].to_vec()).collect(),
        }
    }

    /// Read a state file.
    pub fn load(path: &Path) -> Result<StateFile> {
        let src = crate::io::files::read_text(path)?;
        crate::io::files::from_json(&src, &path.display().to_string())
    }

    /// Check shapes, finiteness and the domain of the potentials; build the point.
    pub fn to_point<M: Dynamics>(&self, sys: &System<M>) -> Result<Point<f64>> {
        let (n, m, p) = (sys.n, sys.m(), sys.p());
        let limit = super::files::MAX_MAGNITUDE;
        if !(self.t.is_finite() && self.t.abs() <= limit) {
            return Err(CorralError::invalid(
                "t",
                self.t,
                format!("must be a finite number of seconds, at most {limit:e} in magnitude"),
            ));
        }
        agents("q", self.q.len(), n)?;
        let mut x = Vec::with_capacity(n * m);
        for (i, qi) in self.q.iter().enumerate() {
            if qi.len() != m {
                return Err(CorralError::invalid(
                    format!("q[{i}]"),
                    format!("{} order{}", qi.len(), if qi.len() == 1 { "" } else { "s" }),
                    format!("needs m = {m} points q_1..q_m"),
                ));
            }
            for (k, v) in qi.iter().enumerate() {
                if v.len() != 2 || v.iter().any(|c| !c.is_finite()) {
                    return Err(CorralError::invalid(
                        format!("q[{i}][{k}]"),
                        format!("{v:?}"),
                        "must be a point [x, y] of finite numbers",
                    ));
                }
                x.push([v[0], v[1]]);
            }
        }
        agents("theta_hat", self.theta_hat.len(), n)?;
        let mut th = Vec::with_capacity(n * p);
        for (i, v) in self.theta_hat.iter().enumerate() {
            if v.len() != p || v.iter().any(|c| !c.is_finite()) {
                return Err(CorralError::invalid(
                    format!("theta_hat[{i}]"),
                    format!("{v:?}"),
                    format!("must hold p = {p} finite numbers"),
                ));
            }
            th.extend_from_slice(v);
        }
        let pt = Point { t: self.t, x, th };
        check_domain(sys, &pt)?;
        Ok(pt)
    }
}

/// The potentials are defined only where neighbour pairs are closer than R and
/// collision pairs farther than 0.
pub fn check_domain<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> Result<()> {
    let l = sys.layout();
    let m = l.m;
    let dist = |i: usize, j: usize| crate::geometry::dist(pt.x[l.pos(i)], pt.x[l.pos(j)]);
    for i in 0..sys.n {
        for &j in sys.neighbors[i].iter().filter(|&&j| j > i) {
            let d = dist(i, j);
            if d >= sys.pot.big_r {
                return Err(CorralError::invalid(
                    format!("q[{j}][0]"),
                    format!("{:?}", pt.x[j * m]),
                    format!(
                        "agents {} and {} are neighbours at distance {d} ≥ R = {}: outside the barrier's domain",
                        i + 1,
                        j + 1,
                        sys.pot.big_r
                    ),
                ));
            }
        }
    }
    let inter = sys.interactions(&pt.x);
    for &(i, j) in &inter.collision {
        if dist(i, j) == 0.0 {
            return Err(CorralError::invalid(
                format!("q[{j}][0]"),
                format!("{:?}", pt.x[j * m]),
                format!("agents {} and {} coincide: the collision potential (7) is infinite", i + 1, j + 1),
            ));
        }
    }
    plant_defined(sys, pt)
}

/// The plant is defined at the state: the model's own check ([`Dynamics::check_state`]:
/// every G_{i,k} finite and invertible, every Φ_{i,k} finite), its refusal said of `q[i]`.
fn plant_defined<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> Result<()> {
    let m = sys.m();
    for i in 0..sys.n {
        let q = &pt.x[i * m..(i + 1) * m];
        match sys.model.check_state(q, "this state") {
            Ok(()) => {}
            Err(CorralError::Invalid { field, value, rule }) => {
                return Err(CorralError::invalid(
                    format!("q[{i}]"),
                    format!("{q:?}"),
                    format!("agent {}'s plant is not defined here: {field} = {value} {rule}", i + 1),
                ))
            }
            Err(other) => return Err(other),
        }
    }
    Ok(())
}

/// Refuse a list of `got` agents where the scenario has `n`, naming `field`.
fn agents(field: &str, got: usize, n: usize) -> Result<()> {
    if got == n {
        Ok(())
    } else {
        Err(CorralError::invalid(field, format!("{got} agents"), format!("the scenario has N = {n} agents")))
    }
}
