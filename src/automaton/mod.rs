//! Transition-based generalized Büchi automata (TGBA) and state-based Büchi
//! automata: translation from LTL, degeneralization, HOA v1 and DOT output;
//! hands an `Automaton` to `product`.
//!
//! Acceptance is on transitions: a run is accepting when, for every
//! acceptance set, it takes edges carrying that set's mark infinitely often.
//! A state-based Büchi automaton (from [`degeneralize`]) instead marks states.
//! Guards are cubes (conjunctions of literals), never one edge per valuation.

mod degeneralize;
mod hoa;
mod simulation;
mod translate;

pub use degeneralize::degeneralize;
pub use hoa::{write_dot, write_hoa};
pub use translate::{translate, translate_limited, TranslateError, TranslateLimits};

use std::fmt;

/// Index of a state.
pub type StateId = usize;

/// A conjunction of literals over proposition indices, sorted by index.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    literals: Vec<(u32, bool)>,
}

impl Cube {
    /// The cube `true`.
    pub fn top() -> Cube {
        Cube::default()
    }

    /// The single literal `p` (or `!p` when `positive` is false).
    pub fn literal(p: u32, positive: bool) -> Cube {
        Cube {
            literals: vec![(p, positive)],
        }
    }

    /// The literals, sorted by proposition index.
    pub fn literals(&self) -> &[(u32, bool)] {
        &self.literals
    }

    /// Whether this is `true`.
    pub fn is_top(&self) -> bool {
        self.literals.is_empty()
    }

    /// The conjunction, or `None` when it is unsatisfiable.
    pub fn and(&self, other: &Cube) -> Option<Cube> {
        let (a, b) = (&self.literals, &other.literals);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    out.push(b[j]);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    if a[i].1 != b[j].1 {
                        return None;
                    }
                    out.push(a[i]);
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Some(Cube { literals: out })
    }

    /// Whether every valuation satisfying `self` satisfies `weaker`.
    pub fn implies(&self, weaker: &Cube) -> bool {
        weaker
            .literals
            .iter()
            .all(|l| self.literals.binary_search(l).is_ok())
    }

    /// Whether the valuation (`holds(p)` for each proposition) satisfies the cube.
    pub fn eval(&self, holds: impl Fn(u32) -> bool) -> bool {
        self.literals
            .iter()
            .all(|&(p, positive)| holds(p) == positive)
    }

    /// If the two cubes differ only in the sign of one literal, their disjunction.
    fn merge(&self, other: &Cube) -> Option<Cube> {
        if self.literals.len() != other.literals.len() {
            return None;
        }
        let mut differing = None;
        for (k, (a, b)) in self.literals.iter().zip(&other.literals).enumerate() {
            if a.0 != b.0 {
                return None;
            }
            if a.1 != b.1 {
                if differing.is_some() {
                    return None;
                }
                differing = Some(k);
            }
        }
        let k = differing?;
        let mut literals = self.literals.clone();
        literals.remove(k);
        Some(Cube { literals })
    }
}

/// A set of acceptance-set indices.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Marks {
    words: Vec<u64>,
}

impl Marks {
    /// The empty set.
    pub fn new() -> Marks {
        Marks::default()
    }

    /// `{0, 1, ..., n - 1}`.
    pub fn all(n: usize) -> Marks {
        let mut m = Marks::new();
        for i in 0..n {
            m.insert(i);
        }
        m
    }

    /// Adds set `i`.
    pub fn insert(&mut self, i: usize) {
        if self.words.len() <= i / 64 {
            self.words.resize(i / 64 + 1, 0);
        }
        self.words[i / 64] |= 1 << (i % 64);
    }

    /// Whether set `i` is in.
    pub fn contains(&self, i: usize) -> bool {
        self.words
            .get(i / 64)
            .is_some_and(|w| w & (1 << (i % 64)) != 0)
    }

    /// Adds every set of `other`.
    pub fn union_with(&mut self, other: &Marks) {
        if self.words.len() < other.words.len() {
            self.words.resize(other.words.len(), 0);
        }
        for (w, o) in self.words.iter_mut().zip(&other.words) {
            *w |= o;
        }
    }

    /// Number of sets in.
    pub fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether no set is in.
    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|w| *w == 0)
    }

    /// The indices, ascending.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(k, &w)| {
            (0..64)
                .filter(move |b| w & (1 << b) != 0)
                .map(move |b| k * 64 + b)
        })
    }
}

/// One edge: guard, acceptance marks, target.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Edge {
    /// The letters that may take this edge.
    pub guard: Cube,
    /// Acceptance sets this edge belongs to (empty for state-based automata).
    pub marks: Marks,
    /// The target state.
    pub target: StateId,
}

/// Removes the edges that another edge of the same state makes redundant:
/// same target, a guard at least as weak and at least the same marks (of
/// equal edges the first stays). The language is unchanged: every run using
/// a removed edge can use the one that subsumes it instead.
pub(crate) fn drop_subsumed(out: &mut Vec<Edge>) {
    if out.len() < 2 {
        return;
    }
    let subset = |a: &Marks, b: &Marks| a.iter().all(|i| b.contains(i));
    // Within a target, weakest guards first and, among equal guards, most
    // marks first: an edge can then be subsumed only by one before it, and
    // only by a kept one (subsumption is transitive), so each edge is
    // compared with the few kept so far, not with the whole group.
    out.sort_by(|a, b| {
        a.target
            .cmp(&b.target)
            .then(a.guard.literals().len().cmp(&b.guard.literals().len()))
            .then(b.marks.len().cmp(&a.marks.len()))
            .then_with(|| a.cmp(b))
    });
    let mut kept: Vec<Edge> = Vec::with_capacity(out.len());
    let mut group_start = 0;
    for e in out.drain(..) {
        if kept.get(group_start).is_some_and(|k| k.target != e.target) {
            group_start = kept.len();
        }
        let subsumed = kept[group_start..]
            .iter()
            .any(|k| e.guard.implies(&k.guard) && subset(&e.marks, &k.marks));
        if !subsumed {
            kept.push(e);
        }
    }
    *out = kept;
}

/// An ω-automaton over valuations of `propositions`.
#[derive(Clone, Debug, PartialEq)]
pub struct Automaton {
    /// Proposition names, sorted; a guard's index `p` names `propositions[p]`.
    pub propositions: Vec<String>,
    /// The initial state.
    pub initial: StateId,
    /// Outgoing edges of each state.
    pub edges: Vec<Vec<Edge>>,
    /// Number of transition-based acceptance sets (generalized Büchi).
    pub acceptance_sets: usize,
    /// For a state-based Büchi automaton, which states are accepting.
    pub accepting_states: Option<Vec<bool>>,
}

impl Automaton {
    /// Number of states.
    pub fn state_count(&self) -> usize {
        self.edges.len()
    }

    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.iter().map(Vec::len).sum()
    }

    /// The state graph (edge targets per state), for SCC and reachability passes.
    pub(crate) fn graph(&self) -> crate::scc::Graph {
        let adjacency: Vec<Vec<usize>> = self
            .edges
            .iter()
            .map(|out| out.iter().map(|e| e.target).collect())
            .collect();
        crate::scc::Graph::from_adjacency(&adjacency)
    }
}

impl fmt::Display for Cube {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.literals.is_empty() {
            return write!(f, "t");
        }
        for (k, (p, positive)) in self.literals.iter().enumerate() {
            if k > 0 {
                write!(f, "&")?;
            }
            write!(f, "{}{p}", if *positive { "" } else { "!" })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_conjunction_detects_conflicts() {
        let a = Cube::literal(0, true);
        let not_a = Cube::literal(0, false);
        let b = Cube::literal(1, true);
        assert_eq!(a.and(&not_a), None);
        let ab = a.and(&b).unwrap();
        assert!(ab.implies(&a) && !a.implies(&ab));
        assert_eq!(ab.to_string(), "0&1");
        assert_eq!(a.and(&b).unwrap().merge(&not_a.and(&b).unwrap()), Some(b));
    }

    #[test]
    fn marks_hold_many_sets() {
        let mut m = Marks::new();
        m.insert(3);
        m.insert(130);
        assert_eq!(m.iter().collect::<Vec<_>>(), vec![3, 130]);
        assert_eq!(Marks::all(200).len(), 200);
    }
}
