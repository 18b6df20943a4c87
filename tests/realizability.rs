//! `check` against the labelled benchmark instances, the structured worlds,
//! and a brute-force oracle on random lattice worlds.

mod common;
#[path = "common/oracle.rs"]
mod oracle;

use chainsynth::geometry::{BoxRegion, Shape};
use chainsynth::ltl::{surveillance, Formula};
use chainsynth::product::{decide, DecideOptions, Realizability, Refutation};
use chainsynth::spec::{self, Problem, Region};
use proptest::prelude::*;

fn reason_tag(r: &Refutation) -> String {
    match r {
        Refutation::StartOutsideWorkspace => "start-outside-Y".into(),
        Refutation::StartInObstacle { obstacle } => format!("start-in-obstacle:{obstacle}"),
        Refutation::GoalCovered { goal, .. } => format!("goal-covered:{goal}"),
        Refutation::GoalUnreachable { goal, .. } => format!("goal-unreachable:{goal}"),
        Refutation::GoalOutsideWorkspace { goal } => format!("goal-outside-Y:{goal}"),
        other => format!("{other:?}"),
    }
}

fn assert_labels(instances: Vec<common::Labelled>) {
    for case in instances {
        let (verdict, _) = decide(&case.problem, &DecideOptions::default());
        match (case.realizable, &verdict) {
            (true, Realizability::Realizable(_)) => {}
            (false, Realizability::Unrealizable(r)) => {
                assert_eq!(reason_tag(r), case.reason, "{}", case.name)
            }
            _ => panic!(
                "{}: labelled {} but got {verdict:?}",
                case.name, case.realizable
            ),
        }
    }
}

#[test]
fn labelled_instances_get_their_labels() {
    let instances = common::labelled(&common::BENCHMARK_SETS);
    assert_eq!(instances.len(), 112);
    assert_labels(instances);
}

#[test]
#[ignore = "needs the full data set: CHAINSYNTH_SHARED=DIR cargo test -- --ignored"]
fn labelled_instances_get_their_labels_on_shared_data() {
    let root = common::shared();
    let instances = common::labelled_in(&root, &common::BENCHMARK_SETS);
    assert_eq!(instances.len(), 328);
    assert_labels(instances);
}

#[test]
fn structured_worlds_get_their_answers() {
    let cases = common::world_cases();
    assert_eq!(cases.len(), 42);
    for (line, problem, realizable) in cases {
        let (verdict, _) = decide(&problem, &DecideOptions::default());
        match (realizable, &verdict) {
            (true, Realizability::Realizable(_)) | (false, Realizability::Unrealizable(_)) => {}
            _ => panic!("{line}: got {verdict:?}"),
        }
    }
}

const NAMES: [&str; 6] = ["a", "b", "c", "d", "e", "f"];

/// A world on the integer lattice 0..=4 per axis, so touching and zero-width boxes are common.
/// Per box: its lattice intervals and whether it is an obstacle.
type LatticeBoxes = Vec<(Vec<(u8, u8)>, bool)>;

fn world() -> impl Strategy<Value = (usize, LatticeBoxes, Vec<u8>)> {
    (1usize..=3).prop_flat_map(|d| {
        let interval = (0u8..=4, 0u8..=4).prop_map(|(a, b)| (a.min(b), a.max(b)));
        let one_box = (
            proptest::collection::vec(interval, d),
            proptest::bool::weighted(0.5),
        );
        (
            Just(d),
            proptest::collection::vec(one_box, 0..=6),
            // Start on lattice points and half-points (boundaries and interiors).
            proptest::collection::vec(0u8..=8, d),
        )
    })
}

fn build(
    d: usize,
    boxes: &[(Vec<(u8, u8)>, bool)],
    start: &[u8],
    formula: impl Fn(&[String], &[String]) -> Formula,
) -> Problem {
    let mut regions = Vec::new();
    let mut obstacles = Vec::new();
    for (k, (intervals, is_obstacle)) in boxes.iter().enumerate() {
        let b = BoxRegion::new(
            intervals.iter().map(|i| i.0 as f64).collect(),
            intervals.iter().map(|i| i.1 as f64).collect(),
        );
        let r = Region {
            name: NAMES[k].to_string(),
            shape: Shape::Box(b),
        };
        if *is_obstacle {
            obstacles.push(r);
        } else {
            regions.push(r);
        }
    }
    let goal_names: Vec<String> = regions.iter().map(|r: &Region| r.name.clone()).collect();
    let obstacle_names: Vec<String> = obstacles.iter().map(|r: &Region| r.name.clone()).collect();
    let mut init: Vec<f64> = start.iter().map(|&s| s as f64 / 2.0).collect();
    init.resize(2 * d, 0.0);
    Problem {
        dims: d,
        order: 2,
        input: Shape::Box(BoxRegion::new(vec![-1.0; d], vec![1.0; d])),
        period: Some(0.05),
        workspace: Shape::Box(BoxRegion::new(vec![0.0; d], vec![4.0; d])),
        formula: formula(&goal_names, &obstacle_names),
        timed: vec![],
        regions,
        obstacles,
        init,
    }
}

fn agree(problem: &Problem) -> Result<(), TestCaseError> {
    let expected = oracle::realizable(problem);
    let (verdict, _) = decide(problem, &DecideOptions::default());
    let got = match &verdict {
        Realizability::Realizable(_) => true,
        Realizability::Unrealizable(_) => false,
        Realizability::Unknown(why) => return Err(TestCaseError::fail(format!("UNKNOWN: {why}"))),
    };
    prop_assert_eq!(got, expected, "{}\n{:?}", spec::print(problem), verdict);
    let cert = chainsynth::certificate::Certificate::new(problem, &verdict);
    let check = chainsynth::verify::verify_certificate(problem, &cert);
    prop_assert_eq!(
        check,
        chainsynth::verify::CertificateCheck::Valid,
        "{}",
        spec::print(problem)
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2_500, .. ProptestConfig::default() })]

    /// The benchmark formula on random worlds agrees with the brute-force oracle.
    #[test]
    fn benchmark_formula_agrees_with_the_oracle((d, boxes, start) in world()) {
        agree(&build(d, &boxes, &start, surveillance))?;
    }

    /// Random formulas over the regions (and obstacles) agree with the oracle.
    #[test]
    fn random_formulas_agree_with_the_oracle(
        (d, boxes, start, f) in world().prop_flat_map(|(d, boxes, start)| {
            let names: Vec<String> = NAMES[..boxes.len().max(1)].iter().map(|s| s.to_string()).collect();
            (Just(d), Just(boxes), Just(start), common::formula_over(names, 12))
        })
    ) {
        let problem = build(d, &boxes, &start, |_, _| f.clone());
        let declared: Vec<String> = problem.names().map(str::to_string).collect();
        if f.atoms().iter().all(|a| declared.contains(a)) {
            agree(&problem)?;
        }
    }
}
