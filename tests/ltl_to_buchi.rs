//! The translation is checked against the lasso evaluator: an in-process
//! `ltlcross` on random formulas and words, the shared test vectors, and the
//! sizes the benchmark families must have.

mod common;

use std::collections::BTreeSet;

use chainsynth::automaton::{degeneralize, translate};
use chainsynth::ltl::{negation_normal_form, parse, simplify, Formula, Lasso, Letter};
use proptest::prelude::*;

const PROPS: [&str; 4] = ["a", "b", "c", "d"];

fn formula(max_nodes: u32) -> impl Strategy<Value = Formula> {
    common::formula_over(PROPS.iter().map(|p| p.to_string()).collect(), max_nodes)
}

fn letter() -> impl Strategy<Value = Letter> {
    proptest::collection::vec(any::<bool>(), PROPS.len()).prop_map(|bits| {
        bits.iter()
            .zip(PROPS)
            .filter(|(b, _)| **b)
            .map(|(_, p)| p.to_string())
            .collect::<BTreeSet<_>>()
    })
}

fn lasso() -> impl Strategy<Value = Lasso> {
    (
        proptest::collection::vec(letter(), 0..4),
        proptest::collection::vec(letter(), 1..4),
    )
        .prop_map(|(p, c)| Lasso::new(p, c))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, .. ProptestConfig::default() })]

    /// The TGBA and the Büchi automaton accept a word exactly when the formula holds on it.
    #[test]
    fn automata_agree_with_the_formula(f in formula(25), w in lasso()) {
        let expected = w.satisfies(&f);
        let tgba = translate(&f);
        prop_assert_eq!(common::automaton_accepts(&tgba, &w), expected, "TGBA of {}", f);
        let buchi = degeneralize(&tgba);
        prop_assert_eq!(common::automaton_accepts(&buchi, &w), expected, "Büchi of {}", f);
    }

    /// verify's own tableau, on the lasso word as a graph (a path into a
    /// cycle), agrees with the evaluator and the translator: the cross-check
    /// of the second construction that re-checks refutations.
    #[test]
    fn verifys_tableau_agrees_with_the_translator(f in formula(20), w in lasso()) {
        let letters: Vec<&Letter> = w.prefix.iter().chain(&w.cycle).collect();
        let n = letters.len();
        let loop_to = w.prefix.len();
        let found = chainsynth::verify::exists_accepting_run(
            &f,
            &PROPS,
            &|node, k| letters[node].contains(PROPS[k]),
            &|node| vec![if node + 1 < n { node + 1 } else { loop_to }],
            0,
            1_000_000,
        );
        if let Some(found) = found {
            prop_assert_eq!(found, w.satisfies(&f), "tableau on {}", f);
            prop_assert_eq!(found, common::automaton_accepts(&translate(&f), &w), "translator on {}", f);
        }
    }

    /// Every formula of the form `f | !f` (always true) gets the one-state
    /// automaton, and its Büchi automaton has one state too.
    #[test]
    fn always_true_formulas_get_one_state(f in formula(12)) {
        let valid = Formula::Or(vec![f.clone(), Formula::Not(Box::new(f))]);
        let a = translate(&valid);
        prop_assert_eq!(a.state_count(), 1, "{}", valid);
        prop_assert_eq!(degeneralize(&a).state_count(), 1, "{}", valid);
    }

    /// Negation normal form and simplification keep the meaning.
    #[test]
    fn normal_forms_keep_meaning(f in formula(25), w in lasso()) {
        let nnf = negation_normal_form(&f);
        prop_assert_eq!(w.satisfies(&nnf), w.satisfies(&f));
        prop_assert_eq!(w.satisfies(&simplify(&nnf)), w.satisfies(&f));
    }

    /// Printing then parsing gives back the same formula.
    #[test]
    fn print_parse_round_trip(f in formula(25)) {
        prop_assert_eq!(parse(&f.to_string()).unwrap(), f);
    }
}

fn parse_letters(text: &str) -> Vec<Letter> {
    text.split_whitespace()
        .map(|l| {
            l.trim_matches(|c| c == '{' || c == '}')
                .split(',')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect()
        })
        .collect()
}

#[test]
fn shared_lasso_vectors() {
    let text = std::fs::read_to_string(common::data().join("ltl/lasso-cases.tsv")).unwrap();
    let mut checked = 0;
    for line in text.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        let f = parse(cols[0]).unwrap_or_else(|e| panic!("{}: {}", cols[0], e.render_plain()));
        let w = Lasso::new(parse_letters(cols[1]), parse_letters(cols[2]));
        let expected = cols[3] == "true";
        assert_eq!(w.satisfies(&f), expected, "evaluator on {line}");
        let tgba = translate(&f);
        assert_eq!(
            common::automaton_accepts(&tgba, &w),
            expected,
            "TGBA on {line}"
        );
        assert_eq!(
            common::automaton_accepts(&degeneralize(&tgba), &w),
            expected,
            "Büchi on {line}"
        );
        checked += 1;
    }
    assert_eq!(checked, 600);
}

fn goals(k: usize, f: impl Fn(usize) -> String) -> Vec<String> {
    (1..=k).map(f).collect()
}

fn sequence(k: usize) -> String {
    let mut s = format!("F g{k}");
    for i in (1..k).rev() {
        s = format!("F (g{i} & {s})");
    }
    s
}

#[test]
fn family_sizes() {
    for k in [1, 5, 10, 40, 200] {
        let f = format!("G !o & {}", goals(k, |i| format!("G F g{i}")).join(" & "));
        let a = translate(&parse(&f).unwrap());
        assert_eq!(
            (a.state_count(), a.acceptance_sets),
            (1, k),
            "surveillance k={k}"
        );
        let b = degeneralize(&a);
        assert!(b.state_count() <= k + 1);
        // Each level keeps one self-loop and one edge onwards: an edge whose
        // guard implies another's to the same target is dropped.
        assert!(
            b.edge_count() <= 2 * (k + 1),
            "surveillance k={k}: {} edges",
            b.edge_count()
        );
    }
    for k in [1, 5, 20] {
        let a = translate(&parse(&sequence(k)).unwrap());
        assert_eq!(a.state_count(), k + 1, "sequence k={k}");
        assert_eq!(degeneralize(&a).state_count(), k + 1);
    }
    for k in [2, 5, 10] {
        let mut parts = goals(k - 1, |i| format!("(!g{} U g{i})", i + 1));
        parts.push(format!("F g{k}"));
        let a = degeneralize(&translate(&parse(&parts.join(" & ")).unwrap()));
        assert!(
            a.state_count() <= k + 1,
            "ordered k={k}: {}",
            a.state_count()
        );
    }
    for k in [1, 5, 10] {
        let mut inner = format!("F (g{k} & F G home)");
        for i in (1..k).rev() {
            inner = format!("F (g{i} & {inner})");
        }
        let a = degeneralize(&translate(&parse(&format!("G !o & {inner}")).unwrap()));
        assert!(
            a.state_count() <= k + 2,
            "return home k={k}: {}",
            a.state_count()
        );
    }
}

#[test]
fn dwyer_patterns_stay_small() {
    let text =
        std::fs::read_to_string(common::data().join("ltl/dac-patterns-no-next.txt")).unwrap();
    let mut total = 0;
    let mut count = 0;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let f = parse(line).unwrap();
        let b = degeneralize(&translate(&f));
        assert!(b.state_count() <= 16, "{line}: {} states", b.state_count());
        total += b.state_count();
        count += 1;
    }
    assert_eq!(count, 30);
    // ltl2ba averages 4.5 states on these patterns.
    assert!(
        total as f64 / count as f64 <= 4.5,
        "average {}",
        total as f64 / count as f64
    );
}
