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
