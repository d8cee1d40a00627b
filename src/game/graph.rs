//! The reachable game graph, built once by exploring from the initial states
//! (`game/explore`).
//!
//! Two kinds of nodes: *states* v = (x, y), where the environment moves, and *choice
//! nodes* (v, x'), where the system replies. The replies of a choice node are not stored
//! per choice node: they are a *reply set*, interned once and shared by every choice node
//! with the same key (x' and the bits of v that ρs and the edge-level liveness labels
//! read). In skill games ρs reads only the next symbols, so a few ten thousand reply sets
//! serve millions of choice nodes. An *edge* is a pair (choice node, entry of its reply
//! set); the game's edge count is the sum of the reply-set sizes over the choice nodes.
//!
//! Liveness formulas label edges (Slugs' liveness formulas are transition formulas). A
//! formula that does not read y' has the same value on every edge of a choice node and is
//! stored per choice node ([`Label::Choice`]); one that reads y' is stored per reply-set
//! entry ([`Label::Entry`]), which is sound because the reply set's key includes every
//! bit of v it reads. Everything is in flat CSR arrays indexed by dense ids.

use super::bitset::BitSet;
use super::states::StateStore;

pub use super::explore::{explore, explore_until};

/// Initial states grouped by their environment part: one group for every x with θe.
#[derive(Clone, Debug, Default)]
pub struct InitGroup {
    /// The packed environment valuation x (system bits zero).
    pub env: Vec<u64>,
    /// Every state (x, y) with θs(x, y), by id.
    pub states: Vec<u32>,
}

/// Where a liveness formula's values are stored.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Label {
    /// The formula does not read y': one value per choice node.
    Choice(BitSet),
    /// The formula reads y': one value per reply-set entry.
    Entry(BitSet),
}

impl Label {
    /// The formula's value on the edge (choice node `c`, reply-set entry `entry`).
    #[inline]
    pub fn holds(&self, c: u32, entry: u32) -> bool {
        match self {
            Label::Choice(b) => b.contains(c as usize),
            Label::Entry(b) => b.contains(entry as usize),
        }
    }

    /// The bit this label contributes to a choice node's class (see `game/counters`):
    /// its value at `c` when stored per choice node, else false.
    #[inline]
    pub fn class_bit(&self, c: u32) -> bool {
        match self {
            Label::Choice(b) => b.contains(c as usize),
            Label::Entry(_) => false,
        }
    }

    /// The formula's value on entry `entry` of a choice node whose class bit for this
    /// label is `bit`.
    #[inline]
    pub fn in_class(&self, bit: bool, entry: u32) -> bool {
        match self {
            Label::Choice(_) => bit,
            Label::Entry(b) => b.contains(entry as usize),
        }
    }

    /// Heap bytes used.
    pub fn heap_bytes(&self) -> usize {
        match self {
            Label::Choice(b) | Label::Entry(b) => b.heap_bytes(),
        }
    }
}

/// The explored game.
#[derive(Debug)]
pub struct Graph {
    /// Number of environment variables (bits `0..n_env`).
    pub n_env: usize,
    /// Number of variables.
    pub n_vars: usize,
    /// The states, interned.
    pub states: StateStore,
    /// CSR: choices of state `s` are `state_choices[s]..state_choices[s+1]`.
    pub state_choices: Vec<u32>,
    /// The state each choice node belongs to.
    pub choice_state: Vec<u32>,
    /// The reply set of each choice node.
    pub choice_set: Vec<u32>,
    /// The environment move x' of each reply set (stride `words`, system bits zero).
    pub set_move: Vec<u64>,
    /// CSR: entries of reply set `r` are `set_entries[r]..set_entries[r+1]`.
    pub set_entries: Vec<u32>,
    /// Target state of each entry.
    pub entry_target: Vec<u32>,
    /// The reply set each entry belongs to.
    pub entry_set: Vec<u32>,
    /// CSR of the choice nodes using each reply set: `set_users[set_user_start[r]..]`.
    pub set_user_start: Vec<u32>,
    /// Choice nodes grouped by reply set, in increasing order within a set.
    pub set_users: Vec<u32>,
    /// CSR of entries into each state: `rev_entries[rev_start[t]..rev_start[t+1]]`.
    pub rev_start: Vec<u32>,
    /// Entry ids grouped by target.
    pub rev_entries: Vec<u32>,
    /// For each assumption, where it holds.
    pub assumptions: Vec<Label>,
    /// For each guarantee, where it holds.
    pub guarantees: Vec<Label>,
    /// Initial states, grouped by environment part.
    pub init: Vec<InitGroup>,
    /// Seconds spent exploring.
    pub build_seconds: f64,
}

impl Graph {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    /// Number of choice nodes.
    pub fn n_choices(&self) -> usize {
        self.choice_state.len()
    }

    /// Number of reply sets.
    pub fn n_sets(&self) -> usize {
        self.set_entries.len() - 1
    }

    /// Number of stored reply-set entries.
    pub fn n_entries(&self) -> usize {
        self.entry_target.len()
    }

    /// Number of edges (system replies over all choice nodes), as if stored one by one.
    pub fn n_edges(&self) -> usize {
        self.choice_set.iter().map(|&r| self.entries(r).len()).sum()
    }

    /// Choice nodes of a state.
    pub fn choices(&self, s: u32) -> std::ops::Range<u32> {
        self.state_choices[s as usize]..self.state_choices[s as usize + 1]
    }

    /// Entries of a reply set.
    pub fn entries(&self, r: u32) -> std::ops::Range<u32> {
        self.set_entries[r as usize]..self.set_entries[r as usize + 1]
    }

    /// Entries of the reply set of choice node `c` (its edges).
    pub fn edges(&self, c: u32) -> std::ops::Range<u32> {
        self.entries(self.choice_set[c as usize])
    }

    /// Choice nodes using reply set `r`.
    pub fn users(&self, r: u32) -> &[u32] {
        &self.set_users
            [self.set_user_start[r as usize] as usize..self.set_user_start[r as usize + 1] as usize]
    }

    /// Entries (of any reply set) into a state.
    pub fn incoming(&self, t: u32) -> &[u32] {
        &self.rev_entries
            [self.rev_start[t as usize] as usize..self.rev_start[t as usize + 1] as usize]
    }

    /// The environment move of a choice node.
    pub fn choice_move(&self, c: u32) -> &[u64] {
        let w = self.states.words();
        let r = self.choice_set[c as usize] as usize;
        &self.set_move[r * w..r * w + w]
    }

    /// Approximate heap bytes of the graph.
    pub fn heap_bytes(&self) -> usize {
        let v32 = |v: &Vec<u32>| v.capacity() * 4;
        self.states.heap_bytes()
            + v32(&self.state_choices)
            + v32(&self.choice_state)
            + v32(&self.choice_set)
            + self.set_move.capacity() * 8
            + v32(&self.set_entries)
            + v32(&self.entry_target)
            + v32(&self.entry_set)
            + v32(&self.set_user_start)
            + v32(&self.set_users)
            + v32(&self.rev_start)
            + v32(&self.rev_entries)
            + self
                .assumptions
                .iter()
                .chain(&self.guarantees)
                .map(Label::heap_bytes)
                .sum::<usize>()
    }
}
