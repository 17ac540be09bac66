//! The per-draw geometry at scale: the cell-list forms of `keeps_graph`, `admissible` and
//! the switching distance against every-pair comparisons written here, on formations with
//! pairs placed on and beside every threshold; and `draw_away` — a draw already away from
//! the switching surfaces is `draw`'s bit for bit, and ≥ 90 % of the draws at N = 256 and
//! 1024 are kept away (46 % before it at 1024).

use crate::common;
use corral::certify::sampling::{self, SplitMix};
use corral::certify::spec::PropertySpec;
use corral::geometry::{self, dist, CellList};
use corral::scenario::{Overrides, Scenario};
use proptest::prelude::*;

fn graph_every_pair(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> (bool, bool) {
    let n = pos.len();
    let mut keeps = true;
    let mut admissible = true;
    for i in 0..n {
        for j in i + 1..n {
            let d = dist(pos[i], pos[j]);
            let neighbours = nb[i].contains(&j);
            keeps &= d > eps && if neighbours { d < big_r - eps } else { d > big_r + eps };
            admissible &= d > eps && !(neighbours && d >= big_r - eps);
        }
    }
    (keeps, admissible)
}

/// Positions on a jittered lattice of `n` (above the cell lists' threshold of 64), with
/// some pairs moved onto R ± ε, ε and r exactly and the graph taken at R from a
/// perturbation of them (so it is sometimes kept and sometimes not).
fn formation() -> impl Strategy<Value = (Vec<[f64; 2]>, Vec<Vec<usize>>)> {
    (65usize..200, any::<u64>()).prop_map(|(n, seed)| {
        let mut rng = SplitMix(seed);
        let side = (n as f64).sqrt().ceil() as usize;
        let spacing = rng.range(0.55, 1.05);
        let mut pos: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let j = rng.range(-0.02, 0.02);
                [spacing * (k % side) as f64 + j, spacing * (k / side) as f64 - j]
            })
            .collect();
        // pairs placed exactly on the thresholds the rules compare with
        for &d in &[1.0 - 1e-3, 1.0 + 1e-3, 1e-3, 0.5, 1.0] {
            let i = (rng.uniform() * (n - 1) as f64) as usize;
            pos[i + 1] = [pos[i][0] + d, pos[i][1]];
        }
        let cut = 1.0 + rng.range(-2e-3, 2e-3);
        let nb: Vec<Vec<usize>> =
            (0..n).map(|i| (0..n).filter(|&j| j != i && dist(pos[i], pos[j]) < cut).collect()).collect();
        (pos, nb)
    })
}

proptest! {
    #![proptest_config(common::cases(64))]

    /// keeps_graph and admissible by cell list are the every-pair rules, on every formation.
    #[test]
    fn cell_lists_decide_the_graph_rules_as_every_pair_does((pos, nb) in formation()) {
        for eps in [1e-3, 0.05] {
            let (keeps, admissible) = graph_every_pair(&pos, &nb, 1.0, eps);
            prop_assert_eq!(geometry::keeps_graph(&pos, &nb, 1.0, eps), keeps);
            prop_assert_eq!(geometry::admissible(&pos, &nb, 1.0, eps), admissible);
            // the per-agent rules with a cell list, against the every-pair rule for agent i
            let keeps_cells = CellList::new(&pos, 1.0 + eps);
            let adm_cells = CellList::new(&pos, eps);
            for i in (0..pos.len()).step_by(7) {
                let others = |rule: &dyn Fn(f64, bool) -> bool| {
                    (0..pos.len()).filter(|&j| j != i).all(|j| rule(dist(pos[i], pos[j]), nb[i].contains(&j)))
                };
                let k = others(&|d, nbr| d > eps && if nbr { d < 1.0 - eps } else { d > 1.0 + eps });
                let a = others(&|d, nbr| d > eps && !(nbr && d >= 1.0 - eps));
                prop_assert_eq!(geometry::keeps_graph_at(Some(&keeps_cells), &pos, &nb, i, 1.0, eps), k);
                prop_assert_eq!(geometry::keeps_graph_at(None, &pos, &nb, i, 1.0, eps), k);
                prop_assert_eq!(geometry::admissible_at(Some(&adm_cells), &pos, &nb, i, 1.0, eps), a);
                prop_assert_eq!(geometry::admissible_at(None, &pos, &nb, i, 1.0, eps), a);
            }
        }
    }

    /// The sorted cells of side h find every pair closer than h, each once (i < j), and a
    /// cell list's neighbourhood of a point every point closer than h to it.
    #[test]
    fn sorted_cells_find_every_close_pair_once((pos, _nb) in formation(), h in 0.01f64..2.0) {
        let mut found = std::collections::BTreeMap::new();
        geometry::close_pairs(&pos, h, |i, j| {
            *found.entry((i, j)).or_insert(0) += 1;
            true
        });
        prop_assert!(found.iter().all(|(&(i, j), &c)| c == 1 && i < j), "{:?}", found.iter().find(|x| *x.1 != 1));
        // a scan stopped at its third pair visits three pairs and says it stopped
        let mut k = 0;
        let done = geometry::close_pairs(&pos, h, |_, _| {
            k += 1;
            k < 3
        });
        prop_assert_eq!((done, k), (found.len() < 3, found.len().min(3)));
        let cells = CellList::new(&pos, h);
        for i in (0..pos.len()).step_by(5) {
            let near: std::collections::BTreeSet<usize> = cells.near(pos[i]).collect();
            prop_assert!((0..pos.len()).all(|j| dist(pos[i], pos[j]) >= h || near.contains(&j)));
        }
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                if dist(pos[i], pos[j]) < h {
                    prop_assert!(found.contains_key(&(i, j)), "({}, {}) at {} < {}", i, j, dist(pos[i], pos[j]), h);
                }
            }
        }
    }
}

/// The paper's model on a square lattice of `n` agents (spacing 0.8 m) in a disc around it.
fn lattice(n: usize) -> Scenario {
    let side = (n as f64).sqrt().ceil() as usize;
    let base = std::fs::read_to_string("scenarios/paper.toml").unwrap();
    let mut v: toml::Value = toml::from_str(&base).unwrap();
    let pos =
        (0..n).map(|k| toml::Value::Array(vec![(0.8 * (k % side) as f64).into(), (0.8 * (k / side) as f64).into()]));
    v["agents"]["positions"] = toml::Value::Array(pos.collect());
    v["region"]["radius"] = (0.8 * side as f64 + 2.0).into();
    Scenario::parse(&toml::to_string(&v).unwrap(), &Overrides::default()).unwrap()
}

/// The switching distance is min(every-pair distance, r); a draw already away from the
/// switching surfaces is `draw`'s bit for bit; at N = 256 and 1024 at least 90 of 100
/// draws are kept away (the plain draw keeps 75 and 46), each admissible.
#[test]
fn draws_are_kept_away_from_the_switching_surfaces_at_scale() {
    let spec = PropertySpec::load(std::path::Path::new("properties/paper.toml")).unwrap();
    let mu = spec.domain.switching_margin;
    for (n, plain_at_most) in [(256, 90), (1024, 60)] {
        let s = lattice(n);
        let sys = &s.system;
        let (mut away, mut plain_away) = (0, 0);
        for k in 0..100 {
            let plain = sampling::draw(sys, &s.initial, &spec.domain, &mut SplitMix::stream(1, k));
            let kept = sampling::draw_away(sys, &s.initial, &spec.domain, Some(mu), &mut SplitMix::stream(1, k));
            let (Some(plain), Some(kept)) = (plain, kept) else { panic!("N = {n}, draw {k}: not admissible") };
            let d = sampling::distance_to_switching(sys, &kept);
            if k < 10 {
                let c = sys.region.centre(kept.t);
                let pos: Vec<[f64; 2]> = (0..n).map(|i| kept.x[i * sys.m()]).collect();
                let mut want = sys.pot.r;
                for i in 0..n {
                    want = want.min((dist(pos[i], c) - sys.pot.r0).abs());
                    for j in i + 1..n {
                        want = want.min((dist(pos[i], pos[j]) - sys.pot.r).abs());
                    }
                }
                assert_eq!(d, want, "N = {n}, draw {k}");
            }
            if sampling::distance_to_switching(sys, &plain) > mu {
                plain_away += 1;
                assert_eq!(plain.x, kept.x, "N = {n}, draw {k}: an away draw was changed");
                assert_eq!((plain.t, &plain.th), (kept.t, &kept.th));
            }
            away += usize::from(d > mu);
            assert!(sampling::admissible(sys, &kept.x, spec.domain.eps));
        }
        assert!(away >= 90, "N = {n}: {away} of 100 draws away from the switching surfaces");
        assert!(
            plain_away <= plain_at_most,
            "N = {n}: the plain draw kept {plain_away}: the test no longer tests the repair"
        );
    }
}
