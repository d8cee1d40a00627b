//! The checked graph in compressed form, with per-edge liveness labels, and an
//! iterative (stack-based) Tarjan SCC decomposition of the subgraph of chosen edges.

/// A directed graph over node indices `0..n` (compressed rows) whose edges carry a
/// bitset of labels (bit `k` of edge `e` is `labels[e * stride + k / 64] >> (k % 64)`).
pub(crate) struct Graph {
    /// Edges of node `u` are `offsets[u]..offsets[u + 1]`.
    pub offsets: Vec<usize>,
    /// Edge targets.
    pub targets: Vec<u32>,
    /// Edge labels, `stride` words per edge.
    pub labels: Vec<u64>,
    /// Words per edge label.
    pub stride: usize,
}

impl Graph {
    /// An empty graph whose edge labels hold `n_labels` bits.
    pub fn new(n_labels: usize) -> Graph {
        Graph {
            offsets: vec![0],
            targets: Vec::new(),
            labels: Vec::new(),
            stride: n_labels.div_ceil(64).max(1),
        }
    }

    /// Number of nodes added so far.
    pub fn nodes(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of edges.
    pub fn edges(&self) -> usize {
        self.targets.len()
    }

    /// Starts a fresh label for a new edge to `target` of the node being added, returning
    /// the edge index.
    pub fn push_edge(&mut self, target: u32) -> usize {
        self.targets.push(target);
        self.labels.extend(std::iter::repeat_n(0, self.stride));
        self.targets.len() - 1
    }

    /// Sets label bit `k` of edge `e`.
    pub fn set_label(&mut self, e: usize, k: usize) {
        self.labels[e * self.stride + k / 64] |= 1u64 << (k % 64);
    }

    /// Closes the edge list of the current node.
    pub fn end_node(&mut self) {
        self.offsets.push(self.targets.len());
    }

    /// Label bit `k` of edge `e`.
    pub fn label(&self, e: usize, k: usize) -> bool {
        (self.labels[e * self.stride + k / 64] >> (k % 64)) & 1 == 1
    }

    /// Strongly connected components of the subgraph with the edges `keep` accepts:
    /// a component id per node, and the number of components. Iterative, so deep graphs
    /// do not overflow the stack.
    pub fn tarjan(&self, keep: &dyn Fn(usize) -> bool) -> (Vec<u32>, usize) {
        const NONE: u32 = u32::MAX;
        let n = self.nodes();
        let mut index = vec![NONE; n];
        let mut low = vec![0u32; n];
        let mut on_stack = vec![false; n];
        let mut comp = vec![NONE; n];
        let mut stack: Vec<u32> = Vec::new();
        let mut call: Vec<(u32, usize)> = Vec::new();
        let mut counter = 0u32;
        let mut n_comp = 0usize;
        for root in 0..n {
            if index[root] != NONE {
                continue;
            }
            index[root] = counter;
            low[root] = counter;
            counter += 1;
            stack.push(root as u32);
            on_stack[root] = true;
            call.push((root as u32, self.offsets[root]));
            while let Some(top) = call.last_mut() {
                let v = top.0 as usize;
                if top.1 < self.offsets[v + 1] {
                    let e = top.1;
                    top.1 += 1;
                    if !keep(e) {
                        continue;
                    }
                    let w = self.targets[e] as usize;
                    if index[w] == NONE {
                        index[w] = counter;
                        low[w] = counter;
                        counter += 1;
                        stack.push(w as u32);
                        on_stack[w] = true;
                        call.push((w as u32, self.offsets[w]));
                    } else if on_stack[w] {
                        low[v] = low[v].min(index[w]);
                    }
                } else {
                    call.pop();
                    if let Some(parent) = call.last() {
                        let p = parent.0 as usize;
                        low[p] = low[p].min(low[v]);
                    }
                    if low[v] == index[v] {
                        while let Some(w) = stack.pop() {
                            on_stack[w as usize] = false;
                            comp[w as usize] = n_comp as u32;
                            if w as usize == v {
                                break;
                            }
                        }
                        n_comp += 1;
                    }
                }
            }
        }
        (comp, n_comp)
    }

    /// A node of some strongly connected component of the `keep` subgraph that has an
    /// internal edge and in which every label bit of `required` holds on some internal
    /// kept edge; `None` when there is no such component.
    pub fn find_component(
        &self,
        keep: &dyn Fn(usize) -> bool,
        required: &[usize],
    ) -> Option<usize> {
        let (comp, n_comp) = self.tarjan(keep);
        let rw = required.len().div_ceil(64).max(1);
        let mut mask = vec![0u64; n_comp * rw];
        let mut witness = vec![u32::MAX; n_comp];
        for u in 0..self.nodes() {
            let cu = comp[u] as usize;
            for e in self.offsets[u]..self.offsets[u + 1] {
                if !keep(e) || comp[self.targets[e] as usize] as usize != cu {
                    continue;
                }
                witness[cu] = u as u32;
                for (k, &bit) in required.iter().enumerate() {
                    if self.label(e, bit) {
                        mask[cu * rw + k / 64] |= 1u64 << (k % 64);
                    }
                }
            }
        }
        let mut full = vec![0u64; rw];
        for k in 0..required.len() {
            full[k / 64] |= 1u64 << (k % 64);
        }
        (0..n_comp)
            .find(|&c| witness[c] != u32::MAX && mask[c * rw..(c + 1) * rw] == full[..])
            .map(|c| witness[c] as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(n: usize, edges: &[(u32, u32, u64)]) -> Graph {
        let mut g = Graph::new(3);
        for u in 0..n as u32 {
            for &(a, b, l) in edges {
                if a == u {
                    let e = g.push_edge(b);
                    g.labels[e] = l;
                }
            }
            g.end_node();
        }
        g
    }

    #[test]
    fn components_of_two_cycles_and_a_bridge() {
        let g = graph(
            5,
            &[
                (0, 1, 0),
                (1, 0, 0),
                (1, 2, 0),
                (2, 3, 0),
                (3, 2, 0),
                (3, 4, 0),
            ],
        );
        let (comp, n) = g.tarjan(&|_| true);
        assert_eq!(n, 3);
        assert_eq!(comp[0], comp[1]);
        assert_eq!(comp[2], comp[3]);
        assert_ne!(comp[0], comp[2]);
        assert_ne!(comp[4], comp[2]);
    }

    #[test]
    fn required_labels_and_filtered_edges() {
        // 0 <-> 1 with label 0 on 0->1, label 1 on 1->0; self loop 2->2 with label 0.
        let g = graph(3, &[(0, 1, 1), (1, 0, 2), (2, 2, 1)]);
        assert!(g.find_component(&|_| true, &[0, 1]).is_some());
        assert!(matches!(g.find_component(&|_| true, &[1]), Some(0..=1)));
        assert_eq!(g.find_component(&|_| true, &[2]), None);
        // Dropping edges labelled 1 breaks the 0<->1 cycle; the self loop remains.
        let keep = |e: usize| !g.label(e, 1);
        assert_eq!(g.find_component(&keep, &[0]), Some(2));
        assert_eq!(g.find_component(&keep, &[2]), None);
        // No edges at all: no component with an internal edge.
        assert_eq!(g.find_component(&|_| false, &[]), None);
    }

    #[test]
    fn deep_chain_does_not_overflow() {
        let n = 1_000_000u32;
        let mut g = Graph::new(1);
        for u in 0..n {
            g.push_edge((u + 1) % n);
            g.end_node();
        }
        let (_, c) = g.tarjan(&|_| true);
        assert_eq!(c, 1);
        assert_eq!(g.find_component(&|_| true, &[0]), None);
        assert!(g.find_component(&|_| true, &[]).is_some());
    }
}

#[cfg(test)]
mod oracle {
    //! The SCC test against brute force: a kept edge set forming a closed walk that covers
    //! the required labels exists iff some subset of kept edges is strongly connected
    //! (on its own endpoints) and covers them.
    use super::Graph;
    use proptest::prelude::*;

    fn strongly_connected(n: usize, edges: &[(usize, usize)]) -> bool {
        let mut reach = vec![vec![false; n]; n];
        for &(a, b) in edges {
            reach[a][b] = true;
        }
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    if reach[i][k] && reach[k][j] {
                        reach[i][j] = true;
                    }
                }
            }
        }
        let mut used = vec![false; n];
        for &(a, b) in edges {
            used[a] = true;
            used[b] = true;
        }
        (0..n).all(|i| !used[i] || (0..n).all(|j| !used[j] || reach[i][j]))
    }

    fn brute(n: usize, edges: &[(usize, usize, u64)], keep: u64, required: u64) -> bool {
        let kept: Vec<_> = edges.iter().filter(|e| e.2 & keep == 0).collect();
        (1u32..(1 << kept.len())).any(|set| {
            let chosen: Vec<_> = (0..kept.len())
                .filter(|i| set >> i & 1 == 1)
                .map(|i| kept[i])
                .collect();
            let labels = chosen.iter().fold(0, |acc, e| acc | e.2);
            labels & required == required
                && strongly_connected(n, &chosen.iter().map(|e| (e.0, e.1)).collect::<Vec<_>>())
        })
    }

    proptest! {
        #[test]
        fn find_component_matches_brute_force(
            n in 1usize..5,
            raw in proptest::collection::vec((0usize..5, 0usize..5, 0u64..8), 0..9),
            keep in 0u64..8,
            required in 0u64..8,
        ) {
            let edges: Vec<(usize, usize, u64)> =
                raw.into_iter().map(|(a, b, l)| (a % n, b % n, l)).collect();
            let mut g = Graph::new(3);
            for u in 0..n {
                for &(a, b, l) in &edges {
                    if a == u {
                        let e = g.push_edge(b as u32);
                        g.labels[e] = l;
                    }
                }
                g.end_node();
            }
            let req: Vec<usize> = (0..3).filter(|k| required >> k & 1 == 1).collect();
            let filter = |e: usize| g.labels[e] & keep == 0;
            let found = g.find_component(&filter, &req);
            prop_assert_eq!(found.is_some(), brute(n, &edges, keep, required));
        }
    }
}
