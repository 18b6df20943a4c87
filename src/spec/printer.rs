//! The canonical spec-file printer: `parse(print(p)) == p`.

use super::Problem;
use crate::geometry::{BoxRegion, Shape};

/// Prints a problem in canonical spec-file form.
///
/// Numbers are written with the shortest decimal that reads back as the same
/// double, equal consecutive factors of a box are folded into `^n`, and an
/// initial state at rest is written as its position only.
pub fn print(p: &Problem) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "system {{ dims {}  order {}  input {}",
        p.dims,
        p.order,
        shape(&p.input)
    ));
    if let Some(period) = p.period {
        out.push_str(&format!("  period {}", number(period)));
    }
    out.push_str(" }\n");
    out.push_str(&format!("workspace {}\n", shape(&p.workspace)));
    for r in &p.regions {
        out.push_str(&format!("region {} = {}\n", r.name, shape(&r.shape)));
    }
    for o in &p.obstacles {
        out.push_str(&format!("obstacle {} = {}\n", o.name, shape(&o.shape)));
    }
    let init = if p.starts_at_rest() {
        p.start()
    } else {
        &p.init[..]
    };
    out.push_str(&format!("init {}\n", vector(init)));
    out.push_str(&format!("spec {}\n", p.task()));
    out
}

/// Shortest round-trip decimal; `-0` keeps its sign.
pub(crate) fn number(x: f64) -> String {
    if x == 0.0 && x.is_sign_negative() {
        "-0".to_string()
    } else {
        format!("{x}")
    }
}

fn vector(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|&v| number(v)).collect();
    format!("[{}]", parts.join(", "))
}

fn shape(s: &Shape) -> String {
    match s {
        Shape::Box(b) => format!("box {}", box_factors(b)),
        Shape::Polytope(p) => {
            let rows: Vec<String> =
                p.h.iter()
                    .zip(&p.k)
                    .map(|(row, k)| format!("{} <= {}", vector(row), number(*k)))
                    .collect();
            format!("polytope {{ {} }}", rows.join("; "))
        }
    }
}

fn box_factors(b: &BoxRegion) -> String {
    let mut factors: Vec<String> = Vec::new();
    let mut j = 0;
    while j < b.dims() {
        let same = |k: usize| {
            b.lo[k].to_bits() == b.lo[j].to_bits() && b.hi[k].to_bits() == b.hi[j].to_bits()
        };
        let mut run = 1;
        while j + run < b.dims() && same(j + run) {
            run += 1;
        }
        let interval = format!("[{}, {}]", number(b.lo[j]), number(b.hi[j]));
        factors.push(if run > 1 {
            format!("{interval}^{run}")
        } else {
            interval
        });
        j += run;
    }
    factors.join(" x ")
}
