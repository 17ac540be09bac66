//! Controllers side by side (`corral versus`): one certification per controller of the same
//! scenario with the same spec, seed and budget — so the same sampled states, initial
//! conditions and runs (common random numbers: what is drawn depends on the scenario and
//! the seed, never on the controller) — gathered into versus.json ([`Versus`]) and one
//! table, versus.md ([`markdown`]).

use super::report::Report;
use super::verdict::Status;
use crate::sim::Summary;
use serde::Serialize;

/// versus.json
#[derive(Debug, Clone, Serialize)]
pub struct Versus {
    /// "corral-versus/1"
    pub format: String,
    /// the scenario's name
    pub scenario: String,
    /// the seed every certification used
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// the controllers, in the order asked
    pub controllers: Vec<String>,
    /// per claim, per controller
    pub claims: Vec<VersusClaim>,
    /// per controller, the numbers of the scenario's own run
    pub runs: Vec<VersusRun>,
}

/// One claim across the controllers.
#[derive(Debug, Clone, Serialize)]
pub struct VersusClaim {
    /// the claim's name
    pub claim: String,
    /// per controller, in the order of `controllers`
    pub per_controller: Vec<VersusCell>,
}

/// One claim under one controller: its verdict and evidence, as that controller's
/// report.json states them.
#[derive(Debug, Clone, Serialize)]
pub struct VersusCell {
    /// the controller
    pub controller: String,
    /// the status
    pub status: Status,
    /// the verdict in the words of report.md
    pub verdict: String,
    /// checks made
    pub checked: usize,
    /// the worst margin
    pub worst: Option<f64>,
    /// the witness, relative to versus.json's directory
    #[serde(skip_serializing_if = "Option::is_none")]
    pub witness: Option<String>,
}

/// The numbers of the scenario's own run under one controller (its summary.json).
#[derive(Debug, Clone, Serialize)]
pub struct VersusRun {
    /// the controller
    pub controller: String,
    /// why the run stopped
    pub stop: String,
    /// the first time from which every agent stays inside Ω (s)
    pub all_inside_time: Option<f64>,
    /// the smallest distance of any pair (m)
    pub min_pair_distance: f64,
    /// the largest neighbour distance (m)
    pub max_neighbor_distance: f64,
    /// V_m(0)
    pub v0: f64,
    /// the largest rise of V_m between samples
    pub max_v_increase: f64,
    /// the largest |u_i| at an output time
    pub max_control_norm: f64,
    /// Σ_i ∫|u_i|² dt over the output grid
    pub control_energy: f64,
}

/// versus.json from each controller's report and its own run's summary, in the order given;
/// `dir(controller)` is where that controller's report lies, relative to versus.json.
pub fn versus(entries: &[(String, Report, Summary)], dir: impl Fn(&str) -> String) -> Versus {
    let first = entries.first().map(|e| &e.1);
    let claims = first
        .map(|r| {
            r.properties
                .iter()
                .map(|p| VersusClaim {
                    claim: p.name.name().into(),
                    per_controller: entries
                        .iter()
                        .map(|(c, rep, _)| {
                            let q = rep.properties.iter().find(|q| q.name == p.name);
                            VersusCell {
                                controller: c.clone(),
                                status: q.map_or(Status::NotChecked, |q| q.status),
                                verdict: q.map_or("not checked".into(), |q| q.verdict_words()),
                                checked: q.map_or(0, |q| q.checked),
                                worst: q.and_then(|q| q.worst),
                                witness: q.and_then(|q| q.witness.as_ref()).map(|w| format!("{}/{w}", dir(c))),
                            }
                        })
                        .collect(),
                })
                .collect()
        })
        .unwrap_or_default();
    let runs = entries
        .iter()
        .map(|(c, _, s)| VersusRun {
            controller: c.clone(),
            stop: serde_json::to_value(&s.stop)
                .ok()
                .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(String::from)))
                .unwrap_or_else(|| format!("{:?}", s.stop)),
            all_inside_time: s.all_inside_time,
            min_pair_distance: s.min_pair_distance,
            max_neighbor_distance: s.max_neighbor_distance,
            v0: s.V0,
            max_v_increase: s.max_V_increase,
            max_control_norm: s.control_effort.max_norm,
            control_energy: s.control_effort.integral_squared.iter().sum(),
        })
        .collect();
    Versus {
        format: "corral-versus/1".into(),
        scenario: first.map_or(String::new(), |r| r.scenario.clone()),
        seed: first.map_or(0, |r| r.seed),
        budget: first.map_or(0, |r| r.budget),
        controllers: entries.iter().map(|e| e.0.clone()).collect(),
        claims,
        runs,
    }
}

/// versus.md: one table, a column per controller — each claim's verdict with its worst
/// margin, then the numbers of the scenario's own run.
pub fn markdown(v: &Versus) -> String {
    use crate::numfmt::sig;
    let mut s = format!(
        "# {}: controllers side by side\n\nEach controller certified with seed {} and budget {}: the same sampled states, initial conditions and runs for every controller (what is drawn depends on the scenario and the seed only). Each cell: the verdict, then the worst margin; each controller's report, witnesses and figures are in its directory.\n\n| claim | {} |\n|---|{}\n",
        v.scenario,
        v.seed,
        v.budget,
        v.controllers.join(" | "),
        "---|".repeat(v.controllers.len())
    );
    for c in &v.claims {
        let cells: Vec<String> = c
            .per_controller
            .iter()
            .map(|x| match x.worst {
                Some(w) => format!("{} ({})", x.verdict, sig(w, 3)),
                None => x.verdict.clone(),
            })
            .collect();
        s.push_str(&format!("| {} | {} |\n", c.claim, cells.join(" | ")));
    }
    s.push_str(&format!(
        "\nThe scenario's own run under each controller (summary.json):\n\n| quantity | {} |\n|---|{}\n",
        v.controllers.join(" | "),
        "---|".repeat(v.controllers.len())
    ));
    type Row = (&'static str, fn(&VersusRun) -> String);
    let rows: [Row; 8] = [
        ("stop", |r| r.stop.clone()),
        ("every agent inside Ω from (s)", |r| r.all_inside_time.map_or("never".into(), |t| format!("{t:.2}"))),
        ("smallest pair distance (m)", |r| sig(r.min_pair_distance, 4)),
        ("largest neighbour distance (m)", |r| sig(r.max_neighbor_distance, 4)),
        ("V_m(0)", |r| sig(r.v0, 4)),
        ("largest rise of V_m between samples", |r| sig(r.max_v_increase, 3)),
        ("largest \\|u_i\\| at an output time", |r| sig(r.max_control_norm, 4)),
        ("Σ_i ∫\\|u_i\\|² dt (output grid)", |r| sig(r.control_energy, 4)),
    ];
    for (name, f) in rows {
        let cells: Vec<String> = v.runs.iter().map(f).collect();
        s.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
    }
    s
}
