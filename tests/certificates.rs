//! Every decided answer's certificate passes the independent checker, and
//! tampered certificates do not.

mod common;

use chainsynth::certificate::Certificate;
use chainsynth::product::{decide, DecideOptions, Realizability, Refutation};
use chainsynth::spec::{self, Problem};
use chainsynth::verify::{verify_certificate, CertificateCheck};

fn instances() -> Vec<(String, Problem)> {
    let root = common::shared().join("instances");
    let mut out = Vec::new();
    for set in [
        "mc-small",
        "dense",
        "scale-dims",
        "scale-goals",
        "scale-obstacles",
    ] {
        let labels = std::fs::read_to_string(root.join(set).join("labels.csv")).unwrap();
        for line in labels.lines().skip(1) {
            let file = line.split(',').next().unwrap();
            let path = root.join(set).join(file);
            let p = spec::from_json(file, &std::fs::read_to_string(&path).unwrap()).unwrap();
            out.push((format!("{set}/{file}"), p));
        }
    }
    let worlds = root.join("worlds");
    for line in std::fs::read_to_string(worlds.join("cases.tsv"))
        .unwrap()
        .lines()
        .skip(1)
    {
        let cols: Vec<&str> = line.split('\t').collect();
        let w = spec::from_json(
            cols[0],
            &std::fs::read_to_string(worlds.join(cols[0])).unwrap(),
        )
        .unwrap();
        out.push((
            format!("worlds/{} {}", cols[0], cols[1]),
            w.with_formula(cols[1]).unwrap(),
        ));
    }
    out
}

#[test]
fn certificates_of_shared_instances_hold() {
    let (mut valid, mut unchecked) = (0, 0);
    for (name, p) in instances() {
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
    assert!(valid >= 300, "{valid} valid, {unchecked} unchecked");
}

#[test]
fn tampered_certificates_are_rejected() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/surveillance-2d.spec"
    ))
    .unwrap();
    let p = spec::parse("s", &src).unwrap();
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
    bad.verdict = "UNREALIZABLE".into();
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

    // A certificate for another formula.
    let other = p.with_formula("G F goal_0").unwrap();
    assert!(matches!(
        verify_certificate(&other, &good),
        CertificateCheck::Invalid(_)
    ));
}
