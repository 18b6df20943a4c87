//! The full product of the automaton with cells of every dimension, its
//! emptiness check (iterative Tarjan) and lasso extraction.

use std::collections::HashMap;

use super::{DecideOptions, DecisionStats, Realizability, Refutation, Witness};
use crate::abstraction::plane::{decompose_plane, PlaneComplex, PlaneError, PlaneWorld};
use crate::abstraction::{decompose, AbstractionError, CellComplex, DecomposeOptions, Mode};
use crate::automaton::{translate_limited, Automaton, Marks, TranslateLimits};
use crate::certificate::ExactCell;
use crate::geometry::BoxRegion;
use crate::scc::{tarjan, Graph};
use crate::spec::Problem;

/// Product states `(cell, automaton state)` and their edges, explored from the start.
struct Product {
    states: Vec<(usize, usize)>,
    edges: Vec<Vec<(usize, Marks)>>,
}

/// What the product reads of a decomposition.
pub(super) trait Complex {
    /// Indices of the regions holding cell `c`.
    fn label(&self, c: usize) -> &[usize];
    /// The free cells adjacent to `c`.
    fn neighbours(&self, c: usize) -> Vec<usize>;
    /// The cost of entering `c`: more the lower its dimension (a trajectory
    /// that must stay on a face is fragile under rounding).
    fn cost(&self, c: usize) -> u64;
    /// Whether `c` has less than full dimension (none has, unless said).
    fn is_face(&self, _c: usize) -> bool {
        false
    }
    /// A neighbour of higher dimension with `c`'s label whose closure holds
    /// `c`, the highest such.
    fn deeper_twin(&self, _c: usize) -> Option<usize> {
        None
    }
}

/// The box decomposition of Y.
struct Boxes<'a> {
    complex: &'a CellComplex,
    workspace: &'a BoxRegion,
}

impl Complex for Boxes<'_> {
    fn label(&self, c: usize) -> &[usize] {
        &self.complex.cells[c].label
    }

    fn neighbours(&self, c: usize) -> Vec<usize> {
        self.complex.neighbours(c)
    }

    fn cost(&self, c: usize) -> u64 {
        // Faces on the boundary of Y cost more again: moving along such a
        // face is what rounding cannot follow.
        let cell = &self.complex.cells[c].cell;
        let y = self.workspace;
        let d = cell.dims();
        let on_boundary =
            (0..d).any(|j| !cell.is_open(j) && (cell.lo[j] == y.lo[j] || cell.lo[j] == y.hi[j]));
        1 + 1000 * (d - cell.dimension()) as u64 + if on_boundary { 10_000 } else { 0 }
    }

    fn is_face(&self, c: usize) -> bool {
        let cell = &self.complex.cells[c].cell;
        cell.dimension() < cell.dims()
    }

    fn deeper_twin(&self, c: usize) -> Option<usize> {
        let cells = &self.complex.cells;
        let info = &cells[c];
        let closure = info.cell.closure();
        let d = info.cell.dims();
        self.complex
            .neighbours(c)
            .into_iter()
            .filter(|&n| {
                let cell = &cells[n];
                cell.cell.dimension() > info.cell.dimension()
                    && cell.label == info.label
                    && (0..d).all(|j| {
                        cell.cell.lo[j] <= closure.lo[j] && closure.hi[j] <= cell.cell.hi[j]
                    })
            })
            .max_by_key(|&n| cells[n].cell.dimension())
    }
}

impl Complex for PlaneComplex {
    fn label(&self, c: usize) -> &[usize] {
        &self.cells[c].label
    }

    fn neighbours(&self, c: usize) -> Vec<usize> {
        self.neighbours[c].clone()
    }

    fn cost(&self, c: usize) -> u64 {
        // A point where boundaries cross is passed exactly only by a sample
        // landing on it: far dearer than an edge. Open cells cost by size
        // too (up to 100, for the diameter of the whole decomposition), so
        // the lasso is short in the plane and not only in cells.
        let cell = &self.cells[c];
        let size = (100.0 * cell.diameter() / self.diameter().max(f64::MIN_POSITIVE)).min(100.0);
        [100_001, 1001, 1][cell.dimension] + size as u64
    }

    fn is_face(&self, c: usize) -> bool {
        self.cells[c].dimension < 2
    }

    fn deeper_twin(&self, c: usize) -> Option<usize> {
        // Every neighbour of higher dimension holds `c` in its closure.
        let cell = &self.cells[c];
        self.neighbours[c]
            .iter()
            .copied()
            .filter(|&n| {
                self.cells[n].dimension > cell.dimension && self.cells[n].label == cell.label
            })
            .max_by_key(|&n| self.cells[n].dimension)
    }
}

/// An accepting lasso found by [`search`], as cell ids (stuttering removed,
/// faces deepened): prefix, then cycle.
pub(super) type Lasso = (Vec<usize>, Vec<usize>);

/// The automaton of the formula (its size noted in `stats`), or the limit
/// that stopped it.
pub(super) fn automaton_of(
    problem: &Problem,
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Result<Automaton, String> {
    let limits = TranslateLimits {
        deadline: options.deadline,
        max_states: Some(options.max_cells),
    };
    let automaton = translate_limited(&problem.formula, &limits).map_err(|e| e.to_string())?;
    stats.automaton_states = automaton.state_count();
    Ok(automaton)
}

/// The product of `automaton` with `complex` from cell `start`: its
/// accepting lasso, or the refutation that none exists.
pub(super) fn search<C: Complex>(
    automaton: &Automaton,
    complex: &C,
    region_of: &[Option<usize>],
    start: usize,
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Result<Result<Lasso, Refutation>, AbstractionError> {
    let product = explore(automaton, complex, region_of, start, options)?;
    stats.product_states = product.states.len();
    let cost: Vec<u64> = product
        .states
        .iter()
        .map(|&(c, _)| complex.cost(c))
        .collect();
    let Some((prefix, cycle)) = accepting_lasso(&product, automaton.acceptance_sets, &cost) else {
        let mut cells: Vec<usize> = product.states.iter().map(|s| s.0).collect();
        cells.sort_unstable();
        cells.dedup();
        return Ok(Err(Refutation::NoAcceptingCycle {
            states: product.states.len(),
            cells: cells.len(),
        }));
    };
    let cells = |nodes: Vec<usize>| {
        let mut ids: Vec<usize> = nodes.into_iter().map(|n| product.states[n].0).collect();
        ids.dedup();
        deepen(complex, &ids)
    };
    let (prefix, mut cycle) = (cells(prefix), cells(cycle));
    if cycle.len() > 1 && cycle.first() == cycle.last() {
        cycle.pop();
    }
    Ok(Ok((prefix, cycle)))
}

/// Automaton proposition -> labelling region (obstacles are never visited).
pub(super) fn regions_of<T>(automaton: &Automaton, regions: &[(String, T)]) -> Vec<Option<usize>> {
    automaton
        .propositions
        .iter()
        .map(|p| regions.iter().position(|(n, _)| n == p))
        .collect()
}

pub(super) fn decide(
    problem: &Problem,
    workspace: &BoxRegion,
    regions: &[(String, BoxRegion)],
    obstacles: &[(String, BoxRegion)],
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Result<Realizability, AbstractionError> {
    let automaton = match automaton_of(problem, options, stats) {
        Ok(a) => a,
        Err(why) => return Ok(Realizability::Unknown(super::UnknownReason::Limit(why))),
    };
    let region_boxes: Vec<BoxRegion> = regions.iter().map(|(_, b)| b.clone()).collect();
    let obstacle_boxes: Vec<BoxRegion> = obstacles.iter().map(|(_, b)| b.clone()).collect();
    let complex = decompose(
        workspace,
        &region_boxes,
        &obstacle_boxes,
        Mode::Full,
        &DecomposeOptions {
            max_cells: options.max_cells,
            deadline: options.deadline,
        },
    )?;
    stats.cells = complex.len();
    let start = complex.locate(problem.start())[0];
    let region_of = regions_of(&automaton, regions);
    let boxes = Boxes {
        complex: &complex,
        workspace,
    };
    let cells = |ids: Vec<usize>| {
        ids.into_iter()
            .map(|c| complex.cells[c].cell.clone())
            .collect()
    };
    Ok(
        match search(&automaton, &boxes, &region_of, start, options, stats)? {
            Ok((prefix, cycle)) => {
                Realizability::Realizable(Witness::of_cells(cells(prefix), cells(cycle)))
            }
            Err(refutation) => Realizability::Unrealizable(refutation),
        },
    )
}

/// Decides a world of convex polygons in the plane on its exact slab
/// decomposition (see `abstraction::plane`).
pub(super) fn decide_plane(
    problem: &Problem,
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Result<Realizability, PlaneError> {
    let automaton = match automaton_of(problem, options, stats) {
        Ok(a) => a,
        Err(why) => return Ok(Realizability::Unknown(super::UnknownReason::Limit(why))),
    };
    let world = PlaneWorld::of(problem);
    let complex = decompose_plane(&world, options.max_cells, options.deadline)?;
    stats.cells = complex.len();
    // A start outside Y or in an obstacle was refuted before, exactly.
    let start = problem.start();
    let Some(start) = complex
        .locate(&[start[0], start[1]])
        .filter(|&c| complex.cells[c].free)
    else {
        return Ok(Realizability::Unknown(super::UnknownReason::Internal(
            "the start is free by the exact start check but not in a free cell of the plane decomposition".into(),
        )));
    };
    let region_of = regions_of(&automaton, &world.regions);
    let cells = |ids: Vec<usize>| {
        ids.into_iter()
            .map(|c| ExactCell::new(&complex.cells[c].vertices))
            .collect()
    };
    Ok(
        match search(&automaton, &complex, &region_of, start, options, stats)? {
            Ok((prefix, cycle)) => {
                Realizability::Realizable(Witness::of_plane(cells(prefix), cells(cycle)))
            }
            Err(refutation) => Realizability::Unrealizable(refutation),
        },
    )
}

fn explore<C: Complex>(
    automaton: &Automaton,
    complex: &C,
    region_of: &[Option<usize>],
    start: usize,
    options: &DecideOptions,
) -> Result<Product, AbstractionError> {
    let mut product = Product {
        states: vec![(start, automaton.initial)],
        edges: Vec::new(),
    };
    let mut index: HashMap<(usize, usize), usize> =
        HashMap::from([((start, automaton.initial), 0)]);
    let mut neighbours: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut k = 0;
    while k < product.states.len() {
        if k.is_multiple_of(256) {
            if let Some(limit) = crate::limits::exceeded(options.deadline) {
                return Err(limit.into());
            }
        }
        let (cell, q) = product.states[k];
        let label = complex.label(cell);
        let holds = |p: u32| region_of[p as usize].is_some_and(|r| label.contains(&r));
        let moves = neighbours.entry(cell).or_insert_with(|| {
            let mut m = vec![cell];
            m.extend(complex.neighbours(cell));
            m
        });
        let mut out = Vec::new();
        for e in &automaton.edges[q] {
            if !e.guard.eval(holds) {
                continue;
            }
            for &next in moves.iter() {
                let key = (next, e.target);
                let id = *index.entry(key).or_insert_with(|| {
                    product.states.push(key);
                    product.states.len() - 1
                });
                out.push((id, e.marks.clone()));
            }
        }
        if product.states.len() > options.max_cells {
            return Err(AbstractionError::TooManyCells(options.max_cells));
        }
        product.edges.push(out);
        k += 1;
    }
    Ok(product)
}

/// A path from the initial state into an accepting SCC, and a cycle in it that
/// takes every acceptance mark; both as product-state sequences. The cycle
/// starts at the prefix's last state and ends at that state again.
///
/// Entering a state costs more the lower its cell's dimension, so the lasso
/// runs through open cells and uses faces only where the formula needs them
/// (a trajectory that must stay on a face is fragile under rounding).
fn accepting_lasso(
    product: &Product,
    sets: usize,
    cost: &[u64],
) -> Option<(Vec<usize>, Vec<usize>)> {
    let adjacency: Vec<Vec<usize>> = product
        .edges
        .iter()
        .map(|out| out.iter().map(|(w, _)| *w).collect())
        .collect();
    let graph = Graph::from_adjacency(&adjacency);
    let components = tarjan(&graph, [0]);
    let mut covered: Vec<Option<Marks>> = vec![None; components.count];
    for (v, out) in product.edges.iter().enumerate() {
        for (w, marks) in out {
            if components.of[v] == components.of[*w] {
                covered[components.of[v]]
                    .get_or_insert_with(Marks::new)
                    .union_with(marks);
            }
        }
    }
    let accepting = (0..components.count).find(|&c| {
        covered[c]
            .as_ref()
            .is_some_and(|m| (0..sets).all(|s| m.contains(s)))
    })?;
    let inside = |v: usize| components.of[v] == accepting;
    let prefix = if inside(0) {
        vec![0]
    } else {
        cheapest_path(product, 0, cost, |_| true, |w, _| inside(w))?
    };
    let entry = *prefix.last().expect("a path has a node");
    // Take the nearest mark still missing, in turn, inside the component
    // (a nearest-neighbour tour, not the marks' order), then return to the
    // entry. Only the marks of the edge that ends each path are counted:
    // parallel edges are different runs of the automaton on the same word.
    let mut cycle = vec![entry];
    let mut here = entry;
    let mut missing: Vec<usize> = (0..sets).collect();
    while !missing.is_empty() {
        let takes = |marks: &Marks| missing.iter().filter(|&&s| marks.contains(s)).count();
        let path = cheapest_path(product, here, cost, inside, |_, marks| takes(marks) > 0)?;
        let (last, end) = (path[path.len() - 2], path[path.len() - 1]);
        let taken = product.edges[last]
            .iter()
            .filter(|(w, _)| *w == end)
            .map(|(_, marks)| marks)
            .max_by_key(|marks| takes(marks))
            .expect("the path ends on an edge")
            .clone();
        missing.retain(|&s| !taken.contains(s));
        here = end;
        cycle.extend_from_slice(&path[1..]);
    }
    let back = cheapest_path(product, here, cost, inside, |w, _| w == entry)?;
    cycle.extend_from_slice(&back[1..]);
    Some((prefix, cycle))
}

/// The cheapest path of at least one edge from `source` whose last edge
/// satisfies `target`, through states allowed by `allowed`; entering a state
/// costs `cost[state]`. The path lists states, source first.
fn cheapest_path(
    product: &Product,
    source: usize,
    cost: &[u64],
    allowed: impl Fn(usize) -> bool,
    target: impl Fn(usize, &Marks) -> bool,
) -> Option<Vec<usize>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut distance: HashMap<usize, u64> = HashMap::from([(source, 0)]);
    let mut parent: HashMap<usize, usize> = HashMap::new();
    let mut heap = BinaryHeap::from([Reverse((0u64, source))]);
    let mut best: Option<(u64, usize, usize)> = None;
    while let Some(Reverse((d, v))) = heap.pop() {
        if best.is_some_and(|(b, _, _)| d >= b) {
            break;
        }
        if distance.get(&v).is_some_and(|&known| d > known) {
            continue;
        }
        for (w, marks) in &product.edges[v] {
            if !allowed(*w) {
                continue;
            }
            let next = d + cost[*w];
            if target(*w, marks) && best.is_none_or(|(b, _, _)| next < b) {
                best = Some((next, v, *w));
            }
            if distance.get(w).is_none_or(|&known| next < known) {
                distance.insert(*w, next);
                parent.insert(*w, v);
                heap.push(Reverse((next, *w)));
            }
        }
    }
    let (_, last, end) = best?;
    let mut path = vec![end, last];
    let mut at = last;
    while at != source {
        at = parent[&at];
        path.push(at);
    }
    path.reverse();
    Some(path)
}

/// Makes visits robust: after a lower-dimensional cell whose label its
/// neighbours in the lasso lack, go into an adjacent cell of higher dimension
/// with the same label and back. The word changes only by stuttering, so the
/// lasso still satisfies the formula, and the visit no longer hinges on a
/// sample landing exactly on a face.
fn deepen<C: Complex>(complex: &C, ids: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(ids.len());
    for (k, &c) in ids.iter().enumerate() {
        out.push(c);
        if !complex.is_face(c) {
            continue;
        }
        let label = complex.label(c);
        let differs = |other: Option<&usize>| other.is_none_or(|&o| complex.label(o) != label);
        if !(differs(k.checked_sub(1).and_then(|p| ids.get(p))) || differs(ids.get(k + 1))) {
            continue;
        }
        if let Some(n) = complex.deeper_twin(c) {
            out.push(n);
            out.push(c);
        }
    }
    out
}
