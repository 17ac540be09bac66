//! Gains given per agent or per pair, as the paper allows (κ_{i,ρ}, Γ_i, C_i, C_ij,
//! C'_ij): one value shared by every agent (or pair), or one per agent (a symmetric table
//! per pair).

/// A list of numbers per agent: one list shared by all agents, or one list per agent.
#[derive(Debug, Clone, PartialEq)]
pub struct PerAgent {
    values: Vec<f64>,
    len: usize,
    shared: bool,
}

impl PerAgent {
    /// The same list for every agent.
    pub fn shared(values: Vec<f64>) -> PerAgent {
        PerAgent { len: values.len(), values, shared: true }
    }

    /// One list per agent; every list must have the same length.
    ///
    /// # Panics
    /// When the lists differ in length (the scenario's checks refuse that first).
    pub fn each(lists: Vec<Vec<f64>>) -> PerAgent {
        let len = lists.first().map_or(0, |l| l.len());
        assert!(lists.iter().all(|l| l.len() == len), "per-agent lists of different lengths");
        PerAgent { values: lists.into_iter().flatten().collect(), len, shared: false }
    }

    /// Agent i's list (0-based).
    #[inline]
    pub fn of(&self, i: usize) -> &[f64] {
        if self.shared {
            &self.values
        } else {
            &self.values[i * self.len..(i + 1) * self.len]
        }
    }

    /// Whether every agent has the same list.
    pub fn is_shared(&self) -> bool {
        self.shared
    }

    /// The length of each list.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the lists are empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The smallest number of all lists (∞ when empty).
    pub fn min(&self) -> f64 {
        self.values.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// A gain per pair of agents: one shared value, or a symmetric N×N table (its diagonal is
/// not read).
#[derive(Debug, Clone, PartialEq)]
pub enum PairGains {
    /// The same gain for every pair.
    Shared(f64),
    /// C_ij = `c[i * n + j]` = `c[j * n + i]`.
    Table {
        /// the number of agents
        n: usize,
        /// the table, by rows
        c: Vec<f64>,
    },
    /// C_ij = the listed gain of the pair (i, j), `default` for every pair not listed.
    Sparse {
        /// the number of agents
        n: usize,
        /// the gain of a pair not listed
        default: f64,
        /// ((i, j), C_ij) with i < j (0-based), sorted, each pair once
        pairs: Vec<((u32, u32), f64)>,
    },
}

impl PairGains {
    /// The gain of pair (i, j), 0-based, i ≠ j.
    #[inline]
    pub fn of(&self, i: usize, j: usize) -> f64 {
        match self {
            PairGains::Shared(c) => *c,
            PairGains::Table { n, c } => c[i * n + j],
            PairGains::Sparse { default, pairs, .. } => {
                let key = (i.min(j) as u32, i.max(j) as u32);
                pairs.binary_search_by_key(&key, |p| p.0).map_or(*default, |k| pairs[k].1)
            }
        }
    }

    /// The smallest gain over all pairs (the shared value, or the table's smallest
    /// off-diagonal entry; for one agent, its table's one entry).
    pub fn min(&self) -> f64 {
        match self {
            PairGains::Shared(c) => *c,
            // one agent has no pair: its table's only (diagonal) entry stands for it
            PairGains::Table { n: 1, c } => c[0],
            PairGains::Table { n, c } => (0..*n)
                .flat_map(|i| (0..*n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| c[i * n + j])
                .fold(f64::INFINITY, f64::min),
            PairGains::Sparse { n, default, pairs } => {
                let listed = pairs.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                // the default stands for the pairs not listed (and for a lone agent)
                if pairs.len() < n * n.saturating_sub(1) / 2 || *n <= 1 {
                    listed.min(*default)
                } else {
                    listed
                }
            }
        }
    }
}
