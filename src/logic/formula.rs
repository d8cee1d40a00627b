//! Propositional formulas over current and next (primed) variables, stored as a
//! hash-consed DAG so that shared subformulas (Slugs' `$`/`?` memoisation, integer
//! adders) are stored and evaluated once.

use super::vocab::VarId;
use hashbrown::HashMap;

/// Index of a node in a [`FormulaArena`]. Children always have smaller ids than their
/// parents, so increasing id order is a topological order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The id as an index into the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One formula node.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// `1` / `0`.
    Const(bool),
    /// A variable, current (`primed == false`) or next (`primed == true`).
    Var {
        /// Which variable.
        var: VarId,
        /// Whether it is the next-state copy.
        primed: bool,
    },
    /// Negation.
    Not(NodeId),
    /// Conjunction of two or more children.
    And(Box<[NodeId]>),
    /// Disjunction of two or more children.
    Or(Box<[NodeId]>),
    /// Exclusive or.
    Xor(NodeId, NodeId),
    /// Equivalence.
    Iff(NodeId, NodeId),
    /// Implication (kept apart from `Or` so that printed specs read as written).
    Implies(NodeId, NodeId),
}

/// A hash-consed store of formula nodes. Structurally equal formulas get the same id.
/// Every arena holds the two constants from the start: [`FALSE`] and [`TRUE`].
#[derive(Clone, Debug)]
pub struct FormulaArena {
    nodes: Vec<Node>,
    dedup: HashMap<Node, NodeId>,
}

/// The id of constant false in every arena.
pub const FALSE: NodeId = NodeId(0);
/// The id of constant true in every arena.
pub const TRUE: NodeId = NodeId(1);

impl Default for FormulaArena {
    fn default() -> Self {
        let mut a = FormulaArena {
            nodes: Vec::new(),
            dedup: HashMap::new(),
        };
        a.intern(Node::Const(false));
        a.intern(Node::Const(true));
        a
    }
}

impl FormulaArena {
    /// An arena holding only the two constants.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of distinct nodes stored.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when the arena holds nothing but the two constants.
    pub fn is_empty(&self) -> bool {
        self.nodes.len() <= 2
    }

    /// The node behind an id.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.dedup.get(&node) {
            return id;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.dedup.insert(node, id);
        id
    }

    /// The constant `value`.
    pub fn constant(&mut self, value: bool) -> NodeId {
        self.intern(Node::Const(value))
    }

    /// Constant true.
    pub fn tt(&mut self) -> NodeId {
        self.constant(true)
    }

    /// Constant false.
    pub fn ff(&mut self) -> NodeId {
        self.constant(false)
    }

    /// The variable `var`, primed or not.
    pub fn var(&mut self, var: VarId, primed: bool) -> NodeId {
        self.intern(Node::Var { var, primed })
    }

    /// If `id` is a constant, its value.
    pub fn as_const(&self, id: NodeId) -> Option<bool> {
        match self.node(id) {
            Node::Const(b) => Some(*b),
            _ => None,
        }
    }

    /// Negation, folding constants and double negation.
    pub fn not(&mut self, a: NodeId) -> NodeId {
        match self.node(a) {
            Node::Const(b) => {
                let b = !*b;
                self.constant(b)
            }
            Node::Not(inner) => *inner,
            _ => self.intern(Node::Not(a)),
        }
    }

    /// Conjunction of any number of formulas (empty = true), folding constants.
    pub fn and(&mut self, items: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut kids = Vec::new();
        for c in items {
            match self.as_const(c) {
                Some(true) => {}
                Some(false) => return self.ff(),
                None => kids.push(c),
            }
        }
        match kids.len() {
            0 => self.tt(),
            1 => kids[0],
            _ => self.intern(Node::And(kids.into_boxed_slice())),
        }
    }

    /// Disjunction of any number of formulas (empty = false), folding constants.
    pub fn or(&mut self, items: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut kids = Vec::new();
        for c in items {
            match self.as_const(c) {
                Some(false) => {}
                Some(true) => return self.tt(),
                None => kids.push(c),
            }
        }
        match kids.len() {
            0 => self.ff(),
            1 => kids[0],
            _ => self.intern(Node::Or(kids.into_boxed_slice())),
        }
    }

    /// Binary conjunction.
    pub fn and2(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.and([a, b])
    }

    /// Binary disjunction.
    pub fn or2(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.or([a, b])
    }

    /// Exclusive or, folding constants.
    pub fn xor(&mut self, a: NodeId, b: NodeId) -> NodeId {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => self.constant(x ^ y),
            (Some(false), None) => b,
            (None, Some(false)) => a,
            (Some(true), None) => self.not(b),
            (None, Some(true)) => self.not(a),
            (None, None) => self.intern(Node::Xor(a, b)),
        }
    }

    /// Equivalence, folding constants.
    pub fn iff(&mut self, a: NodeId, b: NodeId) -> NodeId {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => self.constant(x == y),
            (Some(true), None) => b,
            (None, Some(true)) => a,
            (Some(false), None) => self.not(b),
            (None, Some(false)) => self.not(a),
            (None, None) => self.intern(Node::Iff(a, b)),
        }
    }

    /// Implication, folding constants.
    pub fn implies(&mut self, a: NodeId, b: NodeId) -> NodeId {
        match (self.as_const(a), self.as_const(b)) {
            (Some(false), _) | (_, Some(true)) => self.tt(),
            (Some(true), _) => b,
            (None, Some(false)) => self.not(a),
            (None, None) => self.intern(Node::Implies(a, b)),
        }
    }

    /// Both operands of a binary node (`Xor`, `Iff`, `Implies`), else `None`.
    pub fn binary(&self, id: NodeId) -> Option<(NodeId, NodeId)> {
        match self.node(id) {
            Node::Xor(a, b) | Node::Iff(a, b) | Node::Implies(a, b) => Some((*a, *b)),
            _ => None,
        }
    }

    /// All children of a node (both operands for binary nodes).
    pub fn children(&self, id: NodeId) -> Vec<NodeId> {
        match self.node(id) {
            Node::Const(_) | Node::Var { .. } => Vec::new(),
            Node::Not(a) => vec![*a],
            Node::And(cs) | Node::Or(cs) => cs.to_vec(),
            Node::Xor(a, b) | Node::Iff(a, b) | Node::Implies(a, b) => vec![*a, *b],
        }
    }

    /// The nodes reachable from `root`, in increasing (topological) order, without recursion.
    pub fn reachable(&self, root: NodeId) -> Vec<NodeId> {
        let mut seen = hashbrown::HashSet::new();
        let mut stack = vec![root];
        let mut out = Vec::new();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            out.push(n);
            stack.extend(self.children(n));
        }
        out.sort_unstable();
        out
    }

    /// The variables a formula mentions, as (variable, primed) pairs, sorted and deduplicated.
    pub fn support(&self, root: NodeId) -> Vec<(VarId, bool)> {
        let mut vars: Vec<(VarId, bool)> = self
            .reachable(root)
            .into_iter()
            .filter_map(|n| match self.node(n) {
                Node::Var { var, primed } => Some((*var, *primed)),
                _ => None,
            })
            .collect();
        vars.sort_unstable();
        vars.dedup();
        vars
    }

    /// Size of the formula if every shared node were written out (saturating), used to
    /// decide whether infix printing stays small.
    pub fn tree_size(&self, root: NodeId) -> u64 {
        let order = self.reachable(root);
        let mut size: HashMap<NodeId, u64> = HashMap::new();
        for n in order {
            let s = 1u64.saturating_add(
                self.children(n)
                    .iter()
                    .fold(0u64, |acc, c| acc.saturating_add(size[c])),
            );
            size.insert(n, s);
        }
        size[&root]
    }

    /// Copies the formula `root` of `other` into this arena (re-mapping variables with
    /// `map_var`), returning its id here.
    pub fn import(
        &mut self,
        other: &FormulaArena,
        root: NodeId,
        map_var: &mut impl FnMut(VarId) -> VarId,
    ) -> NodeId {
        self.import_with(other, root, &mut |arena, var, primed| {
            let v = map_var(var);
            arena.var(v, primed)
        })
    }

    /// Copies the formula `root` of `other` into this arena, replacing every variable
    /// occurrence (`var`, primed or not) by the formula `leaf` builds here (e.g. a
    /// macro's definition).
    pub fn import_with(
        &mut self,
        other: &FormulaArena,
        root: NodeId,
        leaf: &mut impl FnMut(&mut FormulaArena, VarId, bool) -> NodeId,
    ) -> NodeId {
        let mut map: HashMap<NodeId, NodeId> = HashMap::new();
        for n in other.reachable(root) {
            let m = |c: &NodeId| map[c];
            let new = match other.node(n) {
                Node::Const(b) => self.constant(*b),
                Node::Var { var, primed } => leaf(self, *var, *primed),
                Node::Not(a) => {
                    let a = m(a);
                    self.not(a)
                }
                Node::And(cs) => {
                    let cs: Vec<_> = cs.iter().map(m).collect();
                    self.and(cs)
                }
                Node::Or(cs) => {
                    let cs: Vec<_> = cs.iter().map(m).collect();
                    self.or(cs)
                }
                Node::Xor(a, b) => {
                    let (a, b) = (m(a), m(b));
                    self.xor(a, b)
                }
                Node::Iff(a, b) => {
                    let (a, b) = (m(a), m(b));
                    self.iff(a, b)
                }
                Node::Implies(a, b) => {
                    let (a, b) = (m(a), m(b));
                    self.implies(a, b)
                }
            };
            map.insert(n, new);
        }
        map[&root]
    }
}
