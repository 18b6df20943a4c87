//! Reduction of state-based Büchi automata by direct simulation: states that
//! simulate each other are merged, and an edge is dropped when a sibling edge
//! reads at least its letters into a state that simulates its target.
//!
//! `r` directly simulates `q` when `q` accepting implies `r` accepting and
//! every edge `q -a-> q'` is matched by an edge `r -a-> r'` with `r'`
//! simulating `q'`. Both reductions keep the language.
//!
//! # References
//! K. Etessami, T. Wilke, R. Schuller, "Fair simulation relations, parity
//! games, and state space reduction for Büchi automata", SIAM J. Comput. 2005
//! (quotients by direct simulation); F. Somenzi, R. Bloem, CAV 2000, and
//! L. Clemente, R. Mayr, "Efficient reduction of nondeterministic automata
//! with application to language inclusion testing", LMCS 2019 (pruning
//! edges to little brothers under direct simulation).

use super::translate::trim;
use super::{drop_subsumed, Automaton, Cube, Edge};
use crate::scc::tarjan;

/// Largest automaton reduced: the relation takes n^2 bits and each round
/// n^2 times the edges of two states.
const MAX_STATES: usize = 3000;

/// Most work one reduction round may take, counted as pairs of states times
/// the edges of both (an estimate of the first refinement pass): beyond,
/// the automaton is left as it is rather than spend seconds on it.
const MAX_WORK: usize = 20_000_000;

/// Most propositions for which letters are enumerated exactly; beyond, an
/// edge is matched by one edge whose guard it implies (sound, coarser).
const MAX_EXACT_PROPOSITIONS: usize = 8;

/// The letters an edge reads, as a bit set over valuations of the used
/// propositions (exact mode), or its cube (coarse mode).
enum Letters {
    Exact {
        /// One set per edge, in the order of `edges` flattened.
        sets: Vec<Vec<u64>>,
        /// Index in `sets` of each state's first edge.
        offsets: Vec<usize>,
    },
    Coarse,
}

impl Letters {
    fn of(b: &Automaton) -> Letters {
        let mut used: Vec<u32> = b
            .edges
            .iter()
            .flatten()
            .flat_map(|e| e.guard.literals().iter().map(|l| l.0))
            .collect();
        used.sort_unstable();
        used.dedup();
        if used.len() > MAX_EXACT_PROPOSITIONS {
            return Letters::Coarse;
        }
        let valuations = 1usize << used.len();
        let words = valuations.div_ceil(64);
        let sets = b
            .edges
            .iter()
            .flatten()
            .map(|e| {
                let mut set = vec![0u64; words];
                for v in 0..valuations {
                    let holds = |p: u32| {
                        let k = used.binary_search(&p).expect("every literal is used");
                        v >> k & 1 == 1
                    };
                    if e.guard.eval(holds) {
                        set[v / 64] |= 1 << (v % 64);
                    }
                }
                set
            })
            .collect();
        Letters::Exact {
            sets,
            offsets: edge_offsets(b),
        }
    }

    /// The letters of edge `i` of state `q` (exact mode).
    fn set<'a>(sets: &'a [Vec<u64>], offsets: &[usize], q: usize, i: usize) -> &'a [u64] {
        &sets[offsets[q] + i]
    }

    /// Whether edge `i` of state `q` reads no letter that its edge `j` does
    /// not.
    fn within(&self, q: usize, i: usize, j: usize, a: &Cube, b: &Cube) -> bool {
        match self {
            Letters::Coarse => a.implies(b),
            Letters::Exact { sets, offsets } => Letters::set(sets, offsets, q, i)
                .iter()
                .zip(Letters::set(sets, offsets, q, j))
                .all(|(x, y)| x & !y == 0),
        }
    }
}

/// Index of each edge in the flattened edge list, per state.
fn edge_offsets(b: &Automaton) -> Vec<usize> {
    let mut offsets = Vec::with_capacity(b.state_count() + 1);
    let mut total = 0;
    for out in &b.edges {
        offsets.push(total);
        total += out.len();
    }
    offsets.push(total);
    offsets
}

/// The largest direct simulation: `sim[q][r]` when `r` simulates `q`.
fn direct_simulation(b: &Automaton, accepting: &[bool], letters: &Letters) -> Vec<Vec<bool>> {
    let n = b.state_count();
    let mut sim: Vec<Vec<bool>> = (0..n)
        .map(|q| (0..n).map(|r| !accepting[q] || accepting[r]).collect())
        .collect();
    let matched = |sim: &Vec<Vec<bool>>, q: usize, r: usize| -> bool {
        b.edges[q].iter().enumerate().all(|(i, e)| match letters {
            Letters::Coarse => b.edges[r]
                .iter()
                .any(|f| sim[e.target][f.target] && e.guard.implies(&f.guard)),
            Letters::Exact { sets, offsets } => {
                // At most 2^8 letters: four words.
                let need = Letters::set(sets, offsets, q, i);
                let mut covered = [0u64; 4];
                for (j, f) in b.edges[r].iter().enumerate() {
                    if sim[e.target][f.target] {
                        for (c, s) in covered.iter_mut().zip(Letters::set(sets, offsets, r, j)) {
                            *c |= s;
                        }
                    }
                }
                need.iter().zip(&covered).all(|(n, c)| n & !c == 0)
            }
        })
    };
    // Every pair is checked once; a pair whose successors lose their
    // relation is checked again (predecessor pairs go on the work list).
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (q, out) in b.edges.iter().enumerate() {
        for e in out {
            if predecessors[e.target].last() != Some(&q) {
                predecessors[e.target].push(q);
            }
        }
    }
    let mut work: Vec<(usize, usize)> = (0..n)
        .flat_map(|q| (0..n).map(move |r| (q, r)))
        .filter(|&(q, r)| q != r && sim[q][r])
        .collect();
    let mut queued: Vec<Vec<bool>> = sim.clone();
    while let Some((q, r)) = work.pop() {
        queued[q][r] = false;
        if !sim[q][r] || matched(&sim, q, r) {
            continue;
        }
        sim[q][r] = false;
        for &p in &predecessors[q] {
            for &s in &predecessors[r] {
                if p != s && sim[p][s] && !queued[p][s] {
                    queued[p][s] = true;
                    work.push((p, s));
                }
            }
        }
    }
    sim
}

/// One round: the quotient by mutual simulation with little brothers
/// pruned, then the useless states removed.
fn reduce_once(b: &Automaton) -> Automaton {
    let n = b.state_count();
    let mut accepting = b.accepting_states.clone().unwrap_or_else(|| vec![false; n]);
    // A state on no cycle is visited at most once: whether it accepts does
    // not matter, and a non-accepting one is simulated more often.
    let components = tarjan(&b.graph(), 0..n);
    let mut on_cycle = vec![false; n];
    for (q, out) in b.edges.iter().enumerate() {
        for e in out {
            if components.of[e.target] == components.of[q] {
                on_cycle[q] = true;
            }
        }
    }
    for q in 0..n {
        accepting[q] &= on_cycle[q];
    }
    let letters = Letters::of(b);
    let sim = direct_simulation(b, &accepting, &letters);
    let class: Vec<usize> = (0..n)
        .map(|q| {
            (0..n)
                .find(|&r| sim[q][r] && sim[r][q])
                .expect("q simulates itself")
        })
        .collect();
    let mut edges: Vec<Vec<Edge>> = vec![Vec::new(); n];
    for q in 0..n {
        // Edges to little brothers: another edge of q reads at least the same
        // letters into a state that strictly simulates the target.
        let out = &b.edges[q];
        for (i, e) in out.iter().enumerate() {
            let little = out.iter().enumerate().any(|(j, f)| {
                j != i
                    && class[f.target] != class[e.target]
                    && sim[e.target][f.target]
                    && letters.within(q, i, j, &e.guard, &f.guard)
            });
            if !little {
                edges[class[q]].push(Edge {
                    guard: e.guard.clone(),
                    marks: e.marks.clone(),
                    target: class[e.target],
                });
            }
        }
    }
    for out in edges.iter_mut() {
        out.sort();
        out.dedup();
        drop_subsumed(out);
    }
    let reduced = Automaton {
        propositions: b.propositions.clone(),
        initial: class[b.initial],
        edges,
        acceptance_sets: 0,
        accepting_states: Some((0..n).map(|q| accepting[class[q]]).collect()),
    };
    trim(reduced)
}

/// Reduces a state-based Büchi automaton by direct simulation until a round
/// changes nothing (automata beyond [`MAX_STATES`] or [`MAX_WORK`] are left
/// as they are).
pub(crate) fn reduce(mut b: Automaton) -> Automaton {
    if b.accepting_states.is_none() {
        return b;
    }
    for _ in 0..4 {
        let n = b.state_count();
        let work = n
            .saturating_mul(n)
            .saturating_mul(b.edge_count().div_ceil(n.max(1)).pow(2));
        if n > MAX_STATES || work > MAX_WORK {
            break;
        }
        let next = reduce_once(&b);
        let same = next.state_count() == b.state_count() && next.edge_count() == b.edge_count();
        b = next;
        if same {
            break;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automaton::Marks;

    fn edge(guard: Cube, target: usize) -> Edge {
        Edge {
            guard,
            marks: Marks::new(),
            target,
        }
    }

    /// A state-based automaton over `a` from state 0, states 1 and 2 accepting.
    fn over_a(edges: Vec<Vec<Edge>>) -> Automaton {
        Automaton {
            propositions: vec!["a".into()],
            initial: 0,
            edges,
            acceptance_sets: 0,
            accepting_states: Some(vec![false, true, true]),
        }
    }

    #[test]
    fn states_that_simulate_each_other_are_merged() {
        // 0 -a-> 1, 0 -a-> 2; 1 and 2 both accept and loop on true: one state.
        let a = Cube::literal(0, true);
        let r = reduce(over_a(vec![
            vec![edge(a.clone(), 1), edge(a, 2)],
            vec![edge(Cube::top(), 1)],
            vec![edge(Cube::top(), 2)],
        ]));
        assert_eq!(r.state_count(), 2);
        assert_eq!(r.edge_count(), 2);
    }

    #[test]
    fn an_edge_to_a_little_brother_is_dropped() {
        // From 0, `a` leads to 1 (accepting, loops on a) and `true` to 2
        // (accepting, loops on true): 2 simulates 1, so the edge to 1 goes.
        let a = Cube::literal(0, true);
        let r = reduce(over_a(vec![
            vec![edge(a.clone(), 1), edge(Cube::top(), 2)],
            vec![edge(a, 1)],
            vec![edge(Cube::top(), 2)],
        ]));
        assert_eq!(r.state_count(), 2, "{r:?}");
    }
}
