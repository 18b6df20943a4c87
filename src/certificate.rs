//! The evidence file of `check --certificate`: the answer with its witness or
//! refutation, and the formula it is for; read back by `verify`. The
//! evidence types live here, not in `product` which makes them, so that
//! `verify` reads them without importing the decision procedure.

use serde::{Deserialize, Serialize};

use crate::abstraction::Cell;
use crate::geometry::BoxRegion;
use crate::product::Realizability;
use crate::spec::Problem;

/// A lasso of free cells: `prefix` from the start, then `cycle` forever.
/// Consecutive cells (and the last of the cycle with its first) are adjacent:
/// one meets the closure of the other.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Witness {
    /// How the word of the lasso is read.
    pub kind: WitnessKind,
    /// Cells from the start's cell on.
    pub prefix: Vec<Cell>,
    /// Cells repeated forever.
    pub cycle: Vec<Cell>,
    /// Positions (in `prefix` then `cycle`) of the cells where a region is
    /// visited: each lies inside the region it visits.
    #[serde(default)]
    pub visits: Vec<usize>,
    /// The lasso of a world of polygons (kind `plane`), whose cells are not
    /// boxes; `prefix` and `cycle` are empty then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plane: Option<Box<PlaneLasso>>,
    /// The lasso of a world of polytopes outside the plane (kind
    /// `polyline`), a polyline of exact points; `prefix` and `cycle` are
    /// empty then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polyline: Option<Box<PolylineLasso>>,
    /// Another lasso through the same regions, for synthesis to run when it
    /// sees every goal sooner: the one with a visit of its own per goal,
    /// when this one makes goals share visits (one stop fewer, but a
    /// smaller target); otherwise one in another order. Which is faster
    /// depends on the motion. Not part of the evidence.
    #[serde(skip)]
    pub alternative: Option<Box<Witness>>,
    /// This lasso with its legs crossing their passages towards their
    /// visits, when that differs: no longer by the largest-axis distance
    /// (the time of a first-order chain), but through other cells, which a
    /// chain of higher order may pass faster or slower. Synthesis runs it
    /// when it sees every goal sooner. Not part of the evidence.
    #[serde(skip)]
    pub crossing_toward: Option<Box<Witness>>,
    /// This lasso with its recurring visits in other orders, ranked best
    /// by what stopping costs a chain of order two or three (see
    /// `product::stopping`). Synthesis runs one when it sees every goal
    /// sooner. Not part of the evidence.
    #[serde(skip)]
    pub reordered: Vec<Witness>,
}

impl Witness {
    /// An empty witness of this kind, for the constructors to fill.
    fn of_kind(kind: WitnessKind) -> Witness {
        Witness {
            kind,
            prefix: Vec::new(),
            cycle: Vec::new(),
            visits: Vec::new(),
            plane: None,
            polyline: None,
            alternative: None,
            crossing_toward: None,
            reordered: Vec::new(),
        }
    }

    /// A lasso of box cells, each inside or outside every region.
    pub fn of_cells(prefix: Vec<Cell>, cycle: Vec<Cell>) -> Witness {
        Witness {
            prefix,
            cycle,
            ..Witness::of_kind(WitnessKind::Cells)
        }
    }

    /// A lasso of box cells for a reach-or-recur formula, with the
    /// positions of its visits.
    pub fn of_visits(prefix: Vec<Cell>, cycle: Vec<Cell>, visits: Vec<usize>) -> Witness {
        Witness {
            prefix,
            cycle,
            visits,
            ..Witness::of_kind(WitnessKind::Visits)
        }
    }

    /// A lasso of plane cells with exact vertices.
    pub fn of_plane(prefix: Vec<ExactCell>, cycle: Vec<ExactCell>) -> Witness {
        Witness {
            plane: Some(Box::new(PlaneLasso { prefix, cycle })),
            ..Witness::of_kind(WitnessKind::Plane)
        }
    }

    /// A polyline lasso of points.
    pub fn of_polyline(prefix: Vec<Vec<f64>>, cycle: Vec<Vec<f64>>) -> Witness {
        Witness {
            polyline: Some(Box::new(PolylineLasso { prefix, cycle })),
            ..Witness::of_kind(WitnessKind::Polyline)
        }
    }

    /// A point of each cell of the lasso, in floating point (a box's
    /// centre, a plane cell's vertex mean, a polyline's point), prefix first.
    pub fn cell_points(&self) -> Vec<Vec<f64>> {
        let boxes = self.prefix.iter().chain(&self.cycle).map(Cell::center);
        let plane = self
            .plane
            .iter()
            .flat_map(|p| p.prefix.iter().chain(&p.cycle))
            .map(|c| match c.approx_vertices() {
                Some(v) if !v.is_empty() => (0..2)
                    .map(|k| v.iter().map(|p| p[k]).sum::<f64>() / v.len() as f64)
                    .collect(),
                _ => vec![f64::NAN; 2],
            });
        let points = self
            .polyline
            .iter()
            .flat_map(|p| p.prefix.iter().chain(&p.cycle))
            .cloned();
        boxes.chain(plane).chain(points).collect()
    }

    /// Cells in the lasso (prefix and cycle).
    pub fn cell_count(&self) -> usize {
        self.prefix.len()
            + self.cycle.len()
            + self
                .plane
                .as_ref()
                .map_or(0, |p| p.prefix.len() + p.cycle.len())
            + self
                .polyline
                .as_ref()
                .map_or(0, |p| p.prefix.len() + p.cycle.len())
    }
}

/// A lasso of free convex cells in the plane, with exact vertices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaneLasso {
    /// Cells from the start's cell on.
    pub prefix: Vec<ExactCell>,
    /// Cells repeated forever.
    pub cycle: Vec<ExactCell>,
}

/// The relative interior of the convex hull of `vertices`: a point, an
/// open segment or an open convex polygon (vertices counter-clockwise).
/// Coordinates are exact rationals written `p/q` (or `p`) in decimal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactCell {
    /// The vertices.
    pub vertices: Vec<[String; 2]>,
}

impl ExactCell {
    /// The vertices in floating point; `None` when one is not a rational.
    pub fn approx_vertices(&self) -> Option<Vec<[f64; 2]>> {
        let read = |s: &str| s.parse::<crate::exact::Frac>().ok().map(|v| v.to_f64());
        self.vertices
            .iter()
            .map(|[x, y]| Some([read(x)?, read(y)?]))
            .collect()
    }

    /// The cell with these exact vertices.
    pub fn new(vertices: &[crate::abstraction::plane::Point]) -> ExactCell {
        ExactCell {
            vertices: vertices
                .iter()
                .map(|[x, y]| [x.to_string(), y.to_string()])
                .collect(),
        }
    }
}

/// How to read the word of a witness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WitnessKind {
    /// Every cell lies inside or outside each region: the word is the cells' labels.
    Cells,
    /// A reach-or-recur formula: each cell's letter is the set of regions that
    /// contain it, a lower bound of what the path sees there; such formulas
    /// are monotone and insensitive to inserted letters.
    Visits,
    /// Cells of a world of polygons in the plane (`Witness::plane`), each
    /// inside or outside every region: the word is the cells' labels.
    Plane,
    /// Points of a world of polytopes (`Witness::polyline`): the word is
    /// read along the straight segments between them.
    Polyline,
}

/// A lasso of points: the run goes straight from `prefix[0]` (the start)
/// through each point in turn, then around `cycle` (back to its first point)
/// forever. Every number is read as the binary fraction it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolylineLasso {
    /// Points from the start.
    pub prefix: Vec<Vec<f64>>,
    /// Points repeated forever.
    pub cycle: Vec<Vec<f64>>,
}

/// Why no run exists, with what proves it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Refutation {
    /// The start position is outside Y.
    StartOutsideWorkspace,
    /// The start position lies in this (closed) obstacle.
    StartInObstacle {
        /// The obstacle.
        obstacle: String,
    },
    /// The region misses Y.
    GoalOutsideWorkspace {
        /// The region.
        goal: String,
    },
    /// The region's part in Y lies inside the union of these obstacles.
    GoalCovered {
        /// The region.
        goal: String,
        /// The obstacles that meet it.
        obstacles: Vec<String>,
    },
    /// The region has free points, none connected to the start.
    GoalUnreachable {
        /// The region.
        goal: String,
        /// Obstacles that touch the start's component.
        obstacles: Vec<String>,
        /// Whether the component touches the boundary of Y.
        boundary: bool,
        /// The open cells of the start's component (closed under free passages).
        component: Vec<Cell>,
    },
    /// A formula asks for an obstacle, which is never visited.
    ObstacleRequired {
        /// The obstacle.
        obstacle: String,
    },
    /// A timed conjunct needs a region sooner than any run can get there.
    /// From rest with |u_j| <= umax_j, axis j moves at most umax_j t^r / r!
    /// by time t, so until `by` the position stays in `reach`; inside it,
    /// `certificate` refutes the untimed task the conjunct needs by then.
    DeadlineUnreachable {
        /// The timed conjunct, as the spec language writes it.
        constraint: String,
        /// The time by which it needs its region (seconds).
        by: f64,
        /// A box holding every position reachable by then, inside Y.
        reach: BoxRegion,
        /// The refutation of the untimed task in the world cut to `reach`.
        certificate: Box<Certificate>,
    },
    /// The workspace (a box) bisected by `tree` into closed boxes: no path
    /// through the boxes that no obstacle covers, reading in each box any
    /// label its relations to the regions allow, satisfies the formula.
    /// Every trajectory in the free space is such a path, so none does.
    Cover {
        /// Leaves of the tree.
        leaves: usize,
        /// The bisections, in preorder.
        tree: Vec<crate::abstraction::refine::TreeStep>,
    },
    /// No accepting cycle among the product states reachable from the start.
    NoAcceptingCycle {
        /// Reachable product states.
        states: usize,
        /// Free cells among them.
        cells: usize,
    },
}

/// The word of an answer, without its evidence: what `check` prints on its
/// first line and the exit status it ends with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum Verdict {
    /// Proven realizable.
    Realizable,
    /// Proven unrealizable.
    Unrealizable,
    /// Not decided.
    Unknown,
}

impl Verdict {
    /// `REALIZABLE`, `UNREALIZABLE` or `UNKNOWN`.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Realizable => "REALIZABLE",
            Verdict::Unrealizable => "UNREALIZABLE",
            Verdict::Unknown => "UNKNOWN",
        }
    }

    /// The exit status (reactive synthesis competition convention): 10, 20, 30.
    pub fn exit_code(self) -> i32 {
        match self {
            Verdict::Realizable => 10,
            Verdict::Unrealizable => 20,
            Verdict::Unknown => 30,
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

/// The version of the certificate format.
pub const CERTIFICATE_VERSION: u32 = 1;

/// A decided answer with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Format version ([`CERTIFICATE_VERSION`]).
    pub version: u32,
    /// The answer.
    pub verdict: Verdict,
    /// The formula decided, in Spot syntax.
    pub formula: String,
    /// The lasso of cells, for a realizable answer.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub witness: Option<Witness>,
    /// The refutation, for an unrealizable answer.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub refutation: Option<Refutation>,
}

impl Certificate {
    /// The certificate of an answer about `problem`.
    pub fn new(problem: &Problem, verdict: &Realizability) -> Certificate {
        let (witness, refutation) = match verdict {
            Realizability::Realizable(w) => (Some(w.clone()), None),
            Realizability::Unrealizable(r) => (None, Some(r.clone())),
            Realizability::Unknown(_) => (None, None),
        };
        Certificate {
            version: CERTIFICATE_VERSION,
            verdict: verdict.verdict(),
            formula: problem.task(),
            witness,
            refutation,
        }
    }
}
