//! Distances in the plane and the tests on pairs that every part of corral uses: the
//! Euclidean distance, neighbourhood in a fixed graph, and whether a configuration keeps
//! a graph with a margin.

/// |a − b|.
#[inline]
pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// |a|.
#[inline]
pub fn norm(a: [f64; 2]) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

/// j ∈ G_i, with `neighbors[i]` sorted.
#[inline]
pub fn is_neighbor(neighbors: &[Vec<usize>], i: usize, j: usize) -> bool {
    neighbors[i].binary_search(&j).is_ok()
}

/// The unordered pairs (i < j) of a graph given by sorted adjacency lists.
pub fn graph_pairs(neighbors: &[Vec<usize>]) -> Vec<(usize, usize)> {
    (0..neighbors.len()).flat_map(|i| neighbors[i].iter().filter(move |&&j| j > i).map(move |&j| (i, j))).collect()
}

/// Below this many points comparing every pair is cheaper than hashing them into cells
/// (`cargo run --release --example sampling`).
pub const CELLS_ABOVE: usize = 64;

/// Points bucketed into square cells of side `h`: every pair closer than h lies in one
/// cell or two adjacent ones, so the close pairs are found in O(N + close pairs) instead of
/// O(N²). Only occupied cells are stored.
pub struct CellList {
    h: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl CellList {
    /// Bucket `pos` into cells of side `h` (> 0); [`reach`](Self::reach) says when every
    /// pair closer than h is then found.
    pub fn new(pos: &[[f64; 2]], h: f64) -> CellList {
        // a hair wider than h: a pair just closer than h whose quotients by h round apart
        // still lands in adjacent cells (coordinates below 10⁹·h; `reach` checks)
        let h = h * (1.0 + 1e-6);
        let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
        for (i, p) in pos.iter().enumerate() {
            cells.entry(Self::key(*p, h)).or_default().push(i);
        }
        CellList { h, cells }
    }
    /// Whether a cell list of side `h` finds every pair of `pos` closer than h: finite
    /// coordinates below 10⁸·h (10⁹·h is what [`covers`](Self::covers) asks of a query,
    /// leaving room for moves), and h positive and finite.
    pub fn reach(pos: &[[f64; 2]], h: f64) -> bool {
        h > 0.0 && h.is_finite() && pos.iter().all(|p| p[0].abs() < 1e8 * h && p[1].abs() < 1e8 * h)
    }
    /// Whether a cell list pays for `pos`: more than [`CELLS_ABOVE`] points, and in reach.
    pub fn pays(pos: &[[f64; 2]], h: f64) -> bool {
        pos.len() > CELLS_ABOVE && Self::reach(pos, h)
    }
    /// Whether [`near`](Self::near) finds every point closer than h to `q`.
    pub fn covers(&self, q: [f64; 2]) -> bool {
        q[0].abs() < 1e9 * self.h && q[1].abs() < 1e9 * self.h
    }
    /// Point `i` moved from `from` to `to`.
    pub fn relocate(&mut self, i: usize, from: [f64; 2], to: [f64; 2]) {
        let (a, b) = (Self::key(from, self.h), Self::key(to, self.h));
        if a == b {
            return;
        }
        if let Some(v) = self.cells.get_mut(&a) {
            v.retain(|&k| k != i);
            if v.is_empty() {
                self.cells.remove(&a);
            }
        }
        self.cells.entry(b).or_default().push(i);
    }
    fn key(p: [f64; 2], h: f64) -> (i64, i64) {
        // `as` saturates (NaN to 0): a point out of reach lands in some cell, found or not
        ((p[0] / h).floor() as i64, (p[1] / h).floor() as i64)
    }
    /// Every unordered pair (i < j) closer than `h` (and possibly some pairs up to 2√2·h
    /// apart), each once, in no promised order; `f` returns false to stop.
    pub fn pairs(&self, mut f: impl FnMut(usize, usize) -> bool) -> bool {
        const HALF: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        for (&(cx, cy), here) in &self.cells {
            for (a, &i) in here.iter().enumerate() {
                for &j in &here[a + 1..] {
                    if !f(i.min(j), i.max(j)) {
                        return false;
                    }
                }
            }
            for (dx, dy) in HALF {
                if let Some(there) = self.cells.get(&(cx.saturating_add(dx), cy.saturating_add(dy))) {
                    for &i in here {
                        for &j in there {
                            if !f(i.min(j), i.max(j)) {
                                return false;
                            }
                        }
                    }
                }
            }
        }
        true
    }
    /// The points in q's cell and the eight around it: every point closer than h to q.
    pub fn near(&self, q: [f64; 2]) -> impl Iterator<Item = usize> + '_ {
        let (cx, cy) = Self::key(q, self.h);
        (-1..=1).flat_map(move |dx| {
            (-1..=1).flat_map(move |dy| {
                self.cells.get(&(cx.saturating_add(dx), cy.saturating_add(dy))).into_iter().flatten().copied()
            })
        })
    }
}

/// Whether positions keep the graph `nb` with margin ε: neighbour pairs closer than R − ε,
/// other pairs farther than R + ε, every pair farther than ε. The neighbour pairs are read
/// from the graph and the others found within R + ε by a [`CellList`]: O(N + |E| + close
/// pairs), the same answer as comparing every pair.
pub fn keeps_graph(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> bool {
    let edges_ok = (0..pos.len()).all(|i| {
        nb[i].iter().filter(|&&j| j > i).all(|&j| {
            let d = dist(pos[i], pos[j]);
            d > eps && d < big_r - eps
        })
    });
    edges_ok
        && close_pairs_ok(pos, big_r + eps, |i, j| {
            let d = dist(pos[i], pos[j]);
            is_neighbor(nb, i, j) || d > big_r + eps
        })
}

/// True when every pair is farther than ε and every neighbour pair closer than R − ε: the
/// graph's pairs read from it, the others' ε found by a [`CellList`] (O(N + |E| + close
/// pairs), the same answer as comparing every pair).
pub fn admissible(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> bool {
    let edges_ok = (0..pos.len())
        .all(|i| nb[i].iter().filter(|&&j| j > i).all(|&j| pair_admissible(dist(pos[i], pos[j]), true, big_r, eps)));
    edges_ok && close_pairs_ok(pos, eps, |i, j| dist(pos[i], pos[j]) > eps)
}

/// `ok(i, j)` for every pair closer than `h`, by a [`CellList`]; every pair compared where
/// a cell list could miss one (a non-finite or far coordinate).
fn close_pairs_ok(pos: &[[f64; 2]], h: f64, ok: impl Fn(usize, usize) -> bool) -> bool {
    if !CellList::pays(pos, h) {
        let n = pos.len();
        return (0..n).all(|i| (i + 1..n).all(|j| ok(i, j)));
    }
    CellList::new(pos, h).pairs(ok)
}

/// The rule of [`keeps_graph`] for agent i's pairs. With `cells` a [`CellList`] of `pos`
/// of side ≥ R + ε (built where [`CellList::reach`] held, each point relocated as it
/// moved): O(deg + agents near i); without, every pair of i.
pub fn keeps_graph_at(
    cells: Option<&CellList>,
    pos: &[[f64; 2]],
    nb: &[Vec<usize>],
    i: usize,
    big_r: f64,
    eps: f64,
) -> bool {
    let q = pos[i];
    let ok = |j: usize| {
        let d = dist(q, pos[j]);
        j == i || (d > eps && if is_neighbor(nb, i, j) { d < big_r - eps } else { d > big_r + eps })
    };
    pairs_of_ok(cells, q, pos.len(), &nb[i], ok)
}

/// The rule of [`admissible`] for agent i's pairs; `cells` as for [`keeps_graph_at`], of
/// side ≥ ε.
pub fn admissible_at(
    cells: Option<&CellList>,
    pos: &[[f64; 2]],
    nb: &[Vec<usize>],
    i: usize,
    big_r: f64,
    eps: f64,
) -> bool {
    let q = pos[i];
    let ok = |j: usize| j == i || pair_admissible(dist(q, pos[j]), is_neighbor(nb, i, j), big_r, eps);
    pairs_of_ok(cells, q, pos.len(), &nb[i], ok)
}

/// The rule of [`admissible`] for one pair at distance d: farther than ε, and closer than
/// R − ε when neighbours.
pub fn pair_admissible(d: f64, neighbors: bool, big_r: f64, eps: f64) -> bool {
    d > eps && !(neighbors && d >= big_r - eps)
}

/// `ok(j)` for each of agent i's neighbours `nb_i` and every agent a cell list finds near q
/// = q_i, or for every j without one (or with one that does not cover q).
fn pairs_of_ok(cells: Option<&CellList>, q: [f64; 2], n: usize, nb_i: &[usize], ok: impl Fn(usize) -> bool) -> bool {
    match cells.filter(|c| c.covers(q)) {
        Some(c) => nb_i.iter().all(|&j| ok(j)) && c.near(q).all(&ok),
        None => (0..n).all(ok),
    }
}
