//! Worlds of convex polytopes with a box workspace, in any dimension,
//! checked in exact rational arithmetic with verify's own code: polyline
//! witnesses segment by segment, and cover refutations by rebuilding the
//! boxes, classifying each against every obstacle and region, and deciding
//! the formula with verify's tableau on the graph of the boxes that no
//! obstacle covers, alone or with another sharing a hyperplane with it
//! (each box read with every label its classification allows).

use std::collections::BTreeSet;

use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

use super::certificate::CertificateCheck;
use crate::abstraction::refine::TreeStep;
use crate::certificate::PolylineLasso;
use crate::geometry::{BoxRegion, Polytope, Shape};
use crate::ltl::{Lasso, Letter};
use crate::spec::Problem;

type R = BigRational;

/// Most steps of a cover tree read.
pub const MAX_TREE_STEPS: usize = 1 << 22;

/// Most graph nodes (boxes times labels) the re-decision builds.
const MAX_NODES: usize = 400_000;

/// Rows `a . y <= c`, exactly.
struct Rows(Vec<(Vec<R>, R)>);

fn exact(v: f64) -> Option<R> {
    R::from_float(v)
}

impl Rows {
    fn of(p: &Polytope) -> Option<Rows> {
        p.h.iter()
            .zip(&p.k)
            .map(|(row, &k)| {
                Some((
                    row.iter().map(|&a| exact(a)).collect::<Option<Vec<R>>>()?,
                    exact(k)?,
                ))
            })
            .collect::<Option<Vec<_>>>()
            .map(Rows)
    }

    fn holds(&self, y: &[R]) -> bool {
        self.0.iter().all(|(a, c)| {
            let value: R = a.iter().zip(y).map(|(x, v)| x * v).sum();
            value <= *c
        })
    }

    /// The parameters `t` in [0, 1] where `p + t (q - p)` holds, as a closed
    /// interval, or `None` when the segment misses the polytope.
    fn along(&self, p: &[R], q: &[R]) -> Option<(R, R)> {
        let (mut lo, mut hi) = (R::zero(), R::one());
        for (a, c) in &self.0 {
            let base: R = a.iter().zip(p).map(|(x, v)| x * v).sum::<R>() - c;
            let rate: R = a
                .iter()
                .zip(p.iter().zip(q))
                .map(|(x, (u, v))| x * (v - u))
                .sum();
            if rate.is_zero() {
                if base.is_positive() {
                    return None;
                }
            } else if rate.is_positive() {
                hi = hi.min(-base / rate);
            } else {
                lo = lo.max(-base / rate);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Whether every row but `skip` holds on the whole closed box.
    fn holds_on_box_but(&self, lo: &[R], hi: &[R], skip: usize) -> bool {
        self.0
            .iter()
            .enumerate()
            .all(|(r, (a, c))| r == skip || extremes(a, lo, hi).1 <= *c)
    }

    /// How the closed box lies against the polytope: 1 inside, -1 outside
    /// (one row exceeds its bound everywhere on the box), 0 unknown.
    fn against(&self, lo: &[R], hi: &[R]) -> i8 {
        let mut inside = true;
        for (a, c) in &self.0 {
            let (least, most) = extremes(a, lo, hi);
            if least > *c {
                return -1;
            }
            inside &= most <= *c;
        }
        i8::from(inside)
    }
}

/// The smallest and the largest value of `a . y` over the closed box.
fn extremes(a: &[R], lo: &[R], hi: &[R]) -> (R, R) {
    let (mut least, mut most) = (R::zero(), R::zero());
    for (j, x) in a.iter().enumerate() {
        let (small, large) = if x.is_negative() {
            (&hi[j], &lo[j])
        } else {
            (&lo[j], &hi[j])
        };
        least += x * small;
        most += x * large;
    }
    (least, most)
}

fn point(y: &[f64], d: usize) -> Option<Vec<R>> {
    if y.len() != d {
        return None;
    }
    y.iter().map(|&v| exact(v)).collect()
}

/// The formula's regions, with their rows.
fn named_regions(problem: &Problem) -> Option<Vec<(String, Rows)>> {
    problem
        .formula_regions()
        .map(|r| Some((r.name.clone(), Rows::of(&r.shape.to_polytope())?)))
        .collect()
}

/// Checks a polyline witness: it starts at the start, stays in Y, misses
/// every closed obstacle, and its word (read exactly along each segment)
/// satisfies the formula.
pub(super) fn verify_polyline(problem: &Problem, lasso: &PolylineLasso) -> Result<(), String> {
    let d = problem.dims;
    if lasso.prefix.is_empty() || lasso.cycle.is_empty() {
        return Err("the polyline has an empty prefix or cycle".into());
    }
    let points: Vec<Vec<R>> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .enumerate()
        .map(|(k, y)| point(y, d).ok_or_else(|| format!("point {k} is malformed")))
        .collect::<Result<_, _>>()?;
    if lasso.prefix[0].as_slice() != problem.start() {
        return Err("the polyline does not begin at the start".into());
    }
    let workspace =
        Rows::of(&problem.workspace.to_polytope()).ok_or("the workspace is malformed")?;
    if let Some(k) = points.iter().position(|p| !workspace.holds(p)) {
        return Err(format!("point {k} lies outside the workspace"));
    }
    let obstacles: Vec<(&str, Rows)> = problem
        .obstacles
        .iter()
        .map(|o| Some((o.name.as_str(), Rows::of(&o.shape.to_polytope())?)))
        .collect::<Option<_>>()
        .ok_or("an obstacle is malformed")?;
    let regions = named_regions(problem).ok_or("a region is malformed")?;
    let split = lasso.prefix.len();
    let n = points.len();
    // Segment k runs from point k to the next, the last back to the cycle's first.
    let next = |k: usize| if k + 1 < n { k + 1 } else { split };
    let mut prefix: Vec<Letter> = Vec::new();
    let mut cycle: Vec<Letter> = Vec::new();
    for k in 0..n {
        let (p, q) = (&points[k], &points[next(k)]);
        if let Some((name, _)) = obstacles.iter().find(|(_, o)| o.along(p, q).is_some()) {
            return Err(format!("segment {k} meets obstacle {name}"));
        }
        let mut word = letters_along(&regions, p, q);
        // The last letter is the next segment's first.
        word.pop();
        if k < split { &mut prefix } else { &mut cycle }.extend(word);
    }
    if cycle.is_empty() {
        // Every segment of the cycle reads one letter: the first point's.
        cycle.push(letter_at(&regions, &points[split]));
    }
    if Lasso::new(prefix, cycle).satisfies(&problem.formula) {
        Ok(())
    } else {
        Err("the polyline's word does not satisfy the formula".into())
    }
}

fn letter_at(regions: &[(String, Rows)], y: &[R]) -> Letter {
    regions
        .iter()
        .filter(|(_, rows)| rows.holds(y))
        .map(|(n, _)| n.clone())
        .collect()
}

/// The letters along the segment: at each end, at every parameter where a
/// region is entered or left, and between each two such parameters.
fn letters_along(regions: &[(String, Rows)], p: &[R], q: &[R]) -> Vec<Letter> {
    let spans: Vec<(&str, (R, R))> = regions
        .iter()
        .filter_map(|(n, rows)| rows.along(p, q).map(|s| (n.as_str(), s)))
        .collect();
    let mut ts: BTreeSet<R> = [R::zero(), R::one()].into_iter().collect();
    for (_, (a, b)) in &spans {
        ts.insert(a.clone());
        ts.insert(b.clone());
    }
    let ts: Vec<R> = ts.into_iter().collect();
    let mut probes: Vec<R> = Vec::new();
    for (k, t) in ts.iter().enumerate() {
        if k > 0 {
            probes.push((&ts[k - 1] + t) / R::from_integer(2.into()));
        }
        probes.push(t.clone());
    }
    probes
        .iter()
        .map(|t| {
            spans
                .iter()
                .filter(|(_, (a, b))| a <= t && t <= b)
                .map(|(n, _)| n.to_string())
                .collect()
        })
        .collect()
}

/// A box of the rebuilt tree.
struct TreeBox {
    lo: Vec<f64>,
    hi: Vec<f64>,
    children: Option<[usize; 2]>,
}

/// Rebuilds the boxes of a preorder tree over `root`.
fn rebuild(root: &BoxRegion, steps: &[TreeStep]) -> Result<Vec<TreeBox>, String> {
    let d = root.dims();
    let mut boxes = vec![TreeBox {
        lo: root.lo.clone(),
        hi: root.hi.clone(),
        children: None,
    }];
    // Boxes still to be read, in preorder.
    let mut open = vec![0];
    for (k, step) in steps.iter().enumerate() {
        let Some(at_box) = open.pop() else {
            return Err(format!("tree step {k} is past the last box"));
        };
        if let TreeStep::Split { axis, at } = *step {
            let b = &boxes[at_box];
            if axis >= d || !(b.lo[axis] < at && at < b.hi[axis]) {
                return Err(format!("tree step {k} does not split its box"));
            }
            let (mut below_hi, mut above_lo) = (b.hi.clone(), b.lo.clone());
            below_hi[axis] = at;
            above_lo[axis] = at;
            let below = TreeBox {
                lo: b.lo.clone(),
                hi: below_hi,
                children: None,
            };
            let above = TreeBox {
                lo: above_lo,
                hi: b.hi.clone(),
                children: None,
            };
            boxes.extend([below, above]);
            let (below, above) = (boxes.len() - 2, boxes.len() - 1);
            boxes[at_box].children = Some([below, above]);
            open.extend([above, below]);
        }
    }
    if !open.is_empty() {
        return Err("the tree ends before its last box".into());
    }
    Ok(boxes)
}

/// Checks a cover refutation by re-deciding the formula on the boxes.
pub(super) fn verify_cover(
    problem: &Problem,
    leaves: usize,
    steps: &[TreeStep],
) -> CertificateCheck {
    use CertificateCheck::*;
    let Shape::Box(y) = &problem.workspace else {
        return Invalid("a cover refutation needs a box workspace".into());
    };
    if steps.len() > MAX_TREE_STEPS {
        return Unchecked(format!("the tree has more than {MAX_TREE_STEPS} steps"));
    }
    let boxes = match rebuild(y, steps) {
        Ok(b) => b,
        Err(why) => return Invalid(why),
    };
    let leaf_ids: Vec<usize> = (0..boxes.len())
        .filter(|&b| boxes[b].children.is_none())
        .collect();
    if leaf_ids.len() != leaves {
        return Invalid(format!(
            "the tree has {} leaves, not {leaves}",
            leaf_ids.len()
        ));
    }
    let Some(obstacles) = problem
        .obstacles
        .iter()
        .map(|o| Rows::of(&o.shape.to_polytope()))
        .collect::<Option<Vec<Rows>>>()
    else {
        return Invalid("an obstacle is malformed".into());
    };
    let Some(regions) = named_regions(problem) else {
        return Invalid("a region is malformed".into());
    };
    if regions.len() > 60 {
        return Unchecked("the formula names too many regions to re-check a cover".into());
    }
    // Two obstacles with rows that are exact negations (a wall cut in two)
    // cover a box together when every other row of each holds on it: a
    // point is on one side of the shared hyperplane, inside that piece.
    let mut seams: Vec<(usize, usize, usize, usize)> = Vec::new();
    for (a, p) in obstacles.iter().enumerate() {
        for (b, q) in obstacles.iter().enumerate().skip(a + 1) {
            for (ra, (ha, ka)) in p.0.iter().enumerate() {
                for (rb, (hb, kb)) in q.0.iter().enumerate() {
                    let opposite = *kb == -ka
                        && ha.iter().zip(hb).all(|(x, y)| *y == -x)
                        && ha.iter().any(|x| !x.is_zero());
                    if opposite {
                        seams.push((a, ra, b, rb));
                    }
                }
            }
        }
    }
    let covered = |lo: &[R], hi: &[R]| {
        obstacles.iter().any(|o| o.against(lo, hi) == 1)
            || seams.iter().any(|&(a, ra, b, rb)| {
                obstacles[a].holds_on_box_but(lo, hi, ra)
                    && obstacles[b].holds_on_box_but(lo, hi, rb)
            })
    };
    // Graph nodes: each leaf no obstacle covers, once per allowed label
    // (a bit set over `regions`).
    let mut nodes: Vec<(usize, u64)> = Vec::new();
    let mut first_node: Vec<Option<std::ops::Range<usize>>> =
        (0..boxes.len()).map(|_| None).collect();
    for &b in &leaf_ids {
        let (Some(lo), Some(hi)) = (point(&boxes[b].lo, y.dims()), point(&boxes[b].hi, y.dims()))
        else {
            return Invalid("a box is malformed".into());
        };
        if covered(&lo, &hi) {
            continue;
        }
        let (mut sure, mut open) = (0u64, Vec::new());
        for (r, (_, rows)) in regions.iter().enumerate() {
            match rows.against(&lo, &hi) {
                1 => sure |= 1 << r,
                0 => open.push(r),
                _ => {}
            }
        }
        if open.len() > 12 {
            return Unchecked("a box lies across too many regions to re-check".into());
        }
        let from = nodes.len();
        for subset in 0..1u64 << open.len() {
            let extra = (0..open.len())
                .filter(|&i| subset >> i & 1 == 1)
                .fold(0, |m, i| m | 1 << open[i]);
            nodes.push((b, sure | extra));
        }
        first_node[b] = Some(from..nodes.len());
        if nodes.len() > MAX_NODES {
            return Unchecked(format!(
                "the cover needs more than {MAX_NODES} nodes to re-check"
            ));
        }
    }
    let meeting = |b: usize| -> Vec<usize> {
        let (lo, hi) = (&boxes[b].lo, &boxes[b].hi);
        let mut out = Vec::new();
        let mut stack = vec![0];
        while let Some(n) = stack.pop() {
            let other = &boxes[n];
            if (0..lo.len()).any(|j| other.hi[j] < lo[j] || hi[j] < other.lo[j]) {
                continue;
            }
            match other.children {
                Some(c) => stack.extend(c),
                None => out.push(n),
            }
        }
        out
    };
    let successors = |n: usize| -> Vec<usize> {
        meeting(nodes[n].0)
            .into_iter()
            .filter_map(|b| first_node[b].clone())
            .flatten()
            .collect()
    };
    let Some(start) = point(problem.start(), y.dims()) else {
        return Invalid("the start is malformed".into());
    };
    let start_bits = regions
        .iter()
        .enumerate()
        .filter(|(_, (_, rows))| rows.holds(&start))
        .fold(0u64, |m, (r, _)| m | 1 << r);
    let start_box = leaf_ids.iter().copied().find(|&b| {
        (0..y.dims())
            .all(|j| boxes[b].lo[j] <= problem.start()[j] && problem.start()[j] <= boxes[b].hi[j])
    });
    let start_node = start_box
        .and_then(|b| first_node[b].clone())
        .and_then(|mut r| r.find(|&n| nodes[n].1 == start_bits));
    let Some(start_node) = start_node else {
        // The start's box is covered by an obstacle, or the start is outside Y.
        return match start_box {
            Some(_) => Valid,
            None => Invalid(
                "the start lies outside the workspace; the cover proves nothing of it".into(),
            ),
        };
    };
    let names: Vec<&str> = regions.iter().map(|(n, _)| n.as_str()).collect();
    let holds = |n: usize, k: usize| nodes[n].1 >> k & 1 == 1;
    match super::tableau::exists_accepting_run(
        &problem.formula,
        &names,
        &holds,
        &successors,
        start_node,
        MAX_NODES * 16,
    ) {
        Some(false) => Valid,
        Some(true) => Invalid(
            "a path through the boxes satisfies the formula, so the cover refutes nothing".into(),
        ),
        None => Unchecked("the formula or the cover is too large to re-check".into()),
    }
}
