//! The exact cell abstraction of a box workspace: an adaptive tree of cells,
//! split only where a region boundary crosses them, with labels, freedom and
//! adjacency; hands a `CellComplex` to `product`.
//!
//! Two decompositions, both exact for what they are used for:
//!
//! * [`Mode::Full`]: cells of every dimension (a split at `c` gives the open
//!   piece below, the face at `c` and the open piece above). Each cell is
//!   inside or outside every region, so it has one label. Two cells are
//!   adjacent when one meets the closure of the other: exactly when a straight
//!   segment can pass from one into the other. Any formula can be decided on it.
//! * [`Mode::Reach`]: open cells only, split by obstacles only. Two free cells
//!   are adjacent through a shared (d-1)-face that some zero-width obstacle may
//!   partly block ("portal"). Connectivity of the free space is exact on it,
//!   because a free point has a free neighbourhood; goals are touched through
//!   exact cover tests. It serves formulas that only ask to reach or recur to
//!   regions, and avoids the 3^d faces of each box in high dimension.
//!
//! ```text
//!   full mode, one obstacle O in Y:      reach mode:
//!   +----+--+----+                       +----+--+----+
//!   |    |  |    |   open cells,         |    |  |    |  open cells only;
//!   +----+--+----+   edges and           +----+--+----+  O's cell is blocked
//!   |    |O |    |   corners: 25 cells   |    |O |    |  9 cells
//!   +----+--+----+   (the 9 in O         +----+--+----+
//!   |    |  |    |   blocked)            |    |  |    |
//!   +----+--+----+                       +----+--+----+
//! ```

mod cell;
pub mod plane;
pub mod refine;

pub use cell::{uncovered_piece, uncovered_point, Cell};

use std::time::Instant;

use crate::geometry::BoxRegion;

/// Which decomposition to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Cells of every dimension, split by all regions.
    Full,
    /// Open cells only, split by obstacles.
    Reach,
}

/// Limits for [`decompose`].
#[derive(Clone, Debug)]
pub struct DecomposeOptions {
    /// Largest number of cells (leaves) before giving up.
    pub max_cells: usize,
    /// Wall-clock deadline.
    pub deadline: Option<Instant>,
}

impl Default for DecomposeOptions {
    fn default() -> Self {
        DecomposeOptions {
            max_cells: 2_000_000,
            deadline: None,
        }
    }
}

/// Why a decomposition stopped before it was complete.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AbstractionError {
    /// More cells than allowed.
    #[error("the cell decomposition needs more than {0} cells (--max-cells)")]
    TooManyCells(usize),
    /// The deadline passed.
    #[error("the time limit was reached while decomposing the workspace")]
    Timeout,
    /// The memory budget was used up.
    #[error("the memory budget of {} MiB (--max-memory) was used up while decomposing the workspace", .0 >> 20)]
    OutOfMemory(usize),
}

impl From<crate::limits::Limit> for AbstractionError {
    fn from(limit: crate::limits::Limit) -> Self {
        match limit {
            crate::limits::Limit::Time => AbstractionError::Timeout,
            crate::limits::Limit::Memory(budget) => AbstractionError::OutOfMemory(budget),
        }
    }
}

/// One leaf of the decomposition.
#[derive(Clone, Debug)]
pub struct CellInfo {
    /// The cell.
    pub cell: Cell,
    /// Whether the cell lies in the workspace and in no obstacle.
    pub free: bool,
    /// Indices of the labelling regions that contain the cell (full mode only).
    pub label: Vec<usize>,
}

#[derive(Clone, Debug)]
enum Node {
    Leaf(usize),
    Split(Vec<usize>),
}

/// A passage between two free cells of a reach-mode decomposition.
#[derive(Clone, Debug)]
pub struct Portal {
    /// The neighbouring cell.
    pub to: usize,
    /// A free piece of the shared face.
    pub piece: Cell,
}

/// The cells of a workspace and the tree that finds them.
#[derive(Clone, Debug)]
pub struct CellComplex {
    /// The decomposition built.
    pub mode: Mode,
    /// The leaves.
    pub cells: Vec<CellInfo>,
    nodes: Vec<(Cell, Node)>,
    obstacles: Vec<BoxRegion>,
    /// Portals of each cell, computed on first use (searches ask repeatedly).
    portal_cache: Vec<std::cell::OnceCell<Vec<Portal>>>,
    /// The deadline passage computations poll.
    deadline: Option<Instant>,
    /// A limit reached while computing passages: every passage list computed
    /// since may be incomplete, so no answer may rest on them.
    limit: std::cell::Cell<Option<crate::limits::Limit>>,
}

/// Decomposes the closed box `workspace` into cells.
///
/// # Arguments
/// * `workspace`: Y.
/// * `regions`: the labelling regions (full mode; ignored in reach mode).
/// * `obstacles`: closed boxes the output must avoid.
///
/// # Returns
/// The complex, or the limit that stopped it.
///
/// # Complexity
/// Proportional to the number of cells, each split choosing among the
/// boundaries of the boxes that meet the cell. Splits happen only where a box
/// boundary crosses a cell, and a cell inside an obstacle is never split.
pub fn decompose(
    workspace: &BoxRegion,
    regions: &[BoxRegion],
    obstacles: &[BoxRegion],
    mode: Mode,
    options: &DecomposeOptions,
) -> Result<CellComplex, AbstractionError> {
    let d = workspace.dims();
    // The root is a padded open box; cells outside Y are blocked. In reach mode
    // the root is the interior of Y (only open cells are kept).
    let root = match mode {
        Mode::Full => Cell {
            lo: (0..d).map(|j| workspace.lo[j] - 1.0).collect(),
            hi: (0..d).map(|j| workspace.hi[j] + 1.0).collect(),
        },
        Mode::Reach => Cell::open_interior(workspace),
    };
    let mut complex = CellComplex {
        mode,
        cells: Vec::new(),
        nodes: Vec::new(),
        obstacles: obstacles.to_vec(),
        portal_cache: Vec::new(),
        deadline: options.deadline,
        limit: std::cell::Cell::new(None),
    };
    // Each pending node carries the indices of boxes that still meet it:
    // 0 is Y, then obstacles, then regions.
    let boxes: Vec<&BoxRegion> = std::iter::once(workspace)
        .chain(obstacles)
        .chain(if mode == Mode::Full { regions } else { &[] })
        .collect();
    let obstacle_range = 1..1 + obstacles.len();
    complex.nodes.push((root, Node::Split(Vec::new())));
    let mut pending: Vec<(usize, Vec<usize>)> = vec![(0, (0..boxes.len()).collect())];
    let mut steps = 0usize;
    while let Some((node, candidates)) = pending.pop() {
        steps += 1;
        if steps.is_multiple_of(128) {
            if let Some(limit) = crate::limits::exceeded(options.deadline) {
                return Err(limit.into());
            }
        }
        let cell = complex.nodes[node].0.clone();
        let meeting: Vec<usize> = candidates
            .into_iter()
            .filter(|&b| cell.meets(boxes[b]))
            .collect();
        let outside = mode == Mode::Full && !cell.meets(workspace);
        let blocked = outside
            || meeting
                .iter()
                .any(|&b| obstacle_range.contains(&b) && cell.inside(boxes[b]));
        let crossing = if blocked {
            None
        } else {
            let near: Vec<&BoxRegion> = meeting.iter().map(|&b| boxes[b]).collect();
            best_crossing(&cell, &near)
        };
        match crossing {
            None => {
                let free = !blocked && cell.inside(workspace);
                let label = if free {
                    meeting
                        .iter()
                        .filter(|&&b| b > obstacles.len())
                        .map(|&b| b - 1 - obstacles.len())
                        .collect()
                } else {
                    Vec::new()
                };
                complex.cells.push(CellInfo { cell, free, label });
                if complex.cells.len() > options.max_cells {
                    return Err(AbstractionError::TooManyCells(options.max_cells));
                }
                complex.nodes[node].1 = Node::Leaf(complex.cells.len() - 1);
            }
            Some((j, c)) => {
                let [below, at, above] = cell.split(j, c);
                let pieces = match mode {
                    Mode::Full => vec![below, at, above],
                    Mode::Reach => vec![below, above],
                };
                let mut children = Vec::new();
                for piece in pieces {
                    complex.nodes.push((piece, Node::Split(Vec::new())));
                    let child = complex.nodes.len() - 1;
                    children.push(child);
                    pending.push((child, meeting.clone()));
                }
                complex.nodes[node].1 = Node::Split(children);
            }
        }
    }
    complex.portal_cache = vec![std::cell::OnceCell::new(); complex.cells.len()];
    Ok(complex)
}

/// The split to make among the boundaries that cross the cell: the one that
/// cuts the fewest other boxes (each cut box is split again in both pieces),
/// then the one nearest the middle of its axis.
///
/// # Complexity
/// O(n log n) per axis for n boxes: cuts are counted by binary search in the
/// sorted bounds, `#(lo < c) - #(hi <= c) + #(lo = hi = c)`.
fn best_crossing(cell: &Cell, boxes: &[&BoxRegion]) -> Option<(usize, f64)> {
    let mut best: Option<((usize, f64), usize, f64)> = None;
    for j in 0..cell.dims() {
        if !cell.is_open(j) {
            continue;
        }
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v
        };
        let los = sorted(boxes.iter().map(|b| b.lo[j]).collect());
        let his = sorted(boxes.iter().map(|b| b.hi[j]).collect());
        let points = sorted(
            boxes
                .iter()
                .filter(|b| b.lo[j] == b.hi[j])
                .map(|b| b.lo[j])
                .collect(),
        );
        let below = |v: &[f64], c: f64| v.partition_point(|&x| x < c);
        let at_most = |v: &[f64], c: f64| v.partition_point(|&x| x <= c);
        let mid = cell.lo[j] + (cell.hi[j] - cell.lo[j]) / 2.0;
        for c in los.iter().chain(&his).copied() {
            if !(cell.lo[j] < c && c < cell.hi[j]) {
                continue;
            }
            let cuts =
                below(&los, c) + (at_most(&points, c) - below(&points, c)) - at_most(&his, c);
            let off_centre = ((c - mid) / (cell.hi[j] - cell.lo[j])).abs();
            if best.is_none_or(|(_, k, o)| (cuts, off_centre) < (k, o)) {
                best = Some(((j, c), cuts, off_centre));
            }
        }
    }
    best.map(|(split, _, _)| split)
}

fn closed_boxes_meet(a: &Cell, b: &Cell) -> bool {
    (0..a.dims()).all(|j| a.lo[j] <= b.hi[j] && b.lo[j] <= a.hi[j])
}

impl CellComplex {
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether there is no cell.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.cells.iter().filter(|c| c.free).count()
    }

    /// The cells whose closure meets the closure of `b`, in tree order.
    pub fn cells_meeting_closed(&self, b: &Cell) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![0];
        while let Some(n) = stack.pop() {
            let (cell, node) = &self.nodes[n];
            if !closed_boxes_meet(cell, b) {
                continue;
            }
            match node {
                Node::Leaf(id) => out.push(*id),
                Node::Split(children) => stack.extend(children.iter().rev()),
            }
        }
        out
    }

    /// The cells whose closure contains the point (in full mode, the first is
    /// the one cell that contains it).
    pub fn locate(&self, y: &[f64]) -> Vec<usize> {
        let point = Cell {
            lo: y.to_vec(),
            hi: y.to_vec(),
        };
        let mut near = self.cells_meeting_closed(&point);
        near.sort_by_key(|&id| !self.cells[id].cell.contains(y));
        near
    }

    /// Free cells adjacent to the free cell `id` in full mode: those that meet
    /// its closure or whose closure it meets. Sorted by index.
    pub fn neighbours(&self, id: usize) -> Vec<usize> {
        let a = &self.cells[id].cell;
        let mut out: Vec<usize> = self
            .cells_meeting_closed(a)
            .into_iter()
            .filter(|&other| {
                other != id && self.cells[other].free && {
                    let b = &self.cells[other].cell;
                    a.meets_closure_of(b) || b.meets_closure_of(a)
                }
            })
            .collect();
        out.sort_unstable();
        out
    }

    /// Passages from the free open cell `id` in reach mode, sorted by target.
    pub fn portals(&self, id: usize) -> &[Portal] {
        self.portal_cache[id].get_or_init(|| self.compute_portals(id))
    }

    /// The limit reached while computing passages, if any: then passage lists
    /// may be incomplete and no answer may be drawn from them.
    pub fn limit_reached(&self) -> Option<crate::limits::Limit> {
        self.limit.get()
    }

    fn compute_portals(&self, id: usize) -> Vec<Portal> {
        let a = &self.cells[id].cell;
        let d = a.dims();
        let mut out = Vec::new();
        for (k, other) in self.cells_meeting_closed(a).into_iter().enumerate() {
            if self.limit.get().is_some() {
                return out;
            }
            if k.is_multiple_of(16) {
                self.limit.set(crate::limits::exceeded(self.deadline));
            }
            if other == id || !self.cells[other].free {
                continue;
            }
            let b = &self.cells[other].cell;
            let Some(axis) = (0..d).find(|&j| a.hi[j] == b.lo[j] || a.lo[j] == b.hi[j]) else {
                continue;
            };
            let overlaps = (0..d).all(|k| k == axis || (a.lo[k] < b.hi[k] && b.lo[k] < a.hi[k]));
            if !overlaps {
                continue;
            }
            let at = if a.hi[axis] == b.lo[axis] {
                a.hi[axis]
            } else {
                a.lo[axis]
            };
            let mut face = Cell {
                lo: (0..d).map(|k| a.lo[k].max(b.lo[k])).collect(),
                hi: (0..d).map(|k| a.hi[k].min(b.hi[k])).collect(),
            };
            face.lo[axis] = at;
            face.hi[axis] = at;
            let walls: Vec<&BoxRegion> = self.obstacles.iter().filter(|o| face.meets(o)).collect();
            if let Some(piece) = uncovered_piece(&face, &walls) {
                out.push(Portal { to: other, piece });
            }
        }
        out.sort_by_key(|p| p.to);
        out
    }

    /// The obstacles whose closed box meets the closure of the cell.
    pub fn obstacles_touching(&self, id: usize) -> Vec<usize> {
        let c = self.cells[id].cell.closure();
        (0..self.obstacles.len())
            .filter(|&o| {
                let b = &self.obstacles[o];
                (0..c.dims()).all(|j| b.lo[j] <= c.hi[j] && c.lo[j] <= b.hi[j])
            })
            .collect()
    }

    /// The obstacles of the decomposition.
    pub fn obstacles(&self) -> &[BoxRegion] {
        &self.obstacles
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(lo: &[f64], hi: &[f64]) -> BoxRegion {
        BoxRegion::new(lo.to_vec(), hi.to_vec())
    }

    #[test]
    fn full_mode_is_adaptive_and_exact() {
        let y = b(&[0.0, 0.0], &[3.0, 3.0]);
        let o = b(&[1.0, 1.0], &[2.0, 2.0]);
        let c = decompose(
            &y,
            &[],
            std::slice::from_ref(&o),
            Mode::Full,
            &DecomposeOptions::default(),
        )
        .unwrap();
        // The full grid would have 49 cells, 40 of them free; the tree merges
        // cells that no boundary crosses.
        assert!(c.free_count() < 40);
        for info in &c.cells {
            assert_eq!(
                info.free,
                !info.cell.meets(&o) && info.cell.inside(&y),
                "{:?}",
                info.cell
            );
        }
        let corner = c.locate(&[1.0, 1.0]);
        assert!(!c.cells[corner[0]].free);
        // Cells of every dimension: the free edge below O is a 1-D cell.
        let edge = c.locate(&[1.5, 1.0 - 1e-9]);
        assert_eq!(c.cells[edge[0]].cell.dimension(), 2);
        let below = c.locate(&[1.5, 0.5])[0];
        assert!(c
            .neighbours(below)
            .iter()
            .any(|&n| c.cells[n].cell.dimension() < 2));
    }

    #[test]
    fn reach_mode_blocks_zero_width_walls_only_where_they_are() {
        let y = b(&[0.0, 0.0], &[2.0, 2.0]);
        let wall = b(&[1.0, 0.0], &[1.0, 1.5]);
        let c = decompose(&y, &[], &[wall], Mode::Reach, &DecomposeOptions::default()).unwrap();
        let left = c.locate(&[0.5, 1.8])[0];
        let portals = c.portals(left);
        assert!(!portals.is_empty());
        for p in portals {
            assert!(
                p.piece.lo[1] >= 1.5 || p.piece.lo[0] != 1.0,
                "{:?}",
                p.piece
            );
        }
    }
}
