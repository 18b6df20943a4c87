//! Every decided answer's certificate passes the independent checker, and
//! tampered certificates do not.

mod common;

use chainsynth::certificate::Certificate;
use chainsynth::product::{decide, DecideOptions, Realizability, Refutation, Verdict};
use chainsynth::spec::Problem;
use chainsynth::verify::{verify_certificate, CertificateCheck};

const SETS: [&str; 5] = [
    "mc-small",
    "dense",
    "scale-dims",
    "scale-goals",
    "scale-obstacles",
];

fn instances(labelled: Vec<common::Labelled>) -> Vec<(String, Problem)> {
    let mut out: Vec<(String, Problem)> =
        labelled.into_iter().map(|c| (c.name, c.problem)).collect();
    out.extend(
        common::world_cases()
            .into_iter()
            .map(|(line, p, _)| (line, p)),
    );
    out
}

#[test]
fn certificates_of_labelled_instances_hold() {
    let valid = assert_certificates_hold(instances(common::labelled(&SETS)));
    assert!(valid >= 100, "{valid} valid");
}

#[test]
#[ignore = "needs the full data set: CHAINSYNTH_SHARED=DIR cargo test -- --ignored"]
fn certificates_of_labelled_instances_hold_on_shared_data() {
    let root = common::shared();
    let valid = assert_certificates_hold(instances(common::labelled_in(&root, &SETS)));
    assert!(valid >= 300, "{valid} valid");
}

/// Checks every certificate; returns how many were valid (the rest were too
/// large to re-check).
fn assert_certificates_hold(cases: Vec<(String, Problem)>) -> usize {
    let (mut valid, mut unchecked) = (0, 0);
    for (name, p) in cases {
        let (verdict, _) = decide(&p, &DecideOptions::default());
        let cert = Certificate::new(&p, &verdict);
        match verify_certificate(&p, &cert) {
            CertificateCheck::Valid => valid += 1,
            CertificateCheck::Unchecked(why) => {
                assert!(why.contains("too large"), "{name}: {why}");
                unchecked += 1;
            }
            CertificateCheck::Invalid(why) => panic!("{name}: {why}"),
        }
    }
    assert!(valid > 0, "{valid} valid, {unchecked} unchecked");
    valid
}

#[test]
fn tampered_certificates_are_rejected() {
    let p = common::shipped_spec("surveillance-2d.spec");
    let (verdict, _) = decide(&p, &DecideOptions::default());
    let Realizability::Realizable(w) = &verdict else {
        panic!("realizable")
    };
    let good = Certificate::new(&p, &verdict);
    assert_eq!(verify_certificate(&p, &good), CertificateCheck::Valid);

    // A witness cell moved into the wall.
    let mut bad = good.clone();
    let witness = bad.witness.as_mut().unwrap();
    let k = witness.prefix.len() / 2;
    witness.prefix[k].lo = vec![1.5, 0.0];
    witness.prefix[k].hi = vec![1.5, 0.0];
    assert!(matches!(
        verify_certificate(&p, &bad),
        CertificateCheck::Invalid(_)
    ));

    // A cycle that skips its visits.
    let mut bad = good.clone();
    bad.witness.as_mut().unwrap().cycle = vec![w.prefix[0].clone()];
    assert!(matches!(
        verify_certificate(&p, &bad),
        CertificateCheck::Invalid(_)
    ));

    // A false refutation.
    let mut bad = good.clone();
    bad.verdict = Verdict::Unrealizable;
    bad.witness = None;
    bad.refutation = Some(Refutation::StartInObstacle {
        obstacle: "wall".into(),
    });
    assert!(matches!(
        verify_certificate(&p, &bad),
        CertificateCheck::Invalid(_)
    ));
    bad.refutation = Some(Refutation::GoalCovered {
        goal: "goal_0".into(),
        obstacles: vec!["wall".into()],
    });
    assert!(matches!(
        verify_certificate(&p, &bad),
        CertificateCheck::Invalid(_)
    ));

    // A certificate of a version this verifier does not know.
    let mut bad = good.clone();
    bad.version = 99;
    assert!(matches!(
        verify_certificate(&p, &bad),
        CertificateCheck::Invalid(why) if why.contains("version 99") || why.contains("version is 99")
    ));

    // A certificate for another formula.
    let other = p.with_formula("G F goal_0").unwrap();
    assert!(matches!(
        verify_certificate(&other, &good),
        CertificateCheck::Invalid(_)
    ));
}
