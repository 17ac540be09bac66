//! Neighbour sets (3), collision pairs (6), spatial search, hop balls and colourings.
//!
//! The controller's cost per agent is kept bounded by the agent's neighbourhood: pairs
//! closer than r are found with a uniform grid (cells of side r), and the sparse
//! Jacobian products of the exact controller are taken with one seed per colour of a
//! distance colouring (Curtis–Powell–Reid), not one per agent.

use crate::geometry::{close_pairs, CellList};

/// Neighbour sets G_i = { j ≠ i : |q_i(0) − q_j(0)| ≤ R }, eq. (3), as sorted lists.
pub fn neighbors(positions: &[[f64; 2]], big_r: f64) -> Vec<Vec<usize>> {
    let n = positions.len();
    let mut adj = vec![Vec::new(); n];
    for (i, j) in pairs_within(positions, big_r, true) {
        adj[i].push(j);
        adj[j].push(i);
    }
    for a in &mut adj {
        a.sort_unstable();
    }
    adj
}

/// All unordered pairs (i < j) with |q_i − q_j| < radius (or ≤ with `inclusive`), sorted,
/// found by [`close_pairs`] in cells of side `radius`: cost O(N + pairs), not O(N²) (every
/// pair compared where cells could miss one: coordinates out of [`CellList::reach`]).
pub fn pairs_within(positions: &[[f64; 2]], radius: f64, inclusive: bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    if positions.len() < 2 || radius <= 0.0 {
        return out;
    }
    let r2 = radius * radius;
    let mut keep = |i: usize, j: usize| {
        let (p, q) = (positions[i], positions[j]);
        let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        if d2 < r2 || (inclusive && d2 <= r2) {
            out.push((i, j));
        }
        true
    };
    if CellList::reach(positions, radius) {
        close_pairs(positions, radius, &mut keep);
    } else {
        let n = positions.len();
        for i in 0..n {
            for j in i + 1..n {
                keep(i, j);
            }
        }
    }
    out.sort_unstable();
    out
}

/// The closest pair (i < j) and its distance, the first in (i, j) order among equals: the
/// result of comparing every pair, found with [`pairs_within`] at a radius that doubles
/// until some pair falls inside, O(N) cells instead of N²/2 pairs for a spread swarm.
/// `None` for fewer than two points or when no distance is a number.
pub fn closest_pair(positions: &[[f64; 2]]) -> Option<(f64, (usize, usize))> {
    let n = positions.len();
    let every_pair = || first_closest(positions, (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))));
    if n <= 32 {
        return every_pair();
    }
    // start from the spacing of N points spread evenly over the bounding box
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in positions {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut h = extent / (n as f64).sqrt();
    if !(h.is_finite() && h > 0.0) || positions.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return every_pair();
    }
    for _ in 0..64 {
        // every pair closer than h is in the (sorted) list, so the closest one is when any is
        match first_closest(positions, pairs_within(positions, h, false).into_iter()) {
            Some((d, ij)) if d < h => return Some((d, ij)),
            _ => h *= 2.0,
        }
    }
    every_pair()
}

/// The first pair of `pairs` at the smallest distance that is a number.
fn first_closest(positions: &[[f64; 2]], pairs: impl Iterator<Item = (usize, usize)>) -> Option<(f64, (usize, usize))> {
    let mut best: Option<(f64, (usize, usize))> = None;
    for (i, j) in pairs {
        let d = crate::geometry::dist(positions[i], positions[j]);
        if !d.is_nan() && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, (i, j)));
        }
    }
    best
}

/// True when the undirected graph with these adjacency lists is connected (N ≤ 1 is).
pub fn is_connected(adj: &[Vec<usize>]) -> bool {
    if adj.len() <= 1 {
        return true;
    }
    ball(adj, 0, usize::MAX).len() == adj.len()
}

/// Sorted list of nodes within `hops` hops of `i` (including i).
pub fn ball(adj: &[Vec<usize>], i: usize, hops: usize) -> Vec<usize> {
    BallSearch::new(adj.len()).ball(adj, i, hops)
}

/// Breadth-first hop balls that share one scratch array: after an O(N) start, each ball
/// costs O(its size and edges), so the balls of every agent cost O(Σ ball sizes), not
/// O(N²).
#[derive(Debug, Clone)]
pub struct BallSearch {
    seen: Vec<u32>,
    stamp: u32,
    dist: Vec<usize>,
    queue: Vec<usize>,
}

impl BallSearch {
    /// Scratch for graphs of n nodes.
    pub fn new(n: usize) -> Self {
        BallSearch { seen: vec![0; n], stamp: 0, dist: vec![0; n], queue: Vec::new() }
    }

    /// Sorted list of nodes within `hops` hops of `i` (including i).
    pub fn ball(&mut self, adj: &[Vec<usize>], i: usize, hops: usize) -> Vec<usize> {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.stamp = 1;
        }
        let stamp = self.stamp;
        self.queue.clear();
        self.queue.push(i);
        self.seen[i] = stamp;
        self.dist[i] = 0;
        let mut head = 0;
        while head < self.queue.len() {
            let a = self.queue[head];
            head += 1;
            let da = self.dist[a];
            if da == hops {
                continue;
            }
            for &b in &adj[a] {
                if self.seen[b] != stamp {
                    self.seen[b] = stamp;
                    self.dist[b] = da + 1;
                    self.queue.push(b);
                }
            }
        }
        let mut v = self.queue.clone();
        v.sort_unstable();
        v
    }
}

/// Adjacency lists from a list of unordered pairs.
pub fn adjacency(n: usize, pairs: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut adj = vec![Vec::new(); n];
    for &(i, j) in pairs {
        adj[i].push(j);
        adj[j].push(i);
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// A colouring for the compressed Jacobian products of footprints of radius h: two
/// agents get different colours whenever some agent's footprint contains both (they are
/// at most 2h hops apart). `members[c]` lists the pairs (j, i) with i ∈ ball(j, h) and
/// colour(i) = c, so a product seeded on colour c is split back per source agent i.
#[derive(Debug, Clone, PartialEq)]
pub struct Coloring {
    /// colour of each agent
    pub color: Vec<usize>,
    /// agents of each colour
    pub classes: Vec<Vec<usize>>,
    /// per colour: (receiving agent j, source agent i ∈ ball(j, h) of that colour)
    pub members: Vec<Vec<(usize, usize)>>,
}

impl Coloring {
    /// Greedy distance-2h colouring over the footprint balls `balls[j] = ball(j, h)`.
    pub fn new(adj: &[Vec<usize>], balls: &[Vec<usize>], h: usize) -> Self {
        let n = adj.len();
        let mut color = vec![usize::MAX; n];
        let mut search = BallSearch::new(n);
        for i in 0..n {
            let near = search.ball(adj, i, h.saturating_mul(2));
            let mut used: Vec<usize> = near.iter().map(|&k| color[k]).filter(|&c| c != usize::MAX).collect();
            used.sort_unstable();
            used.dedup();
            let mut c = 0;
            for u in used {
                if u == c {
                    c += 1;
                } else if u > c {
                    break;
                }
            }
            color[i] = c;
        }
        Self::from_colors(color, balls)
    }

    /// One colour per agent: the dense reference the colouring is tested against.
    pub fn dense(n: usize) -> Self {
        let balls: Vec<Vec<usize>> = (0..n).map(|_| (0..n).collect()).collect();
        Self::from_colors((0..n).collect(), &balls)
    }

    fn from_colors(color: Vec<usize>, balls: &[Vec<usize>]) -> Self {
        let nc = color.iter().copied().max().map_or(0, |c| c + 1);
        let mut classes = vec![Vec::new(); nc];
        for (i, &c) in color.iter().enumerate() {
            classes[c].push(i);
        }
        let mut members = vec![Vec::new(); nc];
        for (j, b) in balls.iter().enumerate() {
            for &i in b {
                members[color[i]].push((j, i));
            }
        }
        Coloring { color, classes, members }
    }
}
