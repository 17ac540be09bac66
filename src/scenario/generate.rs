//! Scenario generators: swarms of any size, written as scenario files.
//!
//! [`lattice`] is the large-N reference problem (`corral generate lattice --n N`): N
//! agents of the paper's model on a square lattice, herded into a disc that moves as in
//! the paper's example. Its text is a commented scenario like the shipped ones, so a run
//! of it reads and reruns like any other.

use crate::error::{CorralError, Result};
use crate::scenario::check::MAX_AGENTS;
use crate::system::CollisionPairs;

/// The danger range r and communication range R of the generated scenarios (m).
pub const LATTICE_RANGES: (f64, f64) = (0.5, 1.0);

/// f_{i,0} = |q − q_0|² − r_0² (m²) at the lattice's corners at t = 0: about where the
/// paper's four agents start (f ≈ 12 m² for |q − q_0| ≈ 4.3 m, r_0 = 2.5 m).
pub const CORNER_TARGET_FUNCTION: f64 = 12.0;

/// The scenario text of N agents of the paper's model (triple integrators, θ = (0.1, 0.5,
/// 0.5), the paper's gains) on a square lattice of side ⌈√N⌉ with `spacing` metres
/// between rows and columns, filled row by row.
///
/// - With r = 0.5 m < spacing < R = 1 m, each agent's neighbours are the lattice's four
///   nearest (diagonals are √2·spacing ≥ 0.71 m, beyond R for spacing > R/√2; closer
///   lattices add the diagonals), so G is connected.
/// - The region Ω(t) is a disc about the lattice's centre c whose radius puts the corners
///   at f_{i,0} = [`CORNER_TARGET_FUNCTION`] (r_0² = half diagonal² − 12 m²):
///   the target potential pulls the outermost agents as hard at every N, so the task does
///   not stiffen with the swarm. The radius is at least 1.6·r·√(N/π), 2.56 times the area
///   of N squares of side r (this decides below about 200 agents; with 1.25 the 64-agent
///   lattice was still not all inside at 20 s). It moves as in the paper, q_0(t) = c +
///   (t, sin t). It is at least 2R = 2 m, as the scenario rules ask r_0 > R (Assumption
///   2.2).
/// - Smooth potentials, the exact controller, rtol = atol = 1e-7, 20 s with samples every
///   0.1 s; `pairs` the collision pairs (`options.collision_pairs`): every pair within r
///   (`Sensed`, what `corral generate` writes unless told `--pairs neighbors`) or, as the
///   paper, only neighbours closer than r (`Neighbors`).
///
/// Refuses N = 0, N above the scenario limit, a spacing outside (r, R), and a spacing whose
/// scenario the checks would refuse (one that rounds a pair to distance R).
pub fn lattice(n: usize, spacing: f64, pairs: CollisionPairs) -> Result<String> {
    let (r, big_r) = LATTICE_RANGES;
    if n == 0 || n > MAX_AGENTS {
        return Err(CorralError::invalid("--n", n, format!("must be from 1 to {MAX_AGENTS}")));
    }
    if !(spacing > r && spacing < big_r) {
        return Err(CorralError::invalid(
            "--spacing",
            spacing,
            format!(
                "must lie strictly between r = {r} m and R = {big_r} m (neighbours on the lattice, no pair within r)"
            ),
        ));
    }
    let side = (1..=n).find(|s| s * s >= n).unwrap_or(n);
    let rows = n.div_ceil(side);
    let centre = [spacing * (side - 1) as f64 / 2.0, spacing * (rows - 1) as f64 / 2.0];
    // the farthest agents start at f_{i,0} = |q − q_0|² − r_0² = 12 m², where the paper's
    // agents start, whatever N is: the potential's pull on the outermost agents does
    // not grow with the swarm
    let half_diagonal2 = centre[0] * centre[0] + centre[1] * centre[1];
    // and the disc holds the swarm packed at r: 2.56 times the area of N squares of side r
    let holds = 1.6 * r * (n as f64 / std::f64::consts::PI).sqrt();
    let radius = (half_diagonal2 - CORNER_TARGET_FUNCTION).max(0.0).sqrt().max(holds).max(2.0 * big_r);
    let positions: Vec<String> = (0..n)
        .map(|k| format!("[{}, {}]", num(spacing * (k % side) as f64), num(spacing * (k / side) as f64)))
        .collect();
    let mut lines = String::new();
    for chunk in positions.chunks(8) {
        lines.push_str("  ");
        lines.push_str(&chunk.join(", "));
        lines.push_str(",\n");
    }
    let text = format!(
        r#"# {n} agents of the paper's model on a {side} × {rows} lattice, {spacing} m apart, herded into a
# disc of radius {radius} m about the lattice's centre c (the corners start at most at
# f = |q − q_0|² − r_0² = 12 m², as the paper's agents do) that moves as in the paper's example, q_0(t) = c + (t, sin t).
# Written by `corral generate lattice --n {n} --spacing {spacing}{pairs_flag}`; the generator and its
# choices: docs/formats.md, "Generated scenarios".
name = "lattice-{n}"

[dynamics]
model = "integrator-chain-lip"
order = 3
theta = [0.1, 0.5, 0.5]

[region]
radius = {radius}
x = {{ poly = [{cx}, 1.0] }}
y = {{ poly = [{cy}], sin = [{{ amp = 1.0, freq = 1.0, phase = 0.0 }}] }}

[agents]
positions = [
{lines}]

[ranges]
danger = {rr}
communication = {rbig}

[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [0.5, 4.0, 4.0]
gamma = 5.0

[options]
controller = "exact"
potentials = "smooth"
collision_pairs = "{pairs}"

[simulation]
t_end = 20.0
rtol = 1e-7
atol = 1e-7
output_dt = 0.1
"#,
        radius = num(radius),
        cx = num(centre[0]),
        cy = num(centre[1]),
        rr = num(r),
        rbig = num(big_r),
        pairs = pairs.name(),
        pairs_flag = if pairs == CollisionPairs::Sensed { String::new() } else { format!(" --pairs {}", pairs.name()) },
    );
    // what is written must be a scenario every command reads: a spacing a hair below R
    // rounds to pairs at R (an infinite barrier), which the checks refuse
    super::Scenario::parse(&text, &super::Overrides::default())
        .map_err(|e| CorralError::invalid("--spacing", spacing, format!("gives a scenario the checks refuse: {e}")))?;
    Ok(text)
}

/// A length as TOML: rounded to 1e-9 m (a lattice's k·spacing without the rounding
/// noise of the product), always with a decimal point.
fn num(v: f64) -> String {
    let s = format!("{v:.9}");
    let s = s.trim_end_matches('0');
    if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_string()
    }
}
