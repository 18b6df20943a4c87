//! An adaptive refinement of a box workspace among convex polytopes, in any
//! dimension: a tree of closed boxes, bisected where some polytope's
//! boundary may cross them, each leaf certified inside, outside or across
//! every obstacle and region by exact row tests; hands `product` two
//! abstractions of it.
//!
//! * The inner graph (for a realizable answer): free leaves, each standing
//!   for its centre, joined through a point shared by two leaves when the
//!   word along the two segments is exactly the two centres' labels. A lasso
//!   in it is a polyline whose word is known exactly.
//! * The outer graph (for an unrealizable answer): every leaf not covered by
//!   an obstacle, once per label its certified relations allow, joined to
//!   itself and to every leaf whose closed box meets it. Every trajectory in
//!   the free space is traced in it, so no accepting run in it refutes the
//!   formula.
//!
//! A leaf is inside a polytope when every row's largest value over the box
//! is at most its bound, outside when some row's smallest value exceeds it.
//! Both are exact: every number is read as the binary fraction it is. Only
//! single rows are tried; a box near a vertex that no one row separates is
//! bisected again, and in the limit every point off the boundary is
//! separated by one row.

use std::cmp::Ordering;

use crate::exact::Frac;
use crate::geometry::{BoxRegion, Polytope};
use crate::spec::Problem;

/// The sign of `sum a_i b_i - k` in floating point, when the sum is clear
/// of its rounding error; `None` when only exact arithmetic can tell.
fn screen(terms: impl Iterator<Item = (f64, f64)>, k: f64) -> Option<Ordering> {
    let (mut sum, mut scale, mut count) = (-k, k.abs(), 0);
    for (a, b) in terms {
        let p = a * b;
        sum += p;
        scale += p.abs();
        count += 1;
    }
    let error = (count + 2) as f64 * f64::EPSILON * scale + f64::MIN_POSITIVE;
    (sum.is_finite() && scale.is_finite() && sum.abs() > error)
        .then(|| sum.partial_cmp(&0.0).expect("finite"))
}

/// The sign of `sum a_i b_i - k`, exactly: screened in floating point,
/// else in exact rationals.
pub fn exact_sign(terms: impl Iterator<Item = (f64, f64)> + Clone, k: f64) -> Ordering {
    screen(terms.clone(), k).unwrap_or_else(|| {
        terms
            .fold(-exactly(k), |sum, (a, b)| sum + exactly(a) * exactly(b))
            .cmp(&Frac::zero())
    })
}

/// The exact value of a finite number (every number of a checked problem is).
fn exactly(x: f64) -> Frac {
    Frac::from_f64(x).unwrap_or_else(Frac::zero)
}

/// The sign of `row . y - k`, exactly.
pub fn row_sign(row: &[f64], y: &[f64], k: f64) -> Ordering {
    exact_sign(row.iter().copied().zip(y.iter().copied()), k)
}

/// The sign of the largest (or smallest) value of `row . y` over the box
/// `[lo, hi]`, less `k`, exactly.
fn row_sign_over_box(row: &[f64], lo: &[f64], hi: &[f64], largest: bool, k: f64) -> Ordering {
    let corner = row
        .iter()
        .enumerate()
        .map(move |(j, &a)| (a, if (a > 0.0) == largest { hi[j] } else { lo[j] }));
    exact_sign(corner, k)
}

/// Whether the closed polytope holds the point, exactly.
pub fn polytope_holds(p: &Polytope, y: &[f64]) -> bool {
    p.h.iter()
        .zip(&p.k)
        .all(|(row, &k)| row_sign(row, y, k) != Ordering::Greater)
}

/// How a closed box lies against a closed polytope.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// The box lies in the polytope.
    Inside,
    /// The box misses the polytope (one row separates them).
    Outside,
    /// Neither was shown.
    Across,
}

/// The relation of the box `[lo, hi]` to `p`, by exact row tests.
pub fn relation(lo: &[f64], hi: &[f64], p: &Polytope) -> Relation {
    let mut inside = true;
    for (row, &k) in p.h.iter().zip(&p.k) {
        if row_sign_over_box(row, lo, hi, false, k) == Ordering::Greater {
            return Relation::Outside;
        }
        if inside && row_sign_over_box(row, lo, hi, true, k) == Ordering::Greater {
            inside = false;
        }
    }
    if inside {
        Relation::Inside
    } else {
        Relation::Across
    }
}

/// The facets of `p` orthogonal to an axis whose position is a
/// floating-point number exactly: `(axis, position)`.
fn axis_facets(p: &Polytope) -> impl Iterator<Item = (usize, f64)> + '_ {
    p.h.iter().zip(&p.k).filter_map(|(row, &k)| {
        let mut nonzero = row.iter().enumerate().filter(|(_, a)| **a != 0.0);
        let (j, &a) = nonzero.next()?;
        if nonzero.next().is_some() {
            return None;
        }
        let at = k / a;
        (at.is_finite() && exact_sign(std::iter::once((a, at)), k) == Ordering::Equal)
            .then_some((j, at))
    })
}

/// The pairs of rows, of two different polytopes, that are exact negations.
fn seams(obstacles: &[Polytope]) -> Vec<(usize, usize, usize, usize)> {
    let mut out = Vec::new();
    for (a, p) in obstacles.iter().enumerate() {
        for (b, q) in obstacles.iter().enumerate().skip(a + 1) {
            for (ra, (ha, &ka)) in p.h.iter().zip(&p.k).enumerate() {
                for (rb, (hb, &kb)) in q.h.iter().zip(&q.k).enumerate() {
                    let opposite = ka == -kb && ha.iter().zip(hb).all(|(x, y)| *x == -*y);
                    if opposite && ha.iter().any(|x| *x != 0.0) {
                        out.push((a, ra, b, rb));
                    }
                }
            }
        }
    }
    out
}

/// Whether every row of `p` but `skip` holds on the whole box.
fn holds_but(lo: &[f64], hi: &[f64], p: &Polytope, skip: usize) -> bool {
    p.h.iter().zip(&p.k).enumerate().all(|(r, (row, &k))| {
        r == skip || row_sign_over_box(row, lo, hi, true, k) != Ordering::Greater
    })
}

/// A world of convex polytopes in a box workspace.
#[derive(Clone, Debug)]
pub struct RefineWorld {
    /// Y.
    pub workspace: BoxRegion,
    /// The obstacles, as polytopes.
    pub obstacles: Vec<Polytope>,
    /// The regions the formula names, with their names.
    pub regions: Vec<(String, Polytope)>,
    /// Pairs of obstacles that share a hyperplane from opposite sides
    /// (`(a, row of a, b, row of b)`, the rows exact negations), as the two
    /// pieces of a wall cut in two do.
    pub seams: Vec<(usize, usize, usize, usize)>,
}

impl RefineWorld {
    /// The world of a problem whose workspace is a box (`None` otherwise).
    pub fn of(problem: &Problem) -> Option<RefineWorld> {
        let obstacles: Vec<Polytope> = problem
            .obstacles
            .iter()
            .map(|o| o.shape.to_polytope())
            .collect();
        Some(RefineWorld {
            workspace: problem.workspace.as_box()?.clone(),
            seams: seams(&obstacles),
            obstacles,
            regions: problem
                .formula_regions()
                .map(|r| (r.name.clone(), r.shape.to_polytope()))
                .collect(),
        })
    }

    /// Indices of the regions holding the point, exactly.
    pub fn label(&self, y: &[f64]) -> Vec<usize> {
        (0..self.regions.len())
            .filter(|&r| polytope_holds(&self.regions[r].1, y))
            .collect()
    }
}

/// A node of the refinement tree: a closed box, split in two or a leaf.
#[derive(Clone, Debug)]
struct Node {
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// `(axis, at, below, above)` once split.
    split: Option<(usize, f64, usize, usize)>,
    obstacles: Vec<Relation>,
    regions: Vec<Relation>,
    /// Whether two obstacles sharing a hyperplane cover the box together:
    /// each holds it on its side, all rows but the shared one holding on
    /// the whole box.
    on_seam: bool,
}

/// One step of the tree in preorder, as certificates record it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TreeStep {
    /// A leaf.
    Leaf,
    /// A split at `at` on `axis`: the part below, then the part above, follow.
    Split {
        /// The axis.
        axis: usize,
        /// Where.
        at: f64,
    },
}

/// The refinement of a workspace.
#[derive(Clone, Debug)]
pub struct Refinement {
    nodes: Vec<Node>,
    leaves: usize,
}

/// A leaf of the refinement, read.
#[derive(Clone, Copy, Debug)]
pub struct LeafView<'a> {
    /// Node id.
    pub id: usize,
    /// Lower corner.
    pub lo: &'a [f64],
    /// Upper corner.
    pub hi: &'a [f64],
    /// Relation to each region of the world.
    pub regions: &'a [Relation],
    /// Whether some obstacle (or two sharing a hyperplane) covers the leaf.
    pub covered: bool,
    /// Whether every obstacle misses the leaf.
    pub free: bool,
}

impl LeafView<'_> {
    /// The centre, in floating point (a point of the box).
    pub fn center(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(self.hi)
            .map(|(a, b)| a + (b - a) / 2.0)
            .collect()
    }
}

impl Refinement {
    /// The workspace as one leaf.
    pub fn new(world: &RefineWorld) -> Refinement {
        let y = &world.workspace;
        let mut tree = Refinement {
            nodes: Vec::new(),
            leaves: 0,
        };
        tree.push(world, y.lo.clone(), y.hi.clone(), None);
        tree
    }

    fn push(
        &mut self,
        world: &RefineWorld,
        lo: Vec<f64>,
        hi: Vec<f64>,
        parent: Option<usize>,
    ) -> usize {
        // A child keeps what its parent settled and re-tests the rest.
        let inherited = |known: Option<&[Relation]>,
                         shapes: &mut dyn Iterator<Item = &Polytope>| {
            shapes
                .enumerate()
                .map(|(i, p)| match known.map(|k| k[i]) {
                    Some(settled @ (Relation::Inside | Relation::Outside)) => settled,
                    _ => relation(&lo, &hi, p),
                })
                .collect::<Vec<Relation>>()
        };
        let parent = parent.map(|p| &self.nodes[p]);
        let obstacles = inherited(
            parent.map(|p| p.obstacles.as_slice()),
            &mut world.obstacles.iter(),
        );
        let regions = inherited(
            parent.map(|p| p.regions.as_slice()),
            &mut world.regions.iter().map(|(_, p)| p),
        );
        // (A covered box is never split, so a parent is never on a seam.)
        let on_seam = !obstacles.contains(&Relation::Inside)
            && world.seams.iter().any(|&(a, ra, b, rb)| {
                obstacles[a] == Relation::Across
                    && obstacles[b] == Relation::Across
                    && holds_but(&lo, &hi, &world.obstacles[a], ra)
                    && holds_but(&lo, &hi, &world.obstacles[b], rb)
            });
        self.nodes.push(Node {
            lo,
            hi,
            split: None,
            obstacles,
            regions,
            on_seam,
        });
        self.leaves += 1;
        self.nodes.len() - 1
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaves
    }

    /// The leaf with this node id.
    pub fn leaf(&self, id: usize) -> LeafView<'_> {
        let n = &self.nodes[id];
        LeafView {
            id,
            lo: &n.lo,
            hi: &n.hi,
            regions: &n.regions,
            covered: n.on_seam || n.obstacles.contains(&Relation::Inside),
            free: n.obstacles.iter().all(|&r| r == Relation::Outside),
        }
    }

    /// The leaves, in node order.
    pub fn leaves(&self) -> impl Iterator<Item = LeafView<'_>> {
        (0..self.nodes.len())
            .filter(|&i| self.nodes[i].split.is_none())
            .map(|i| self.leaf(i))
    }

    /// Bisects the leaves `wanted` picks among those that are not covered
    /// and cross some boundary (see [`Refinement::cut`]); returns how many
    /// were split (0 when none can be: every such leaf is too small to halve
    /// in floating point).
    pub fn refine(&mut self, world: &RefineWorld, wanted: impl Fn(&LeafView) -> bool) -> usize {
        let open: Vec<usize> = self
            .leaves()
            .filter(|l| !l.covered && (!l.free || l.regions.contains(&Relation::Across)))
            .filter(|l| wanted(l))
            .map(|l| l.id)
            .collect();
        let mut split = 0;
        for id in open {
            let Some((axis, at)) = self.cut(world, id) else {
                continue;
            };
            let (lo, hi) = (self.nodes[id].lo.clone(), self.nodes[id].hi.clone());
            let mut below_hi = hi.clone();
            below_hi[axis] = at;
            let mut above_lo = lo.clone();
            above_lo[axis] = at;
            let below = self.push(world, lo, below_hi, Some(id));
            let above = self.push(world, above_lo, hi, Some(id));
            self.nodes[id].split = Some((axis, at, below, above));
            self.leaves -= 1;
            split += 1;
        }
        split
    }

    /// Where to bisect a leaf: on a facet orthogonal to an axis of a
    /// polytope the leaf lies across, when one crosses it on an axis at
    /// least half as long as its longest (such a cut settles the relation
    /// for good), else in the middle of its longest axis; `None` when the
    /// leaf is too small to halve in floating point.
    fn cut(&self, world: &RefineWorld, id: usize) -> Option<(usize, f64)> {
        let n = &self.nodes[id];
        let (lo, hi) = (&n.lo, &n.hi);
        let width = |j: usize| hi[j] - lo[j];
        let longest = (0..lo.len())
            .max_by(|&a, &b| width(a).total_cmp(&width(b)))
            .expect("a box has an axis");
        let across = |relations: &[Relation], i: usize| relations[i] == Relation::Across;
        let shapes = (0..world.obstacles.len())
            .filter(|&i| across(&n.obstacles, i))
            .map(|i| &world.obstacles[i])
            .chain(
                (0..world.regions.len())
                    .filter(|&i| across(&n.regions, i))
                    .map(|i| &world.regions[i].1),
            );
        let facet = shapes
            .flat_map(axis_facets)
            .filter(|&(j, at)| lo[j] < at && at < hi[j] && 2.0 * width(j) >= width(longest))
            .max_by(|a, b| {
                let middle = |&(j, at): &(usize, f64)| (at - (lo[j] + width(j) / 2.0)).abs();
                width(a.0)
                    .total_cmp(&width(b.0))
                    .then(middle(b).total_cmp(&middle(a)))
            });
        let at = lo[longest] + width(longest) / 2.0;
        facet.or((lo[longest] < at && at < hi[longest]).then_some((longest, at)))
    }

    /// The leaves whose closed boxes meet the closed box `[lo, hi]`.
    pub fn meeting(&self, lo: &[f64], hi: &[f64]) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![0];
        while let Some(id) = stack.pop() {
            let n = &self.nodes[id];
            if (0..lo.len()).any(|j| n.hi[j] < lo[j] || hi[j] < n.lo[j]) {
                continue;
            }
            match n.split {
                Some((_, _, below, above)) => stack.extend([below, above]),
                None => out.push(id),
            }
        }
        out
    }

    /// A leaf holding the point (the lower one on a split).
    pub fn locate(&self, y: &[f64]) -> usize {
        let mut id = 0;
        while let Some((axis, at, below, above)) = self.nodes[id].split {
            id = if y[axis] <= at { below } else { above };
        }
        id
    }

    /// The tree in preorder.
    pub fn steps(&self) -> Vec<TreeStep> {
        let mut out = Vec::with_capacity(self.nodes.len());
        let mut stack = vec![0];
        while let Some(id) = stack.pop() {
            match self.nodes[id].split {
                Some((axis, at, below, above)) => {
                    out.push(TreeStep::Split { axis, at });
                    stack.extend([above, below]);
                }
                None => out.push(TreeStep::Leaf),
            }
        }
        out
    }
}

/// A polytope's rows, in floating point and exactly.
struct Rows {
    approx: Polytope,
    exact: Vec<(Vec<Frac>, Frac)>,
}

impl Rows {
    fn of(p: &Polytope) -> Rows {
        Rows {
            approx: p.clone(),
            exact: p
                .h
                .iter()
                .zip(&p.k)
                .map(|(row, &k)| (row.iter().map(|&a| exactly(a)).collect(), exactly(k)))
                .collect(),
        }
    }

    /// The closed interval of `t` in [0, 1] where `p + t (q - p)` lies in
    /// the polytope, or `None` when the segment misses it.
    fn interval(&self, p: &[Frac], q: &[Frac]) -> Option<(Frac, Frac)> {
        let (mut from, mut to) = (Frac::zero(), Frac::one());
        for (row, k) in &self.exact {
            let mut at_p = -k;
            let mut slope = Frac::zero();
            for ((a, pj), qj) in row.iter().zip(p).zip(q) {
                at_p = at_p + a * pj;
                slope = slope + a * &(qj - pj);
            }
            // at_p + t slope <= 0.
            if slope.is_zero() {
                if at_p.is_positive() {
                    return None;
                }
                continue;
            }
            let bound = -(&at_p / &slope);
            if slope.is_positive() {
                to = to.min(bound);
            } else {
                from = from.max(bound);
            }
            if from > to {
                return None;
            }
        }
        Some((from, to))
    }

    /// Whether the segment clearly lies inside the polytope (`Some(true)`) or
    /// clearly misses it (`Some(false)`), in floating point with its rounding
    /// error bounded; `None` when the exact test must decide. (Each row is
    /// linear along the segment, so its signs at the two ends settle it.)
    fn clearly(&self, a: &[f64], b: &[f64]) -> Option<bool> {
        use Ordering::{Greater, Less};
        let p = &self.approx;
        let mut inside = true;
        for (row, &k) in p.h.iter().zip(&p.k) {
            let at = |y: &[f64]| screen(row.iter().copied().zip(y.iter().copied()), k);
            match (at(a), at(b)) {
                (Some(Greater), Some(Greater)) => return Some(false),
                (Some(Less), Some(Less)) => {}
                _ => inside = false,
            }
        }
        inside.then_some(true)
    }
}

/// Exact segment queries against a world's polytopes.
pub struct Segments {
    obstacles: Vec<Rows>,
    regions: Vec<Rows>,
    workspace: BoxRegion,
}

impl Segments {
    /// The queries for a world.
    pub fn of(world: &RefineWorld) -> Segments {
        Segments {
            obstacles: world.obstacles.iter().map(Rows::of).collect(),
            regions: world.regions.iter().map(|(_, p)| Rows::of(p)).collect(),
            workspace: world.workspace.clone(),
        }
    }

    /// Whether the segment stays in Y and misses every closed obstacle.
    pub fn is_free(&self, p: &[f64], q: &[f64]) -> bool {
        let in_y = |y: &[f64]| self.workspace.contains(y);
        if !(in_y(p) && in_y(q)) {
            return false;
        }
        let unclear: Vec<usize> = (0..self.obstacles.len())
            .filter(|&o| self.obstacles[o].clearly(p, q) != Some(false))
            .collect();
        if unclear.is_empty() {
            return true;
        }
        let (p, q) = (exact_point(p), exact_point(q));
        unclear
            .iter()
            .all(|&o| self.obstacles[o].interval(&p, &q).is_none())
    }

    /// The word along the segment (labels as region indices, stuttering
    /// removed), reading only the regions in `across`; `always` are added
    /// to every letter.
    pub fn word(
        &self,
        p: &[f64],
        q: &[f64],
        across: &[usize],
        always: &[usize],
    ) -> Vec<Vec<usize>> {
        let mut always = always.to_vec();
        let mut unclear = Vec::new();
        for &r in across {
            match self.regions[r].clearly(p, q) {
                Some(true) => always.push(r),
                Some(false) => {}
                None => unclear.push(r),
            }
        }
        if unclear.is_empty() {
            always.sort_unstable();
            return vec![always];
        }
        let (p, q) = (exact_point(p), exact_point(q));
        let intervals: Vec<(usize, (Frac, Frac))> = unclear
            .iter()
            .filter_map(|&r| self.regions[r].interval(&p, &q).map(|i| (r, i)))
            .collect();
        let mut cuts: Vec<Frac> = vec![Frac::zero(), Frac::one()];
        for (_, (a, b)) in &intervals {
            cuts.extend([a.clone(), b.clone()]);
        }
        cuts.sort();
        cuts.dedup();
        // Each cut, and a point between each two.
        let mut probes = Vec::with_capacity(2 * cuts.len());
        for (k, t) in cuts.iter().enumerate() {
            if k > 0 {
                probes.push(&(&cuts[k - 1] + t) / &Frac::integer(2));
            }
            probes.push(t.clone());
        }
        let mut word: Vec<Vec<usize>> = Vec::new();
        for t in &probes {
            let mut letter: Vec<usize> = always.to_vec();
            letter.extend(
                intervals
                    .iter()
                    .filter(|(_, (a, b))| a <= t && t <= b)
                    .map(|(r, _)| *r),
            );
            letter.sort_unstable();
            if word.last() != Some(&letter) {
                word.push(letter);
            }
        }
        word
    }

    /// The word along the segment against every region.
    pub fn full_word(&self, p: &[f64], q: &[f64]) -> Vec<Vec<usize>> {
        let all: Vec<usize> = (0..self.regions.len()).collect();
        self.word(p, q, &all, &[])
    }
}

fn exact_point(y: &[f64]) -> Vec<Frac> {
    y.iter().map(|&v| exactly(v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> Polytope {
        // x >= 0, y >= 0, x + y <= 1.
        Polytope {
            h: vec![vec![-1.0, 0.0], vec![0.0, -1.0], vec![1.0, 1.0]],
            k: vec![0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn relations_are_exact_at_touching() {
        let t = triangle();
        assert_eq!(relation(&[0.0, 0.0], &[0.5, 0.5], &t), Relation::Inside);
        // Touches the hypotenuse at (0.5, 0.5) only: across, not outside.
        assert_eq!(relation(&[0.5, 0.5], &[1.0, 1.0], &t), Relation::Across);
        // Just beyond it: outside.
        let beyond = 0.5 + f64::EPSILON;
        assert_eq!(relation(&[beyond, 0.5], &[1.0, 1.0], &t), Relation::Outside);
        assert_eq!(
            relation(&[-2.0, -2.0], &[-1.0, -1.0], &t),
            Relation::Outside
        );
    }

    #[test]
    fn sign_falls_back_to_exact_near_zero() {
        // 0.1 * 3 - 0.3 is not 0 in binary fractions.
        let s = exact_sign(std::iter::once((0.1, 3.0)), 0.3);
        let exact = exactly(0.1) * exactly(3.0) - exactly(0.3);
        assert_eq!(s, exact.cmp(&Frac::zero()));
        assert_eq!(
            exact_sign(std::iter::once((0.5, 2.0)), 1.0),
            Ordering::Equal
        );
    }

    #[test]
    fn words_along_segments() {
        let world = RefineWorld {
            workspace: BoxRegion::new(vec![-2.0, -2.0], vec![2.0, 2.0]),
            obstacles: vec![],
            regions: vec![("t".into(), triangle())],
            seams: vec![],
        };
        let s = Segments::of(&world);
        // Through the triangle: out, in, out.
        assert_eq!(
            s.full_word(&[-1.0, 0.25], &[2.0, 0.25]),
            vec![vec![], vec![0], vec![]]
        );
        // Grazing its corner (1, 0) exactly: out, in for an instant, out.
        assert_eq!(
            s.full_word(&[1.0, -1.0], &[1.0, 1.0]),
            vec![vec![], vec![0], vec![]]
        );
        assert_eq!(
            s.full_word(&[3.0, 3.0], &[4.0, 3.0]),
            vec![Vec::<usize>::new()]
        );
    }

    #[test]
    fn refinement_tiles_the_workspace() {
        let world = RefineWorld {
            workspace: BoxRegion::new(vec![-2.0, -2.0, -1.0], vec![2.0, 2.0, 1.0]),
            obstacles: vec![Polytope {
                h: vec![vec![1.0, 1.0, 1.0], vec![-1.0, 0.0, 0.0]],
                k: vec![0.5, 0.0],
            }],
            regions: vec![],
            seams: vec![],
        };
        let mut tree = Refinement::new(&world);
        for _ in 0..8 {
            tree.refine(&world, |_| true);
        }
        let volume: f64 = tree
            .leaves()
            .map(|l| (0..3).map(|j| l.hi[j] - l.lo[j]).product::<f64>())
            .sum();
        assert_eq!(volume, 32.0);
        assert_eq!(tree.leaves().count(), tree.leaf_count());
        assert!(tree.leaves().any(|l| l.covered) && tree.leaves().any(|l| l.free));
    }
}
