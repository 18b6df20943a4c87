//! Worlds of convex polytopes in any dimension, decided on an adaptive
//! refinement of the workspace (see `abstraction::refine`): after each
//! round of bisection, the product with the inner graph looks for a lasso
//! (a polyline whose word is exact) and the product with the outer graph
//! for a refutation. UNKNOWN when the budget of boxes or time runs out.

use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};
use std::ops::Range;

use super::full::{automaton_of, regions_of, search, Complex};
use super::{DecideOptions, DecisionStats, Realizability, Refutation, UnknownReason, Witness};
use crate::abstraction::refine::{row_sign, RefineWorld, Refinement, Relation, Segments};
use crate::spec::Problem;

/// Boxes beyond which the refinement gives up (UNKNOWN).
pub const MAX_LEAVES: usize = 60_000;

/// Rounds of refinement before the answer is UNKNOWN.
const MAX_ROUNDS: usize = 80;

/// Regions one box may lie across: its outer nodes are one per subset.
const MAX_ACROSS: usize = 10;

/// The inner graph: the start, then free leaves standing for their centres.
struct PointGraph {
    points: Vec<Vec<f64>>,
    labels: Vec<Vec<usize>>,
    adjacency: Vec<Vec<usize>>,
    cost: Vec<u64>,
    /// The shared point an edge passes through (none from the start).
    via: HashMap<(usize, usize), Vec<f64>>,
}

impl Complex for PointGraph {
    fn label(&self, c: usize) -> &[usize] {
        &self.labels[c]
    }
    fn neighbours(&self, c: usize) -> Vec<usize> {
        self.adjacency[c].clone()
    }
    fn cost(&self, c: usize) -> u64 {
        self.cost[c]
    }
}

/// The regions a leaf lies inside and those it lies across.
fn split_relations(relations: &[Relation]) -> (Vec<usize>, Vec<usize>) {
    let pick = |want: Relation| {
        (0..relations.len())
            .filter(|&r| relations[r] == want)
            .collect::<Vec<usize>>()
    };
    (pick(Relation::Inside), pick(Relation::Across))
}

/// Whether the point lies on no boundary of the regions it may be across:
/// its label then survives a rounding of the run near it.
fn clear_of_boundaries(world: &RefineWorld, y: &[f64], across: &[usize]) -> bool {
    across.iter().all(|&r| {
        let p = &world.regions[r].1;
        let signs: Vec<Ordering> =
            p.h.iter()
                .zip(&p.k)
                .map(|(row, &k)| row_sign(row, y, k))
                .collect();
        signs.contains(&Ordering::Greater) || !signs.contains(&Ordering::Equal)
    })
}

/// A leaf's centre and its label.
type Centre = (Vec<f64>, Vec<usize>);

/// What the inner graph learnt of leaves and steps, kept across rounds
/// (a leaf, once made, never changes; a split one is no longer asked for).
#[derive(Default)]
struct InnerCache {
    /// A leaf's centre and label, or `None` when the centre lies on a boundary.
    centres: HashMap<usize, Option<Centre>>,
    /// For two leaves (lower id first), the shared point of a clean step.
    steps: HashMap<(usize, usize), Option<Vec<f64>>>,
}

/// A clean step reads the two ends' letters only.
fn clean(word: &[Vec<usize>], from: &[usize], to: &[usize]) -> bool {
    match word {
        [only] => only == from && only == to,
        [a, b] => a == from && b == to,
        _ => false,
    }
}

/// The shared point of a clean step from leaf `a`'s centre to leaf `b`'s.
fn step(
    tree: &Refinement,
    segments: &Segments,
    (a, from): (usize, &Centre),
    (b, to): (usize, &Centre),
) -> Option<Vec<f64>> {
    let (la, lb) = (tree.leaf(a), tree.leaf(b));
    let shared: Vec<f64> = (0..la.lo.len())
        .map(|j| {
            let (lo, hi) = (la.lo[j].max(lb.lo[j]), la.hi[j].min(lb.hi[j]));
            lo + (hi - lo) / 2.0
        })
        .collect();
    let (inside_a, across_a) = split_relations(la.regions);
    let (inside_b, across_b) = split_relations(lb.regions);
    let mut word = segments.word(&from.0, &shared, &across_a, &inside_a);
    for letter in segments.word(&shared, &to.0, &across_b, &inside_b) {
        if word.last() != Some(&letter) {
            word.push(letter);
        }
    }
    clean(&word, &from.1, &to.1).then_some(shared)
}

fn inner_graph(
    world: &RefineWorld,
    tree: &Refinement,
    segments: &Segments,
    start: &[f64],
    span: f64,
    cache: &mut InnerCache,
) -> PointGraph {
    let mut graph = PointGraph {
        points: vec![start.to_vec()],
        labels: vec![world.label(start)],
        adjacency: vec![Vec::new()],
        cost: vec![1],
        via: HashMap::new(),
    };
    let mut node_of: HashMap<usize, usize> = HashMap::new();
    let mut leaf_of: Vec<usize> = vec![usize::MAX];
    for leaf in tree.leaves().filter(|l| l.free) {
        let centre = cache.centres.entry(leaf.id).or_insert_with(|| {
            let c = leaf.center();
            let (_, across) = split_relations(leaf.regions);
            clear_of_boundaries(world, &c, &across).then(|| {
                let label = world.label(&c);
                (c, label)
            })
        });
        let Some((c, label)) = centre else {
            continue;
        };
        let diameter = (0..c.len())
            .map(|j| leaf.hi[j] - leaf.lo[j])
            .fold(0.0, f64::max);
        node_of.insert(leaf.id, graph.points.len());
        leaf_of.push(leaf.id);
        graph.labels.push(label.clone());
        graph.points.push(c.clone());
        graph.adjacency.push(Vec::new());
        // Entering a leaf costs about the way through it, so lassos are
        // short in space and not only in leaves.
        graph
            .cost
            .push(1 + (10_000.0 * diameter / span).min(10_000.0) as u64);
    }
    for leaf in tree.meeting(start, start) {
        let Some(&a) = node_of.get(&leaf) else {
            continue;
        };
        let (inside, across) = split_relations(tree.leaf(leaf).regions);
        let word = segments.word(start, &graph.points[a], &across, &inside);
        if clean(&word, &graph.labels[0], &graph.labels[a]) {
            graph.adjacency[0].push(a);
        }
    }
    graph.adjacency[0].sort_unstable();
    for (a, &leaf_a) in leaf_of.iter().enumerate().skip(1) {
        let la = tree.leaf(leaf_a);
        for leaf_b in tree.meeting(la.lo, la.hi) {
            let Some(&b) = node_of.get(&leaf_b).filter(|_| leaf_b > leaf_a) else {
                continue;
            };
            let centre = |leaf: usize| cache.centres[&leaf].as_ref().expect("a node's centre");
            let (from, to) = (centre(leaf_a), centre(leaf_b));
            let shared = cache
                .steps
                .entry((leaf_a, leaf_b))
                .or_insert_with(|| step(tree, segments, (leaf_a, from), (leaf_b, to)));
            if let Some(shared) = shared {
                graph.adjacency[a].push(b);
                graph.adjacency[b].push(a);
                graph.via.insert((a, b), shared.clone());
                graph.via.insert((b, a), shared.clone());
            }
        }
    }
    graph
}

/// The outer graph: each uncovered leaf once per label its relations allow.
struct CoverGraph<'a> {
    tree: &'a Refinement,
    labels: Vec<Vec<usize>>,
    nodes_of: HashMap<usize, Range<usize>>,
    leaf_of: Vec<usize>,
}

impl Complex for CoverGraph<'_> {
    fn label(&self, c: usize) -> &[usize] {
        &self.labels[c]
    }
    fn neighbours(&self, c: usize) -> Vec<usize> {
        let leaf = self.tree.leaf(self.leaf_of[c]);
        self.tree
            .meeting(leaf.lo, leaf.hi)
            .into_iter()
            .filter_map(|l| self.nodes_of.get(&l))
            .flat_map(|r| r.clone())
            .filter(|&n| n != c)
            .collect()
    }
    fn cost(&self, _: usize) -> u64 {
        1
    }
}

impl CoverGraph<'_> {
    /// The uncovered leaves a path of meeting leaves reaches from `start`.
    fn reachable_leaves(&self, start: usize) -> HashSet<usize> {
        let mut seen = HashSet::from([start]);
        let mut stack = vec![start];
        while let Some(leaf) = stack.pop() {
            let l = self.tree.leaf(leaf);
            for next in self.tree.meeting(l.lo, l.hi) {
                if self.nodes_of.contains_key(&next) && seen.insert(next) {
                    stack.push(next);
                }
            }
        }
        seen
    }
}

fn cover_graph(tree: &Refinement) -> Option<CoverGraph<'_>> {
    let mut graph = CoverGraph {
        tree,
        labels: Vec::new(),
        nodes_of: HashMap::new(),
        leaf_of: Vec::new(),
    };
    for leaf in tree.leaves().filter(|l| !l.covered) {
        let (inside, across) = split_relations(leaf.regions);
        if across.len() > MAX_ACROSS {
            return None;
        }
        let first = graph.labels.len();
        for subset in 0..1u32 << across.len() {
            let mut label = inside.clone();
            label.extend(
                (0..across.len())
                    .filter(|&i| subset >> i & 1 == 1)
                    .map(|i| across[i]),
            );
            label.sort_unstable();
            graph.labels.push(label);
            graph.leaf_of.push(leaf.id);
        }
        graph.nodes_of.insert(leaf.id, first..graph.labels.len());
    }
    Some(graph)
}

/// Decides a world of polytopes with a box workspace on its refinement.
pub(super) fn decide(
    problem: &Problem,
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Realizability {
    let Some(world) = RefineWorld::of(problem) else {
        return Realizability::Unknown(UnknownReason::Unsupported(
            "the workspace is not a box; worlds of polytopes are decided only in a box workspace (or among polygons in the plane)".into(),
        ));
    };
    let automaton = match automaton_of(problem, options, stats) {
        Ok(a) => a,
        Err(why) => return Realizability::Unknown(UnknownReason::Limit(why)),
    };
    let region_of = regions_of(&automaton, &world.regions);
    let segments = Segments::of(&world);
    let start = problem.start();
    let y = &world.workspace;
    let span = (0..y.dims())
        .map(|j| y.hi[j] - y.lo[j])
        .fold(f64::MIN_POSITIVE, f64::max);
    let max_leaves = options.max_cells.min(MAX_LEAVES);
    let mut tree = Refinement::new(&world);
    let mut cache = InnerCache::default();
    let mut rounds = 0;
    let limit = |why: String| Realizability::Unknown(UnknownReason::Limit(why));
    loop {
        if let Some(reached) = crate::limits::exceeded(options.deadline) {
            return limit(crate::abstraction::AbstractionError::from(reached).to_string());
        }
        stats.cells = tree.leaf_count();
        let inner = inner_graph(&world, &tree, &segments, start, span, &mut cache);
        match search(&automaton, &inner, &region_of, 0, options, stats) {
            Ok(Ok((prefix, cycle))) => {
                let (prefix, cycle) = polyline(&inner, &prefix, &cycle);
                return Realizability::Realizable(Witness::of_polyline(prefix, cycle));
            }
            Ok(Err(_)) => {}
            Err(e) => return limit(e.to_string()),
        }
        let Some(outer) = cover_graph(&tree) else {
            return Realizability::Unknown(UnknownReason::Unsupported(format!(
                "a box of the refinement lies across more than {MAX_ACROSS} regions"
            )));
        };
        let start_leaf = tree.locate(start);
        let start_label = world.label(start);
        let start_node = outer
            .nodes_of
            .get(&start_leaf)
            .and_then(|r| r.clone().find(|&n| outer.labels[n] == start_label));
        let Some(start_node) = start_node else {
            return Realizability::Unknown(UnknownReason::Internal(
                "the start's box of the refinement has no node with the start's label".into(),
            ));
        };
        // The leaves an abstract run passes and those meeting them: a free
        // leaf is split only there, while it lies across a region. (A run
        // touching a goal's face is real, but the inner graph sees it only
        // once a leaf inside the goal beside it exists.)
        let lasso: Vec<usize> =
            match search(&automaton, &outer, &region_of, start_node, options, stats) {
                Ok(Err(_)) => {
                    return Realizability::Unrealizable(Refutation::Cover {
                        leaves: tree.leaf_count(),
                        tree: tree.steps(),
                    })
                }
                Ok(Ok((prefix, cycle))) => prefix
                    .iter()
                    .chain(&cycle)
                    .map(|&n| outer.leaf_of[n])
                    .collect(),
                Err(e) => return limit(e.to_string()),
            };
        rounds += 1;
        if tree.leaf_count() >= max_leaves || rounds > MAX_ROUNDS {
            return limit(format!(
                "the refinement of the workspace reached {} boxes in {} rounds (at most {max_leaves} and {MAX_ROUNDS}) without a proof either way",
                tree.leaf_count(),
                rounds - 1
            ));
        }
        let beside: HashSet<usize> = lasso
            .iter()
            .flat_map(|&l| {
                let l = tree.leaf(l);
                tree.meeting(l.lo, l.hi)
            })
            .collect();
        let reachable = outer.reachable_leaves(start_leaf);
        // Every obstacle boundary an abstract run can reach is split; free
        // leaves only beside the run.
        let wanted = |l: &crate::abstraction::refine::LeafView| {
            reachable.contains(&l.id) && (!l.free || beside.contains(&l.id))
        };
        let split = tree.refine(&world, wanted);
        if split == 0 {
            return limit(format!(
                "the refinement of the workspace into {} boxes cannot be bisected further in floating point, and proves nothing",
                tree.leaf_count()
            ));
        }
    }
}

/// The polyline of an inner lasso: each node's point, with the shared
/// point of each step between leaves. The cycle's last step returns to its
/// first point.
fn polyline(
    graph: &PointGraph,
    prefix: &[usize],
    cycle: &[usize],
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let walk = |nodes: &[usize], out: &mut Vec<Vec<f64>>| {
        for (k, &n) in nodes.iter().enumerate() {
            if k > 0 {
                if let Some(via) = graph.via.get(&(nodes[k - 1], n)) {
                    out.push(via.clone());
                }
            }
            out.push(graph.points[n].clone());
        }
    };
    // The prefix ends at the cycle's first node: its point opens the cycle.
    let mut to_cycle = prefix.to_vec();
    if to_cycle.last() != cycle.first() {
        to_cycle.push(cycle[0]);
    }
    let mut head = Vec::new();
    walk(&to_cycle, &mut head);
    head.pop();
    let mut closed: Vec<usize> = cycle.to_vec();
    closed.push(cycle[0]);
    let mut around = Vec::new();
    walk(&closed, &mut around);
    around.pop();
    if head.is_empty() {
        // The cycle begins at the start (which may stay put): the prefix is
        // the start alone.
        head.push(around[0].clone());
    }
    (head, around)
}
