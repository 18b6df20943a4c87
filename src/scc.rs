//! Directed graphs in compressed sparse row form, breadth-first reachability
//! and an iterative Tarjan SCC decomposition; used by `automaton` and `product`.
//!
//! Iterative because petgraph's `tarjan_scc` recurses and overflows the stack
//! near 1e5 nodes.

/// A directed graph on nodes `0..n`, in compressed sparse row form.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    offsets: Vec<usize>,
    targets: Vec<usize>,
}

impl Graph {
    /// Builds the graph from one successor list per node.
    pub fn from_adjacency(adjacency: &[Vec<usize>]) -> Graph {
        let mut offsets = Vec::with_capacity(adjacency.len() + 1);
        let mut targets = Vec::new();
        offsets.push(0);
        for succ in adjacency {
            targets.extend_from_slice(succ);
            offsets.push(targets.len());
        }
        Graph { offsets, targets }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Successors of `v`.
    pub fn successors(&self, v: usize) -> &[usize] {
        &self.targets[self.offsets[v]..self.offsets[v + 1]]
    }
}

/// Strongly connected components: `of[v]` is the component of node `v`.
///
/// Components are numbered in the order Tarjan's algorithm completes them, which
/// is a reverse topological order: edges go from higher to lower or equal numbers.
#[derive(Clone, Debug)]
pub struct Components {
    /// Component index of each node (`usize::MAX` for nodes not visited).
    pub of: Vec<usize>,
    /// Number of components.
    pub count: usize,
}

/// Marks the nodes reachable from `start`.
///
/// # Complexity
/// O(n + e).
pub fn reachable(graph: &Graph, start: usize) -> Vec<bool> {
    let mut seen = vec![false; graph.len()];
    let mut queue = vec![start];
    seen[start] = true;
    while let Some(v) = queue.pop() {
        for &w in graph.successors(v) {
            if !seen[w] {
                seen[w] = true;
                queue.push(w);
            }
        }
    }
    seen
}

/// Tarjan's SCC algorithm without recursion, from the given roots.
///
/// # Complexity
/// O(n + e) time, O(n) extra memory.
///
/// # References
/// R. Tarjan, "Depth-first search and linear graph algorithms", SIAM J. Comput. 1972.
pub fn tarjan(graph: &Graph, roots: impl IntoIterator<Item = usize>) -> Components {
    const UNSEEN: usize = usize::MAX;
    let n = graph.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut of = vec![UNSEEN; n];
    let mut stack = Vec::new();
    let mut frames: Vec<(usize, usize)> = Vec::new();
    let mut next_index = 0;
    let mut count = 0;
    for root in roots {
        if index[root] != UNSEEN {
            continue;
        }
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        frames.push((root, 0));
        while let Some(frame) = frames.last_mut() {
            let (v, k) = *frame;
            let succ = graph.successors(v);
            if k < succ.len() {
                frame.1 += 1;
                let w = succ[k];
                if index[w] == UNSEEN {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    frames.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if low[v] == index[v] {
                loop {
                    let w = stack.pop().expect("v is on the stack");
                    on_stack[w] = false;
                    of[w] = count;
                    if w == v {
                        break;
                    }
                }
                count += 1;
            }
            if let Some(&(parent, _)) = frames.last() {
                low[parent] = low[parent].min(low[v]);
            }
        }
    }
    Components { of, count }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_components_of_a_small_graph() {
        // 0 -> 1 -> 2 -> 0, 2 -> 3, 3 -> 3
        let g = Graph::from_adjacency(&[vec![1], vec![2], vec![0, 3], vec![3]]);
        let c = tarjan(&g, 0..4);
        assert_eq!(c.count, 2);
        assert_eq!(c.of[0], c.of[1]);
        assert_eq!(c.of[1], c.of[2]);
        assert_ne!(c.of[2], c.of[3]);
        assert!(c.of[3] < c.of[0], "reverse topological numbering");
    }

    #[test]
    fn long_paths_do_not_overflow_the_stack() {
        let n = 1_000_000;
        let adjacency: Vec<Vec<usize>> = (0..n)
            .map(|v| if v + 1 < n { vec![v + 1] } else { vec![0] })
            .collect();
        let g = Graph::from_adjacency(&adjacency);
        let c = tarjan(&g, [0]);
        assert_eq!(c.count, 1);
        assert!(reachable(&g, 0).iter().all(|&r| r));
    }
}
