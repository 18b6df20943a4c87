//! Waypoints for a lasso of cells: a second-order-cone program (Clarabel)
//! places them for the shortest polyline through the cells, keeping a margin
//! inside each cell where it has room, and every segment gets a certificate of
//! obstacle-freeness that plain arithmetic checks; hands a `Polyline` to `control`.
//!
//! A segment from a point inside a free convex cell to a point of its closure
//! lies in the cell except for its far end, which lies in the next free cell;
//! so consecutive cells whose one meets the other's closure are joined by one
//! segment each, with a transition cell inserted when neither holds the
//! other in its closure. For reach-or-recur witnesses, segments are then
//! shortcut wherever a slab test shows that the straight segment misses every
//! obstacle, keeping every visit point.

mod certify;
pub mod plane;
mod polyline;
mod socp;

pub use certify::{segment_misses_box, triangle_misses_box, SegmentCertificate};
pub use polyline::polyline_plan;
pub(crate) use socp::{shortest_path_in, Norm};

use serde::{Deserialize, Serialize};

use crate::abstraction::Cell;
use crate::geometry::BoxRegion;
use crate::product::{Witness, WitnessKind};

/// Options for [`plan`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct PlanOptions {
    /// Preferred distance of waypoints from cell boundaries (shrunk where a
    /// cell is narrower than four margins).
    pub margin: f64,
    /// Clearance from obstacles that a shortcut must keep.
    pub clearance: f64,
    /// Whether to optimise waypoints with the SOCP (otherwise cell centres).
    pub optimize: bool,
    /// Iteration limit of the SOCP solver; a solve that stops short of
    /// `Solved` falls back to cell centres.
    pub solver_iterations: u32,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            margin: 0.05,
            clearance: 0.02,
            optimize: true,
            solver_iterations: 100,
        }
    }
}

impl PlanOptions {
    /// Checks that the options make sense.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.margin >= 0.0
            && self.margin.is_finite()
            && self.clearance >= 0.0
            && self.clearance.is_finite())
        {
            return Err("margin and clearance must be finite and non-negative".into());
        }
        Ok(())
    }
}

/// A waypoint with what it must visit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    /// The position.
    pub point: Vec<f64>,
    /// Whether the waypoint is a visit (or the start) that must be kept.
    pub visit: bool,
    /// For a visit of a reach-or-recur witness: a box inside every goal the
    /// visit stands for. A run that blends past the waypoint must still pass
    /// through this box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visit_box: Option<BoxRegion>,
}

/// A certified polyline: `prefix` from the start, then `cycle` forever; the
/// cycle's last point equals the prefix's last point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polyline {
    /// Waypoints from the start.
    pub prefix: Vec<Waypoint>,
    /// Waypoints of one cycle, ending where it began.
    pub cycle: Vec<Waypoint>,
    /// One certificate per segment of `prefix`, then of `cycle` (the first
    /// cycle segment starts at the prefix's last point).
    pub certificates: Vec<SegmentCertificate>,
    /// Whether the SOCP solved and its waypoints were used.
    pub optimized: bool,
    /// Whether the run may blend past waypoints (reach-or-recur witnesses,
    /// whose formula only asks that the visits be made and the obstacles
    /// avoided), within triangles certified to miss every obstacle.
    #[serde(default)]
    pub blend: bool,
    /// The cells the waypoints were placed in, in order from the start, with
    /// the cycle's first cell again at the end: the corridor a motion that
    /// keeps moving may use instead of the polyline (see `sim`).
    #[serde(skip)]
    pub corridor: Corridor,
}

/// The chain of convex free cells behind a polyline: from the start's point
/// cell through the prefix, then once round the cycle and back to its first
/// cell. Consecutive cells meet: one lies in the closure of the other.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Corridor {
    /// The cells in order.
    pub cells: Vec<CorridorCell>,
    /// Index of the cycle's first cell (the last cell is the same cell again).
    pub cycle_start: usize,
}

/// One cell of a [`Corridor`].
#[derive(Clone, Debug, PartialEq)]
pub struct CorridorCell {
    /// The free cell.
    pub cell: Cell,
    /// The waypoint placed in it (before shortcuts).
    pub point: Vec<f64>,
    /// Whether the cell is a visit (or the start) the run must pass through.
    pub visit: bool,
}

/// Why no certified polyline came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A segment could not be certified (a bug upstream or numerical trouble).
    #[error("segment {0} of the plan could not be certified obstacle-free")]
    Uncertified(usize),
}

/// Whether every letter between the first and the last is one of those
/// two: a shortcut may skip only such waypoints, since a visit passed
/// between two samples, or grazed, would be missed by the run.
pub(crate) fn skips_only_ends<T: PartialEq>(letters: &[T]) -> bool {
    match letters {
        [first, between @ .., last] => between.iter().all(|l| l == first || l == last),
        _ => true,
    }
}

/// The waypoints of `part` that a run needs: from each, the farthest one
/// joined to it by a segment `fine(a, c)` accepts (found by doubling, then
/// halving: a guide, since every jump taken is checked), or the next one.
/// `first` numbers the segments for the error.
///
/// # Errors
/// [`PlanError::Uncertified`] when not even the next waypoint is fine.
pub(crate) fn shortcut<T: Clone>(
    part: &[T],
    first: usize,
    fine: impl Fn(usize, usize) -> bool,
) -> Result<Vec<T>, PlanError> {
    let mut out = vec![part[0].clone()];
    let mut a = 0;
    while a + 1 < part.len() {
        let (mut good, mut step) = (a + 1, 2);
        while a + step < part.len() && fine(a, a + step) {
            good = a + step;
            step *= 2;
        }
        let mut bad = (a + step).min(part.len());
        while bad - good > 1 {
            let middle = (good + bad) / 2;
            if fine(a, middle) {
                good = middle;
            } else {
                bad = middle;
            }
        }
        if good == a + 1 && !fine(a, good) {
            return Err(PlanError::Uncertified(first + out.len() - 1));
        }
        out.push(part[good].clone());
        a = good;
    }
    Ok(out)
}

/// An anchor of the chain: the convex set its waypoint must lie in.
struct Anchor {
    cell: Cell,
    visit: bool,
}

/// The box that a waypoint of `cell` may take: open axes shrunk by the margin
/// (or a quarter of their width), point axes fixed.
fn waypoint_box(cell: &Cell, margin: f64) -> BoxRegion {
    let d = cell.dims();
    let mut lo = cell.lo.clone();
    let mut hi = cell.hi.clone();
    for j in 0..d {
        if cell.is_open(j) {
            let m = margin.min((cell.hi[j] - cell.lo[j]) / 4.0);
            lo[j] = cell.lo[j] + m;
            hi[j] = cell.hi[j] - m;
            if lo[j] >= hi[j] || lo[j].is_nan() || hi[j].is_nan() {
                let mid = cell.lo[j] + (cell.hi[j] - cell.lo[j]) / 2.0;
                lo[j] = mid;
                hi[j] = mid;
            }
        }
    }
    BoxRegion::new(lo, hi)
}

/// A cell inside `a` whose points lie in the closure of `b`, if they meet.
fn transition(a: &Cell, b: &Cell) -> Option<Cell> {
    let d = a.dims();
    let mut lo = a.lo.clone();
    let mut hi = a.hi.clone();
    for j in 0..d {
        if a.is_open(j) {
            lo[j] = a.lo[j].max(b.lo[j]);
            hi[j] = a.hi[j].min(b.hi[j]);
            if lo[j] >= hi[j] || lo[j].is_nan() || hi[j].is_nan() {
                return None;
            }
        } else if !(b.lo[j] <= a.lo[j] && a.lo[j] <= b.hi[j]) {
            return None;
        }
    }
    Some(Cell { lo, hi })
}

/// Anchors for a cell sequence (transition cells inserted where needed) and
/// the anchor index of each cell; `visit[k]` marks cells that must keep a waypoint.
fn anchors(cells: &[Cell], visit: &[bool]) -> (Vec<Anchor>, Vec<usize>) {
    let mut out: Vec<Anchor> = Vec::new();
    let mut at = Vec::with_capacity(cells.len());
    for (k, c) in cells.iter().enumerate() {
        if let Some(previous) = out.last().map(|a| a.cell.clone()) {
            if !(c.lies_in_closure_of(&previous) || previous.lies_in_closure_of(c)) {
                if let Some(bridge) = transition(&previous, c).or_else(|| transition(c, &previous))
                {
                    out.push(Anchor {
                        cell: bridge,
                        visit: false,
                    });
                }
            }
        }
        at.push(out.len());
        out.push(Anchor {
            cell: c.clone(),
            visit: visit[k],
        });
    }
    (out, at)
}

/// Places and certifies the waypoints for a witness.
///
/// # Arguments
/// * `witness`: the lasso of free cells from `product::decide`.
/// * `start`: the start position (it lies in the closure of the first cell).
/// * `start`: the start position (it lies in the witness's first cell).
/// * `obstacles`: the obstacle boxes (for shortcuts and certificates).
/// * `options`: margins and whether to optimise.
///
/// # Returns
/// A polyline whose every segment has a certificate; if the SOCP does not
/// report `Solved`, cell centres are used instead (`optimized` is false).
///
/// # Complexity
/// One SOCP with d + 1 variables per segment, then a shortcut pass that is
/// quadratic in the number of waypoints times the number of obstacles.
pub fn plan(
    witness: &Witness,
    start: &[f64],
    obstacles: &[BoxRegion],
    options: &PlanOptions,
) -> Result<Polyline, PlanError> {
    // One chain from the start position itself: prefix, cycle, and the
    // cycle's first cell again to close it.
    let start_cell = Cell {
        lo: start.to_vec(),
        hi: start.to_vec(),
    };
    let mut cells = Vec::new();
    if witness.prefix.first() != Some(&start_cell) {
        cells.push(start_cell);
    }
    let prefix_len = cells.len() + witness.prefix.len();
    cells.extend(witness.prefix.iter().cloned());
    cells.extend(witness.cycle.iter().cloned());
    cells.push(witness.cycle[0].clone());
    // Which cells must keep their waypoint: the start and the visits.
    let offset = cells.len() - (witness.prefix.len() + witness.cycle.len() + 1);
    let lasso_len = witness.prefix.len() + witness.cycle.len();
    let visit: Vec<bool> = (0..cells.len())
        .map(|k| {
            if k < offset {
                return true;
            }
            let w = k - offset;
            let w = if w >= lasso_len {
                w - witness.cycle.len()
            } else {
                w
            };
            w == 0 || witness.visits.contains(&w)
        })
        .collect();
    let (chain, at) = anchors(&cells, &visit);
    let boxes: Vec<BoxRegion> = chain
        .iter()
        .map(|a| waypoint_box(&a.cell, options.margin))
        .collect();
    let centres: Vec<Vec<f64>> = boxes.iter().map(BoxRegion::center).collect();
    let (mut points, optimized) = match options
        .optimize
        .then(|| socp::shortest_path(&boxes, options.solver_iterations))
        .flatten()
    {
        Some(p) => (p, true),
        None => (centres, false),
    };
    // Exactly inside the boxes: the solver is accurate only to its tolerance.
    for (p, b) in points.iter_mut().zip(&boxes) {
        for (j, v) in p.iter_mut().enumerate() {
            *v = v.clamp(b.lo[j], b.hi[j]);
        }
    }
    // The cycle runs from the anchor of its first cell back to the same point.
    let split = at[prefix_len];
    let end = chain.len() - 1;
    points[end] = points[split].clone();
    let nodes: Vec<Node> = points
        .into_iter()
        .zip(chain)
        .map(|(point, a)| Node {
            point,
            visit: a.visit,
            cell: a.cell,
        })
        .collect();
    let corridor = Corridor {
        cells: nodes
            .iter()
            .map(|n| CorridorCell {
                cell: n.cell.clone(),
                point: n.point.clone(),
                visit: n.visit,
            })
            .collect(),
        cycle_start: split,
    };
    let (prefix, mut certificates) =
        certify_chain(&nodes[..=split], witness.kind, obstacles, options)?;
    let (mut cycle, more) = certify_chain(&nodes[split..], witness.kind, obstacles, options)?;
    cycle.remove(0);
    certificates.extend(more);
    Ok(Polyline {
        prefix,
        cycle,
        certificates,
        optimized,
        blend: witness.kind == WitnessKind::Visits,
        corridor,
    })
}

struct Node {
    point: Vec<f64>,
    visit: bool,
    cell: Cell,
}

type Segments = (Vec<Waypoint>, Vec<SegmentCertificate>);

/// Certifies the segments of a chain of nodes, shortcutting (visits
/// witnesses) wherever a slab test shows the straight segment clear of every
/// obstacle by the clearance, and never skipping a visit.
fn certify_chain(
    nodes: &[Node],
    kind: WitnessKind,
    obstacles: &[BoxRegion],
    options: &PlanOptions,
) -> Result<Segments, PlanError> {
    let visit_box = |n: &Node| {
        (n.visit && kind == WitnessKind::Visits)
            .then(|| BoxRegion::new(n.cell.lo.clone(), n.cell.hi.clone()))
    };
    let mut waypoints = vec![Waypoint {
        point: nodes[0].point.clone(),
        visit: nodes[0].visit,
        visit_box: visit_box(&nodes[0]),
    }];
    let mut certificates = Vec::new();
    let mut i = 0;
    while i + 1 < nodes.len() {
        let mut j = i + 1;
        if kind == WitnessKind::Visits {
            let mut k = i + 1;
            while k + 1 < nodes.len() && !nodes[k].visit {
                k += 1;
                if certify::misses_all(
                    &nodes[i].point,
                    &nodes[k].point,
                    obstacles,
                    options.clearance,
                ) {
                    j = k;
                }
            }
        }
        let certificate = if j == i + 1 {
            certify::in_cells(
                &nodes[i].point,
                &nodes[i].cell,
                &nodes[j].point,
                &nodes[j].cell,
            )
            .or_else(|| {
                certify::misses_all(&nodes[i].point, &nodes[j].point, obstacles, 0.0)
                    .then_some(SegmentCertificate::MissesObstacles)
            })
        } else {
            Some(SegmentCertificate::MissesObstacles)
        };
        let Some(certificate) = certificate else {
            return Err(PlanError::Uncertified(certificates.len()));
        };
        certificates.push(certificate);
        waypoints.push(Waypoint {
            point: nodes[j].point.clone(),
            visit: nodes[j].visit,
            visit_box: visit_box(&nodes[j]),
        });
        i = j;
    }
    Ok((waypoints, certificates))
}
