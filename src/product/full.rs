//! The full product of the automaton with cells of every dimension, its
//! emptiness check (iterative Tarjan) and lasso extraction.

use std::collections::{HashMap, VecDeque};
use std::time::Instant;

use super::{DecideOptions, DecisionStats, Realizability, Refutation, Witness, WitnessKind};
use crate::abstraction::{decompose, AbstractionError, CellComplex, DecomposeOptions, Mode};
use crate::automaton::{translate, Automaton, Marks};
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
    let automaton = translate(&problem.formula);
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
    match accepting_lasso(&product, automaton.acceptance_sets) {
        Some((prefix, cycle)) => {
            let cells = |nodes: Vec<usize>| {
                let mut out: Vec<_> = nodes
                    .into_iter()
                    .map(|n| complex.cells[product.states[n].0].cell.clone())
                    .collect();
                out.dedup();
                out
            };
            let (prefix, mut cycle) = (cells(prefix), cells(cycle));
            if cycle.len() > 1 && cycle.first() == cycle.last() {
                cycle.pop();
            }
            Ok(Realizability::Realizable(Witness {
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
        if k.is_multiple_of(256) && options.deadline.is_some_and(|t| Instant::now() > t) {
            return Err(AbstractionError::Timeout);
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
fn accepting_lasso(product: &Product, sets: usize) -> Option<(Vec<usize>, Vec<usize>)> {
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
    let prefix = bfs(product, &[0], |_| true, |w, _| inside(w))?;
    let entry = *prefix.last().expect("a path has a node");
    // Take each mark in turn inside the component, then return to the entry.
    let mut cycle = vec![entry];
    let mut here = entry;
    for s in 0..sets {
        let path = bfs(product, &[here], inside, |_, marks| marks.contains(s))?;
        here = *path.last().expect("a path has a node");
        cycle.extend_from_slice(&path[1..]);
    }
    let back = bfs(product, &[here], inside, |w, _| w == entry)?;
    cycle.extend_from_slice(&back[1..]);
    Some((prefix, cycle))
}

/// Shortest path (in edges, at least one when the source is not already a
/// target of an edge) from `sources` whose last edge satisfies `target`,
/// using only states allowed by `allowed`. The path lists states, source first.
fn bfs(
    product: &Product,
    sources: &[usize],
    allowed: impl Fn(usize) -> bool,
    target: impl Fn(usize, &Marks) -> bool,
) -> Option<Vec<usize>> {
    let mut parent: HashMap<usize, usize> = HashMap::new();
    let mut queue: VecDeque<usize> = sources.iter().copied().collect();
    let mut seen: std::collections::HashSet<usize> = sources.iter().copied().collect();
    // The prefix search may end at a source itself.
    if let Some(&s) = sources
        .iter()
        .find(|&&s| target(s, &Marks::new()) && sources.len() == 1 && sources[0] == 0)
    {
        return Some(vec![s]);
    }
    while let Some(v) = queue.pop_front() {
        for (w, marks) in &product.edges[v] {
            if !allowed(*w) {
                continue;
            }
            if target(*w, marks) {
                let mut path = vec![*w, v];
                let mut at = v;
                while let Some(&p) = parent.get(&at) {
                    path.push(p);
                    at = p;
                }
                path.reverse();
                return Some(path);
            }
            if seen.insert(*w) {
                parent.insert(*w, v);
                queue.push_back(*w);
            }
        }
    }
    None
}
