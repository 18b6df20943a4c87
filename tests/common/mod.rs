//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use chainsynth::automaton::Automaton;
use chainsynth::ltl::{Lasso, Letter};

/// A spec shipped in `specs/`, parsed.
pub fn shipped_spec(name: &str) -> chainsynth::spec::Problem {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("specs")
        .join(name);
    let src = std::fs::read_to_string(&path).unwrap();
    chainsynth::spec::parse(name, &src).unwrap()
}

/// The test data vendored into the repository (`tests/data`): a labelled
/// subset of the benchmark instances, the box worlds and the LTL vectors.
pub fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// Why the tests on the full data set are ignored by default.
pub const SHARED_DATA: &str =
    "needs the full data set: CHAINSYNTH_SHARED=DIR cargo test -- --ignored";

/// The full data set named by `$CHAINSYNTH_SHARED` (a folder holding
/// `instances/` and `ltl/`), for the tests marked `#[ignore = SHARED_DATA]`.
/// A clone of the repository has only the subset in `tests/data`.
pub fn shared() -> PathBuf {
    let dir = std::env::var_os("CHAINSYNTH_SHARED")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .expect(SHARED_DATA);
    assert!(
        dir.join("instances").is_dir(),
        "$CHAINSYNTH_SHARED={} holds no instances/",
        dir.display()
    );
    dir
}

/// The letters of a lasso as valuations over the automaton's propositions.
pub fn valuations(a: &Automaton, letters: &[Letter]) -> Vec<Vec<bool>> {
    letters
        .iter()
        .map(|l| a.propositions.iter().map(|p| l.contains(p)).collect())
        .collect()
}

/// Whether the automaton accepts the lasso word, decided here apart from
/// the library: on the product of its states with the word's positions, the
/// Emerson-Lei fixpoint keeps the reachable nodes from which, for every
/// acceptance set, an edge of the set can be reached and left inside the kept
/// nodes. A state-based automaton marks the edges leaving accepting states.
pub fn automaton_accepts(a: &Automaton, w: &Lasso) -> bool {
    let prefix = valuations(a, &w.prefix);
    let cycle = valuations(a, &w.cycle);
    let letters: Vec<&Vec<bool>> = prefix.iter().chain(&cycle).collect();
    let n = letters.len();
    let after = |i: usize| if i + 1 < n { i + 1 } else { prefix.len() };
    let total = a.state_count() * n;
    let sets = if a.accepting_states.is_some() {
        1
    } else {
        a.acceptance_sets
    };
    let mut edges: Vec<(usize, usize, Vec<bool>)> = Vec::new();
    for q in 0..a.state_count() {
        for (i, letter) in letters.iter().enumerate() {
            for e in &a.edges[q] {
                if e.guard.eval(|p| letter[p as usize]) {
                    let marks = (0..sets)
                        .map(|s| match &a.accepting_states {
                            Some(accepting) => accepting[q],
                            None => e.marks.contains(s),
                        })
                        .collect();
                    edges.push((q * n + i, e.target * n + after(i), marks));
                }
            }
        }
    }
    let mut kept = vec![false; total];
    kept[a.initial * n] = true;
    let mut grew = true;
    while grew {
        grew = false;
        for (v, w, _) in &edges {
            if kept[*v] && !kept[*w] {
                kept[*w] = true;
                grew = true;
            }
        }
    }
    loop {
        let mut next = kept.clone();
        for s in 0..sets.max(1) {
            let mut good = vec![false; total];
            let mut grew = true;
            while grew {
                grew = false;
                for (v, w, marks) in &edges {
                    let inside = kept[*v] && kept[*w];
                    if inside && !good[*v] && (sets == 0 || marks[s] || good[*w]) {
                        good[*v] = true;
                        grew = true;
                    }
                }
            }
            for (k, g) in next.iter_mut().zip(&good) {
                *k &= *g;
            }
        }
        if next == kept {
            return kept.iter().any(|&b| b);
        }
        kept = next;
    }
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

/// A labelled benchmark instance: its name, problem, label and reason.
pub struct Labelled {
    /// `set/file`.
    pub name: String,
    /// The instance.
    pub problem: chainsynth::spec::Problem,
    /// Whether it is realizable.
    pub realizable: bool,
    /// The label's reason column (`ok`, `start-in-obstacle:obstacle_2`, ...).
    pub reason: String,
}

/// The vendored instances of the given sets, with their labels.
pub fn labelled(sets: &[&str]) -> Vec<Labelled> {
    labelled_in(&data(), sets)
}

/// The instances of the given sets under `root/instances`, with their labels.
pub fn labelled_in(root: &Path, sets: &[&str]) -> Vec<Labelled> {
    let root = root.join("instances");
    let mut out = Vec::new();
    for set in sets {
        let labels = std::fs::read_to_string(root.join(set).join("labels.csv")).unwrap();
        for line in labels.lines().skip(1) {
            let cols: Vec<&str> = line.split(',').collect();
            let path = root.join(set).join(cols[0]);
            let src = std::fs::read_to_string(&path).unwrap();
            let problem = chainsynth::spec::from_json(cols[0], &src)
                .unwrap_or_else(|e| panic!("{}", e.render_plain()));
            out.push(Labelled {
                name: format!("{set}/{}", cols[0]),
                problem,
                realizable: cols[1] == "true",
                reason: cols[2].to_string(),
            });
        }
    }
    out
}

/// The world cases of tests/data/instances/worlds: the line, the world with
/// that line's formula, and whether it is realizable.
pub fn world_cases() -> Vec<(String, chainsynth::spec::Problem, bool)> {
    let root = data().join("instances/worlds");
    let cases = std::fs::read_to_string(root.join("cases.tsv")).unwrap();
    cases
        .lines()
        .skip(1)
        .map(|line| {
            let cols: Vec<&str> = line.split('\t').collect();
            let world = chainsynth::spec::from_json(
                cols[0],
                &std::fs::read_to_string(root.join(cols[0])).unwrap(),
            )
            .unwrap();
            let problem = world
                .with_formula(cols[1])
                .unwrap_or_else(|e| panic!("{}", e.render_plain()));
            (line.to_string(), problem, cols[2] == "true")
        })
        .collect()
}

/// The labelled benchmark sets (vendored subsets, and the full sets of the shared data).
pub const BENCHMARK_SETS: [&str; 6] = [
    "mc-small",
    "dense",
    "scale-dims",
    "scale-order",
    "scale-goals",
    "scale-obstacles",
];

/// `header` followed by box regions `prefix0, prefix1, ...` until the text is
/// at least `min_len` bytes; returns the text and the number of regions.
pub fn many_regions(header: &str, prefix: &str, min_len: usize) -> (String, usize) {
    let mut src = String::from(header);
    let mut k = 0;
    while src.len() < min_len {
        src.push_str(&format!(
            "region {prefix}{k} = box [{}, {}] x [-1.5, 2.25]\n",
            k % 9,
            k % 9 + 1
        ));
        k += 1;
    }
    (src, k)
}

/// Runs the `chainsynth` binary from the project folder.
pub fn chainsynth(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_chainsynth"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// The certificate of an answer, written as JSON and read back, checked by verify.
pub fn checked_after_round_trip(
    p: &chainsynth::spec::Problem,
    verdict: &chainsynth::product::Realizability,
) -> chainsynth::verify::CertificateCheck {
    let cert = chainsynth::certificate::Certificate::new(p, verdict);
    let text = serde_json::to_string(&cert).expect("serialises");
    let back = serde_json::from_str(&text).expect("reads back");
    chainsynth::verify::verify_certificate(p, &back)
}

/// What is wrong with the run synthesized for `p` (deciding with at most
/// `max_cells` cells): a failure, a violation or a formula that does not
/// hold on it; `None` for a verified run.
pub fn run_fault(p: &chainsynth::spec::Problem, max_cells: usize) -> Option<String> {
    let mut options = chainsynth::synth::SynthOptions::default();
    options.decide.max_cells = max_cells;
    let run = chainsynth::synth::synthesize(p, &options);
    if let Some(failure) = &run.failure {
        return Some(format!("{failure:?}"));
    }
    let Some(check) = &run.check else {
        return Some("the run was not simulated".into());
    };
    (!(check.passed() && check.formula_holds == Some(true))).then(|| {
        format!(
            "violations {:?}, formula holds {:?}",
            check.violations, check.formula_holds
        )
    })
}
