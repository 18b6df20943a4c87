//! Worlds of polytopes in space, decided on the adaptive refinement: the
//! answers agree with the exact box decomposition on box worlds written as
//! polytopes with redundant slanted rows, their certificates hold after a
//! JSON round trip, realizable answers give verified runs, and tampered
//! witnesses and refutations are INVALID. (Prisms of polygon worlds are
//! compared with the plane's exact answer in `tests/polygons.rs`.)

use chainsynth::certificate::{Certificate, Refutation, Verdict};
use chainsynth::geometry::{Polytope, Shape};
use chainsynth::product::{decide, decide_by_refinement, DecideOptions, Realizability};
use chainsynth::spec::{self, Problem};
use chainsynth::synth::{synthesize, SynthOptions};
use chainsynth::verify::{verify_certificate, CertificateCheck};
use proptest::prelude::*;

mod common;
use common::{checked_after_round_trip, run_fault};

fn read(path: &str) -> Problem {
    let text = std::fs::read_to_string(path).expect("the spec exists");
    spec::parse(path, &text).unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

/// The spec at `path` and its certificate, which must prove `expected`
/// and verify.
fn proven(path: &str, expected: Verdict) -> (Problem, Certificate) {
    let p = read(path);
    let (verdict, _) = decide(&p, &DecideOptions::default());
    let cert = Certificate::new(&p, &verdict);
    assert_eq!(cert.verdict, expected);
    assert_eq!(verify_certificate(&p, &cert), CertificateCheck::Valid);
    (p, cert)
}

#[test]
fn a_ramp_in_space_has_a_verified_polyline_and_a_verified_run() {
    let (p, _) = proven("specs/polytope-3d.spec", Verdict::Realizable);
    assert_eq!(run_fault(&p, DecideOptions::default().max_cells), None);
}

#[test]
fn a_tampered_polyline_is_invalid() {
    let (p, cert) = proven("specs/polytope-3d.spec", Verdict::Realizable);
    let tampered = |change: &dyn Fn(&mut chainsynth::certificate::PolylineLasso)| {
        let mut c = cert.clone();
        change(
            c.witness
                .as_mut()
                .and_then(|w| w.polyline.as_mut())
                .expect("a polyline witness"),
        );
        let check = verify_certificate(&p, &c);
        assert!(matches!(check, CertificateCheck::Invalid(_)), "{check:?}");
    };
    // A point inside the ramp (x, y, z >= 0, x + y + z <= 4).
    tampered(&|l| l.cycle[0] = vec![1.0, 1.0, 1.0]);
    // A segment across the ramp between two free points.
    tampered(&|l| {
        l.prefix
            .extend([vec![3.0, -0.5, 0.5], vec![-0.5, 3.0, 0.5]])
    });
    // Begun elsewhere.
    tampered(&|l| l.prefix[0] = vec![-5.0, -5.0, -4.0]);
    // A cycle that never reaches the goal.
    tampered(&|l| l.cycle = vec![vec![-5.0, -5.0, -5.0]]);
}

#[test]
fn a_slanted_wall_in_space_is_refuted_by_a_cover_and_a_tampered_cover_is_invalid() {
    let (p, cert) = proven("specs/slanted-wall-3d.spec", Verdict::Unrealizable);
    let Some(Refutation::Cover { leaves, tree }) = cert.refutation.clone() else {
        panic!("a cover refutation: {:?}", cert.refutation.map(|_| ()));
    };
    let with = |leaves: usize, tree: Vec<_>| Certificate {
        refutation: Some(Refutation::Cover { leaves, tree }),
        ..cert.clone()
    };
    let invalid = |c: &Certificate| {
        assert!(matches!(
            verify_certificate(&p, c),
            CertificateCheck::Invalid(_)
        ))
    };
    // Cut short, or with a leaf count that is not the tree's.
    invalid(&with(leaves, tree[..tree.len() / 2].to_vec()));
    invalid(&with(leaves + 1, tree.clone()));
    // The same cover for a goal on the start's side proves nothing.
    let mut near = p.clone();
    near.regions[0].shape = Shape::Box(chainsynth::geometry::BoxRegion::new(
        vec![-8.0; 3],
        vec![-6.0; 3],
    ));
    assert!(matches!(
        verify_certificate(&near, &with(leaves, tree.clone())),
        CertificateCheck::Invalid(_)
    ));
    // The coarse tree (Y alone) admits a run through the wall.
    invalid(&with(
        1,
        vec![chainsynth::abstraction::refine::TreeStep::Leaf],
    ));
}

#[test]
fn wall_pieces_touching_exactly_in_space_block_and_a_gap_breaks_their_cover() {
    let (p, cert) = proven("specs/seam-wall-3d.spec", Verdict::Unrealizable);
    // The second piece moved off the seam by one part in 10^9: the pieces
    // no longer cover it together, and the same boxes let a run through.
    let mut gap = p.clone();
    let Shape::Polytope(piece) = &mut gap.obstacles[1].shape else {
        panic!("a polytope");
    };
    piece.k[2] -= 1e-9;
    assert!(matches!(
        verify_certificate(&gap, &cert),
        CertificateCheck::Invalid(_)
    ));
}

/// A box as a polytope with a redundant slanted row (it cuts nothing), so
/// that the world is not read as boxes.
fn slanted(lo: [f64; 3], hi: [f64; 3]) -> Shape {
    let mut h = Vec::new();
    let mut k = Vec::new();
    for j in 0..3 {
        let mut e = vec![0.0; 3];
        e[j] = 1.0;
        h.push(e.clone());
        k.push(hi[j]);
        e[j] = -1.0;
        h.push(e);
        k.push(-lo[j]);
    }
    h.push(vec![1.0, 1.0, 1.0]);
    k.push(hi.iter().sum::<f64>() + 0.5);
    Shape::Polytope(Polytope { h, k })
}

fn corner_box() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    prop::array::uniform3((-10.0..10.0f64, -10.0..10.0f64)).prop_map(|axes| {
        let lo = axes.map(|(a, b)| a.min(b));
        let hi = axes.map(|(a, b)| a.max(b));
        (lo, hi)
    })
}

const FORMULAS: [&str; 4] = [
    "G F a & G F b",
    "F a & G !b",
    "!a U b",
    "G (a -> F b) & F a",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("REFINE_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(12), ..ProptestConfig::default() })]

    /// Box worlds written with slanted rows go to the refinement; the box
    /// decomposition of the same boxes is the oracle.
    #[test]
    fn the_refinement_agrees_with_the_box_decomposition_in_space(
        goals in prop::collection::vec(corner_box(), 2),
        obstacles in prop::collection::vec(corner_box(), 0..4),
        start in prop::array::uniform3(-10.0..10.0f64),
        formula in 0..FORMULAS.len(),
    ) {
        let mut text = String::from("system { dims 3  order 1  input box [-1, 1]^3 }\nworkspace box [-10, 10]^3\n");
        let boxed = |(lo, hi): &([f64; 3], [f64; 3])| format!("box [{}, {}] x [{}, {}] x [{}, {}]", lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
        for (name, g) in ["a", "b"].iter().zip(&goals) {
            text.push_str(&format!("region {name} = {}\n", boxed(g)));
        }
        for (k, o) in obstacles.iter().enumerate() {
            text.push_str(&format!("obstacle o{k} = {}\n", boxed(o)));
        }
        text.push_str(&format!("init [{}, {}, {}]\nspec {}\n", start[0], start[1], start[2], FORMULAS[formula]));
        let boxes = spec::parse("boxes.spec", &text).expect("parses");
        let mut polytopes = boxes.clone();
        for (r, (lo, hi)) in polytopes.regions.iter_mut().zip(&goals) {
            r.shape = slanted(*lo, *hi);
        }
        for (o, (lo, hi)) in polytopes.obstacles.iter_mut().zip(&obstacles) {
            o.shape = slanted(*lo, *hi);
        }
        let (oracle, _) = decide(&boxes, &DecideOptions::default());
        let options = DecideOptions { max_cells: 20_000, ..DecideOptions::default() };
        let (verdict, _) = decide_by_refinement(&polytopes, &options);
        if !matches!(verdict, Realizability::Unknown(_)) {
            prop_assert_eq!(verdict.verdict(), oracle.verdict(), "{}", text);
            prop_assert_eq!(checked_after_round_trip(&polytopes, &verdict), CertificateCheck::Valid, "{}", text);
        }
        if matches!(verdict, Realizability::Realizable(_)) {
            let fault = run_fault(&polytopes, 20_000);
            prop_assert!(fault.is_none(), "{:?}\n{}", fault, text);
        }
    }
}

/// Generated worlds in space (`gen --shapes polygons` in 3-D): every
/// realizable answer's run verifies. Trial 0 of seed 0 once failed: a
/// shortcut grazed goal_0 and the run missed it.
#[test]
fn generated_polyhedra_worlds_in_space_give_verified_runs() {
    let conf = chainsynth::trials::TrialConf::from_json(
        "conf.json",
        r#"{"output_dim_bounds": [3, 3], "number_integrators_bounds": [1, 2], "number_goals_bounds": [1, 4],
            "number_obstacles_bounds": [2, 6], "period_bounds": [0.05, 0.05], "Y": [10], "U": [1],
            "duration_bounds": [30, 60], "number_trials": 6, "shapes": "polygons"}"#,
    )
    .expect("a valid configuration");
    let mut realizable = 0;
    for index in 0..6 {
        let p = chainsynth::trials::generate(&conf, 0, index);
        let run = synthesize(&p, &SynthOptions::default());
        if matches!(run.verdict, Realizability::Realizable(_)) {
            realizable += 1;
            assert!(run.failure.is_none(), "trial {index}: {:?}", run.failure);
        }
    }
    assert!(realizable >= 3, "only {realizable} of 6 realizable");
}
