//! Degeneralization: TGBA to state-based Büchi automaton.

use std::collections::HashMap;

use super::translate::trim;
use super::{drop_subsumed, Automaton, Edge, Marks};
use crate::scc::tarjan;

/// Converts a TGBA with k acceptance sets into an equivalent state-based Büchi
/// automaton with at most k + 1 copies of each state, reduced by direct
/// simulation.
///
/// A copy `(q, i)` records that the sets `0..i` have been seen since the last
/// accepting copy; an edge advances `i` past every consecutive set it carries,
/// and the copy with `i = k` is accepting. Levels are kept only inside strongly
/// connected components that can accept; elsewhere every state has one copy.
///
/// # Complexity
/// O((k + 1) · |edges|).
///
/// # References
/// P. Gastin, D. Oddoux, "Fast LTL to Büchi automata translation", CAV 2001
/// (the counter construction); SCC-aware level resets as in Spot's `degeneralize`.
pub fn degeneralize(a: &Automaton) -> Automaton {
    if a.accepting_states.is_some() {
        return a.clone();
    }
    let k = a.acceptance_sets;
    let n = a.state_count();
    let components = tarjan(&a.graph(), 0..n);
    let mut covered = vec![Marks::new(); components.count];
    let mut has_cycle = vec![false; components.count];
    for (q, out) in a.edges.iter().enumerate() {
        for e in out {
            let c = components.of[q];
            if c == components.of[e.target] {
                covered[c].union_with(&e.marks);
                has_cycle[c] = true;
            }
        }
    }
    let can_accept: Vec<bool> = (0..components.count)
        .map(|c| has_cycle[c] && (0..k).all(|s| covered[c].contains(s)))
        .collect();
    let advance = |mut level: usize, marks: &Marks| {
        while level < k && marks.contains(level) {
            level += 1;
        }
        level
    };

    let mut ids: HashMap<(usize, usize), usize> = HashMap::new();
    let mut copies: Vec<(usize, usize)> = vec![(a.initial, 0)];
    ids.insert((a.initial, 0), 0);
    let mut edges: Vec<Vec<Edge>> = Vec::new();
    let mut i = 0;
    while i < copies.len() {
        let (q, level) = copies[i];
        let mut out = Vec::new();
        for e in &a.edges[q] {
            let target_component = components.of[e.target];
            let next_level = if !can_accept[target_component] {
                0
            } else if target_component != components.of[q] {
                advance(0, &e.marks)
            } else {
                advance(if level == k { 0 } else { level }, &e.marks)
            };
            let key = (e.target, next_level);
            let target = *ids.entry(key).or_insert_with(|| {
                copies.push(key);
                copies.len() - 1
            });
            out.push(Edge {
                guard: e.guard.clone(),
                marks: Marks::new(),
                target,
            });
        }
        drop_subsumed(&mut out);
        edges.push(out);
        i += 1;
    }
    let accepting: Vec<bool> = copies
        .iter()
        .map(|&(q, level)| level == k && can_accept[components.of[q]])
        .collect();
    let b = Automaton {
        propositions: a.propositions.clone(),
        initial: 0,
        edges,
        acceptance_sets: 0,
        accepting_states: Some(accepting),
    };
    super::simulation::reduce(trim(b))
}

#[cfg(test)]
mod tests {
    use super::super::translate;
    use super::*;
    use crate::ltl::parse;

    fn buchi_states(s: &str) -> usize {
        degeneralize(&translate(&parse(s).unwrap())).state_count()
    }

    #[test]
    fn surveillance_needs_k_plus_one_states() {
        assert_eq!(buchi_states("G !o & G F a & G F b & G F c"), 4);
    }

    #[test]
    fn sequence_keeps_k_plus_one_states() {
        assert_eq!(buchi_states("F (a & F (b & F c))"), 4);
    }

    #[test]
    fn safety_is_all_accepting() {
        let b = degeneralize(&translate(&parse("G a").unwrap()));
        assert_eq!(b.accepting_states, Some(vec![true]));
    }
}
