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

/// Points bucketed into square cells of side `h`, which points can move between
/// ([`relocate`](Self::relocate)): every point closer than h to a query lies in its cell or
/// the eight around it ([`near`](Self::near)), O(1) per query instead of O(N). Only
/// occupied cells are stored. The close pairs of a fixed set of points are
/// [`close_pairs`]'s.
pub struct CellList {
    h: f64,
    cells: Cells,
}

/// The occupied cells by their integer coordinates.
type Cells = std::collections::HashMap<(i64, i64), Vec<usize>, std::hash::BuildHasherDefault<CellHasher>>;

/// The hash of a cell's coordinates: one rotate, xor and multiply per word (the hash rustc
/// uses for its own tables, FxHash). Std's default SipHash resists flooding by chosen keys,
/// which coordinates computed from a state cannot mount, at several times the cost (a sixth
/// of a 1024-agent run's time, `perf record` on `corral simulate`, when the per-state pair
/// sets still came from this list), and it is seeded per process where this is not.
#[derive(Default, Clone, Copy)]
struct CellHasher(u64);

impl CellHasher {
    #[inline]
    fn add(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl std::hash::Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        bytes.iter().for_each(|&b| self.add(b as u64));
    }
    #[inline]
    fn write_i64(&mut self, w: i64) {
        self.add(w as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

impl CellList {
    /// Bucket `pos` into cells of side `h` (> 0); [`reach`](Self::reach) says when every
    /// pair closer than h is then found.
    pub fn new(pos: &[[f64; 2]], h: f64) -> CellList {
        let h = Self::side(h);
        let mut cells = Cells::default();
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
    /// The side of the cells for pairs closer than h: a hair wider than h, so that a pair
    /// just closer than h whose quotients by h round apart still lands in adjacent cells
    /// (coordinates below 10⁹·h; [`reach`](Self::reach) checks). Shared by [`close_pairs`].
    fn side(h: f64) -> f64 {
        h * (1.0 + 1e-6)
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

/// Every unordered pair (i < j) of `pos` closer than `h` (and possibly some pairs up to
/// 2√2·h apart), each once, in an order fixed by the positions; `f` returns false to stop
/// (then so does this). For positions where [`CellList::reach`] holds.
///
/// Every pair of adjacent cells is visited once, from the earlier of the two in the order
/// of (column, row): a cell's pairs with itself and with (c, r+1), (c+1, r−1), (c+1, r) and
/// (c+1, r+1). Where the cells spanned by the points number at most 4N + 64 (a swarm, not
/// a few far-flung points) they are a dense grid filled by a counting sort, O(N + pairs);
/// else the points are sorted by cell, O(N log N + pairs). No hashing and no list per cell:
/// this is the scan of the per-state pair sets (`graph::pairs_within`, once per
/// right-hand side with sensed collision pairs), where a hashed [`CellList`] cost a third
/// of a 1024-agent run and a comparison sort a tenth of a 10⁴-agent one.
pub fn close_pairs(pos: &[[f64; 2]], h: f64, mut f: impl FnMut(usize, usize) -> bool) -> bool {
    let h = CellList::side(h);
    let keys: Vec<(i64, i64)> = pos.iter().map(|&p| CellList::key(p, h)).collect();
    let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
    for k in &keys {
        (lo.0, lo.1, hi.0, hi.1) = (lo.0.min(k.0), lo.1.min(k.1), hi.0.max(k.0), hi.1.max(k.1));
    }
    let span = |a: i64, b: i64| b as i128 - a as i128 + 1;
    if !keys.is_empty() && span(lo.0, hi.0) * span(lo.1, hi.1) <= 4 * keys.len() as i128 + 64 {
        return grid_pairs(&keys, lo, (span(lo.0, hi.0) as usize, span(lo.1, hi.1) as usize), f);
    }
    let mut keyed: Vec<((i64, i64), usize)> = keys.into_iter().zip(0..).collect();
    keyed.sort_unstable();
    // each occupied cell: its key and where its points start in `keyed`
    let mut cells: Vec<((i64, i64), usize)> = Vec::new();
    for (k, &(key, _)) in keyed.iter().enumerate() {
        if cells.last().is_none_or(|c| c.0 != key) {
            cells.push((key, k));
        }
    }
    let run = |c: usize| &keyed[cells[c].1..cells.get(c + 1).map_or(keyed.len(), |next| next.1)];
    type Run<'a> = &'a [((i64, i64), usize)];
    fn across(f: &mut impl FnMut(usize, usize) -> bool, a: Run, b: Run) -> bool {
        a.iter().all(|&(_, i)| b.iter().all(|&(_, j)| f(i.min(j), i.max(j))))
    }
    let mut first = 0;
    for c in 0..cells.len() {
        let (cx, cy) = cells[c].0;
        let here = run(c);
        // within the cell: sorted by index, so i < j
        for (a, &(_, i)) in here.iter().enumerate() {
            if !here[a + 1..].iter().all(|&(_, j)| f(i, j)) {
                return false;
            }
        }
        if c + 1 < cells.len() && cells[c + 1].0 == (cx, cy.saturating_add(1)) && !across(&mut f, here, run(c + 1)) {
            return false;
        }
        let (lo, hi) = ((cx.saturating_add(1), cy.saturating_sub(1)), (cx.saturating_add(1), cy.saturating_add(1)));
        while first < cells.len() && cells[first].0 < lo {
            first += 1;
        }
        let mut d = first;
        while d < cells.len() && cells[d].0 <= hi {
            // d == c only where the column saturated (a coordinate out of reach)
            if d != c && !across(&mut f, here, run(d)) {
                return false;
            }
            d += 1;
        }
    }
    true
}

/// [`close_pairs`] on a dense grid of `size` = (columns, rows) cells from `lo`: the points
/// ordered by cell by a counting sort (by index within a cell, so i < j there).
fn grid_pairs(
    keys: &[(i64, i64)],
    lo: (i64, i64),
    size: (usize, usize),
    mut f: impl FnMut(usize, usize) -> bool,
) -> bool {
    let (cols, rows) = size;
    let cell = |k: (i64, i64)| (k.0 - lo.0) as usize * rows + (k.1 - lo.1) as usize;
    let mut start = vec![0usize; cols * rows + 1];
    for &k in keys {
        start[cell(k) + 1] += 1;
    }
    for c in 0..cols * rows {
        start[c + 1] += start[c];
    }
    let mut order = vec![0usize; keys.len()];
    let mut next = start.clone();
    for (i, &k) in keys.iter().enumerate() {
        let c = cell(k);
        order[next[c]] = i;
        next[c] += 1;
    }
    let points = |c: usize| &order[start[c]..start[c + 1]];
    let mut across = |a: &[usize], b: &[usize]| a.iter().all(|&i| b.iter().all(|&j| f(i.min(j), i.max(j))));
    for x in 0..cols {
        for y in 0..rows {
            let here = points(x * rows + y);
            if here.is_empty() {
                continue;
            }
            for (a, &i) in here.iter().enumerate() {
                if !here[a + 1..].iter().all(|&j| across(&[i], &[j])) {
                    return false;
                }
            }
            if y + 1 < rows && !across(here, points(x * rows + y + 1)) {
                return false;
            }
            if x + 1 < cols {
                for yy in y.saturating_sub(1)..(y + 2).min(rows) {
                    if !across(here, points((x + 1) * rows + yy)) {
                        return false;
                    }
                }
            }
        }
    }
    true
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
    close_pairs(pos, h, ok)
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
