//! Scenario builders shared by the integration tests.
#![allow(dead_code)]

use corral::scenario::{Overrides, Scenario};

/// A scenario text with the given model, order, positions and options.
pub fn scenario_text(model: &str, m: usize, positions: &[[f64; 2]], potentials: &str, pairs: &str) -> String {
    let p = if model == "vessel" { 3 } else { m };
    let theta: Vec<String> = (0..p).map(|l| format!("{}", 0.1 + 0.2 * l as f64)).collect();
    let kappa: Vec<String> = (0..m).map(|k| format!("{}", 0.5 + k as f64)).collect();
    let pos: Vec<String> = positions.iter().map(|q| format!("[{}, {}]", q[0], q[1])).collect();
    format!(
        r#"name = "test"
[dynamics]
model = "{model}"
order = {m}
theta = [{theta}]
[region]
radius = 2.5
x = {{ poly = [0.0, 1.0, 0.1] }}
y = {{ sin = [{{ amp = 1.0, freq = 1.0, phase = 0.3 }}] }}
[agents]
positions = [{pos}]
[ranges]
danger = 0.5
communication = 1.0
[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [{kappa}]
gamma = [{gamma}]
[options]
potentials = "{potentials}"
collision_pairs = "{pairs}"
"#,
        theta = theta.join(", "),
        pos = pos.join(", "),
        kappa = kappa.join(", "),
        gamma = (0..p)
            .map(|a| format!(
                "[{}]",
                (0..p)
                    .map(|b| if a == b {
                        "2.0".to_string()
                    } else if a.abs_diff(b) == 1 {
                        "0.5".into()
                    } else {
                        "0.0".into()
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .collect::<Vec<_>>()
            .join(", "),
    )
}

pub fn build(model: &str, m: usize, positions: &[[f64; 2]], potentials: &str, pairs: &str) -> Scenario {
    Scenario::parse(&scenario_text(model, m, positions, potentials, pairs), &Overrides::default())
        .expect("valid test scenario")
}

/// A small deterministic generator (so tests need no RNG crate beyond proptest).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// Positions of N agents forming a connected graph at spacing in [0.35, 0.85]·R,
/// no pair within `eps` of 0 or of R.
pub fn connected_positions(rng: &mut Lcg, n: usize, centre: [f64; 2], eps: f64) -> Vec<[f64; 2]> {
    let big_r = 1.0;
    let mut pos = vec![centre];
    while pos.len() < n {
        let anchor = pos[(rng.next() * pos.len() as f64) as usize % pos.len()];
        let d = rng.range(0.35, 0.85) * big_r;
        let a = rng.range(0.0, std::f64::consts::TAU);
        let q = [anchor[0] + d * a.cos(), anchor[1] + d * a.sin()];
        let ok = pos.iter().all(|p| {
            let dd = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            dd > 0.3 && (dd - big_r).abs() > eps
        });
        if ok {
            pos.push(q);
        }
    }
    pos
}
