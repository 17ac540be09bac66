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

/// Whether positions keep the graph `nb` with margin ε: neighbour pairs closer than R − ε,
/// other pairs farther than R + ε, every pair farther than ε.
pub fn keeps_graph(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> bool {
    let n = pos.len();
    (0..n).all(|i| {
        (i + 1..n).all(|j| {
            let d = dist(pos[i], pos[j]);
            d > eps && if is_neighbor(nb, i, j) { d < big_r - eps } else { d > big_r + eps }
        })
    })
}

/// True when every pair is farther than ε and every neighbour pair closer than R − ε.
pub fn admissible(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> bool {
    let n = pos.len();
    (0..n).all(|i| (i + 1..n).all(|j| pair_admissible(dist(pos[i], pos[j]), is_neighbor(nb, i, j), big_r, eps)))
}

/// The rule of [`admissible`] for one pair at distance d: farther than ε, and closer than
/// R − ε when neighbours.
pub fn pair_admissible(d: f64, neighbors: bool, big_r: f64, eps: f64) -> bool {
    d > eps && !(neighbors && d >= big_r - eps)
}
