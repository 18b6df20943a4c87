//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use chainsynth::automaton::Automaton;
use chainsynth::ltl::{Lasso, Letter};

/// The shared folder beside the project (`../shared`).
pub fn shared() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared")
}

/// The letters of a lasso as valuations over the automaton's propositions.
pub fn valuations(a: &Automaton, letters: &[Letter]) -> Vec<Vec<bool>> {
    letters
        .iter()
        .map(|l| a.propositions.iter().map(|p| l.contains(p)).collect())
        .collect()
}

/// Whether the automaton accepts the lasso word.
pub fn automaton_accepts(a: &Automaton, w: &Lasso) -> bool {
    a.accepts(&valuations(a, &w.prefix), &valuations(a, &w.cycle))
}

use chainsynth::ltl::Formula;
use proptest::prelude::*;

/// Random formulas over `names` with every operator (no X), at most `nodes` nodes.
pub fn formula_over(names: Vec<String>, nodes: u32) -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        1 => Just(Formula::True),
        1 => Just(Formula::False),
        8 => proptest::sample::select(names).prop_map(Formula::Atom),
    ];
    leaf.prop_recursive(6, nodes, 2, |inner| {
        let b = |x: Formula| Box::new(x);
        let pair = || (inner.clone(), inner.clone());
        prop_oneof![
            inner.clone().prop_map(|a| Formula::Not(Box::new(a))),
            inner.clone().prop_map(|a| Formula::Globally(Box::new(a))),
            inner.clone().prop_map(|a| Formula::Finally(Box::new(a))),
            pair().prop_map(|(x, y)| Formula::And(vec![x, y])),
            pair().prop_map(|(x, y)| Formula::Or(vec![x, y])),
            pair().prop_map(move |(x, y)| Formula::Implies(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::Equiv(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::Xor(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::Until(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::Release(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::WeakUntil(b(x), b(y))),
            pair().prop_map(move |(x, y)| Formula::StrongRelease(b(x), b(y))),
        ]
    })
}
