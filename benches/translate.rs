//! Translation benchmark: sizes and times of the formula families the
//! benchmark and the LTL literature use. Prints a table; `cargo bench --bench translate`.

mod common;
use common::median_ms;

use std::hint::black_box;

use chainsynth::automaton::{degeneralize, translate};
use chainsynth::ltl::parse;

fn surveillance(k: usize) -> String {
    let goals: Vec<String> = (1..=k).map(|i| format!("G F g{i}")).collect();
    format!("G !o & {}", goals.join(" & "))
}

fn sequence(k: usize) -> String {
    let mut s = format!("F g{k}");
    for i in (1..k).rev() {
        s = format!("F (g{i} & {s})");
    }
    s
}

fn ordered(k: usize) -> String {
    let mut parts: Vec<String> = (1..k).map(|i| format!("(!g{} U g{i})", i + 1)).collect();
    parts.push(format!("F g{k}"));
    parts.join(" & ")
}

fn return_home(k: usize) -> String {
    let mut inner = format!("F (g{k} & F G home)");
    for i in (1..k).rev() {
        inner = format!("F (g{i} & {inner})");
    }
    format!("G !o & {inner}")
}

/// A family: its name, its formula for k, and the k to measure.
type Family = (&'static str, fn(usize) -> String, &'static [usize]);

fn main() {
    println!(
        "{:<14} {:>4} {:>7} {:>8} {:>6} {:>9} {:>9} {:>10}",
        "family", "k", "states", "edges", "sets", "ba-states", "ba-edges", "median-ms"
    );
    let families: [Family; 4] = [
        ("surveillance", surveillance, &[5, 10, 40, 200]),
        ("sequence", sequence, &[5, 10, 20]),
        ("ordered", ordered, &[5, 10, 20]),
        ("return-home", return_home, &[5, 10, 20]),
    ];
    for (name, make, ks) in families {
        for &k in ks {
            let f = parse(&make(k)).unwrap();
            let a = translate(&f);
            let b = degeneralize(&a);
            let ms = median_ms(0.2, || {
                black_box(translate(black_box(&f)));
            });
            println!(
                "{name:<14} {k:>4} {:>7} {:>8} {:>6} {:>9} {:>9} {ms:>10.3}",
                a.state_count(),
                a.edge_count(),
                a.acceptance_sets,
                b.state_count(),
                b.edge_count()
            );
        }
    }
    let dac = std::fs::read_to_string(common::data_root().join("ltl/dac-patterns-no-next.txt"))
        .unwrap_or_default();
    let (mut states, mut count, mut total_ms) = (0, 0, 0.0);
    for line in dac.lines().filter(|l| !l.trim().is_empty()) {
        let f = parse(line).unwrap();
        states += degeneralize(&translate(&f)).state_count();
        total_ms += median_ms(0.2, || {
            black_box(degeneralize(&translate(black_box(&f))));
        });
        count += 1;
    }
    if count > 0 {
        println!("dac patterns: {count} formulas, {:.2} Büchi states on average, {:.3} ms each on average", states as f64 / count as f64, total_ms / count as f64);
    }
    let mut src = String::from("system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\nworkspace box [-10, 10]^2\ninit [0, 0]\n");
    let mut k = 0;
    while src.len() < 1_000_000 {
        src.push_str(&format!(
            "region goal_{k} = box [{}, {}] x [-1.5, 2.25]\n",
            k % 9,
            k % 9 + 1
        ));
        k += 1;
    }
    let goals: Vec<String> = (0..k).map(|i| format!("G F goal_{i}")).collect();
    src.push_str(&format!("spec {}\n", goals.join(" & ")));
    let ms = median_ms(0.2, || {
        black_box(chainsynth::spec::parse("big.spec", black_box(&src)).unwrap());
    });
    println!(
        "parse a {:.2} MB spec file ({k} regions): {ms:.2} ms median",
        src.len() as f64 / 1e6
    );
}
