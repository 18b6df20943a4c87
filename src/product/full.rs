//! The full product of the automaton with cells of every dimension, its
//! emptiness check (iterative Tarjan) and lasso extraction.

use std::collections::HashMap;

use super::{DecideOptions, DecisionStats, Realizability, Refutation, Witness, WitnessKind};
use crate::abstraction::{decompose, AbstractionError, CellComplex, DecomposeOptions, Mode};
use crate::automaton::{translate_limited, Automaton, Marks, TranslateLimits};
use crate::geometry::BoxRegion;
use crate::scc::{tarjan, Graph};
use crate::spec::Problem;

/// Product states `(cell, automaton state)` and their edges, explored from the start.
struct Product {
    states: Vec<(usize, usize)>,
    edges: Vec<Vec<(usize, Marks)>>,
}

pub(super) fn decide(
    problem: &Problem,
    workspace: &BoxRegion,
    regions: &[(String, BoxRegion)],
    obstacles: &[(String, BoxRegion)],
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Result<Realizability, AbstractionError> {
    let limits = TranslateLimits {
        deadline: options.deadline,
        max_states: Some(options.max_cells),
    };
    let automaton = match translate_limited(&problem.formula, &limits) {
        Ok(a) => a,
        Err(e) => {
            return Ok(Realizability::Unknown(super::UnknownReason::Limit(
                e.to_string(),
            )))
        }
    };
    stats.automaton_states = automaton.state_count();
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
    // Automaton proposition -> labelling region (obstacles are never visited).
    let region_of: Vec<Option<usize>> = automaton
        .propositions
        .iter()
        .map(|p| regions.iter().position(|(n, _)| n == p))
        .collect();
    let start = complex.locate(problem.start())[0];
    let product = explore(&automaton, &complex, &region_of, start, options)?;
    stats.product_states = product.states.len();
    let d = workspace.dims();
    // Faces cost more than open cells, and faces on the boundary of Y more
    // again: moving along such a face is what rounding cannot follow.
    let on_boundary = |c: &crate::abstraction::Cell| {
        (0..d).any(|j| !c.is_open(j) && (c.lo[j] == workspace.lo[j] || c.lo[j] == workspace.hi[j]))
    };
    let cost: Vec<u64> = product
        .states
        .iter()
        .map(|&(c, _)| {
            let cell = &complex.cells[c].cell;
            1 + 1000 * (d - cell.dimension()) as u64 + if on_boundary(cell) { 10_000 } else { 0 }
        })
        .collect();
    match accepting_lasso(&product, automaton.acceptance_sets, &cost) {
        Some((prefix, cycle)) => {
            let cells = |nodes: Vec<usize>| {
                let mut ids: Vec<usize> = nodes.into_iter().map(|n| product.states[n].0).collect();
                ids.dedup();
                deepen(&complex, &ids)
                    .into_iter()
                    .map(|c| complex.cells[c].cell.clone())
                    .collect::<Vec<_>>()
            };
            let (prefix, mut cycle) = (cells(prefix), cells(cycle));
            if cycle.len() > 1 && cycle.first() == cycle.last() {
                cycle.pop();
            }
            Ok(Realizability::Realizable(Witness {
                visits: Vec::new(),
                kind: WitnessKind::Cells,
                prefix,
                cycle,
            }))
        }
        None => {
            let mut cells: Vec<usize> = product.states.iter().map(|s| s.0).collect();
            cells.sort_unstable();
            cells.dedup();
            Ok(Realizability::Unrealizable(Refutation::NoAcceptingCycle {
                states: product.states.len(),
                cells: cells.len(),
            }))
        }
    }
}

fn explore(
    automaton: &Automaton,
    complex: &CellComplex,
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
        let label = &complex.cells[cell].label;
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
    // Take each mark in turn inside the component, then return to the entry.
    let mut cycle = vec![entry];
    let mut here = entry;
    for s in 0..sets {
        let path = cheapest_path(product, here, cost, inside, |_, marks| marks.contains(s))?;
        here = *path.last().expect("a path has a node");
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
fn deepen(complex: &CellComplex, ids: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(ids.len());
    for (k, &c) in ids.iter().enumerate() {
        out.push(c);
        let info = &complex.cells[c];
        let d = info.cell.dims();
        if info.cell.dimension() == d {
            continue;
        }
        let label = &info.label;
        let differs =
            |other: Option<&usize>| other.is_none_or(|&o| complex.cells[o].label != *label);
        if !(differs(k.checked_sub(1).and_then(|p| ids.get(p))) || differs(ids.get(k + 1))) {
            continue;
        }
        let closure = info.cell.closure();
        let deeper = complex
            .neighbours(c)
            .into_iter()
            .filter(|&n| {
                let cell = &complex.cells[n];
                cell.cell.dimension() > info.cell.dimension()
                    && cell.label == *label
                    && (0..d).all(|j| {
                        cell.cell.lo[j] <= closure.lo[j] && closure.hi[j] <= cell.cell.hi[j]
                    })
            })
            .max_by_key(|&n| complex.cells[n].cell.dimension());
        if let Some(n) = deeper {
            out.push(n);
            out.push(c);
        }
    }
    out
}
