//! How the sampler of admissible states scales: lattices of the paper's model (spacing
//! 0.8 m) of N agents, 100 draws on properties/paper.toml's domain; the fraction admissible,
//! the fraction also 10⁻³ from the switching surfaces (what the pointwise claims need with
//! the paper's potentials), and the time per draw — of the plain draw and of `draw_away`,
//! which draws the jitter of the agents near a switching surface again.
//!
//! `cargo run --release --example sampling -- 48 256 1024`

use corral::certify::sampling::{self, SplitMix};
use corral::certify::spec::PropertySpec;
use corral::scenario::{Overrides, Scenario};

fn lattice(n: usize) -> Scenario {
    let side = (n as f64).sqrt().ceil() as usize;
    let base = std::fs::read_to_string("scenarios/paper.toml").expect("run from the repository");
    let mut v: toml::Value = toml::from_str(&base).unwrap();
    let pos =
        (0..n).map(|k| toml::Value::Array(vec![(0.8 * (k % side) as f64).into(), (0.8 * (k / side) as f64).into()]));
    v["agents"]["positions"] = toml::Value::Array(pos.collect());
    v["region"]["radius"] = (0.8 * side as f64 + 2.0).into();
    Scenario::parse(&toml::to_string(&v).unwrap(), &Overrides::default()).unwrap()
}

fn main() {
    let spec = PropertySpec::load(std::path::Path::new("properties/paper.toml")).unwrap();
    let sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    for n in if sizes.is_empty() { vec![48, 256, 1024] } else { sizes } {
        let s = lattice(n);
        let mu = spec.domain.switching_margin;
        let draws = 100;
        // the plain draw, then the draw whose near-switching agents are jittered again
        for (name, margin) in [("draw", None), ("draw_away", Some(mu))] {
            let t0 = std::time::Instant::now();
            let (mut ok, mut away) = (0, 0);
            for k in 0..draws {
                let mut rng = SplitMix::stream(1, k);
                if let Some(pt) = sampling::draw_away(&s.system, &s.initial, &spec.domain, margin, &mut rng) {
                    ok += 1;
                    away += usize::from(sampling::distance_to_switching(&s.system, &pt) > mu);
                }
            }
            let ms = t0.elapsed().as_secs_f64() * 1e3 / draws as f64;
            println!(
                "N = {n:5}, {name:9}: admissible {ok}/{draws}, away from the switching surfaces {away}/{draws}, {ms:.2} ms per draw"
            );
        }
    }
}
