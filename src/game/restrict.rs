//! Sub-games of an explored game: the part reachable from the initial states through a
//! given set of states, as a [`Graph`] of its own.
//!
//! Removing states removes every system reply into them and nothing else: environment
//! moves are kept (a choice node whose replies all led into removed states becomes a
//! system deadlock). That is the game of a spec whose system may no longer enter those
//! states; repair uses it to switch candidate skills off (a skill that is off is never
//! running). The sub-game is built in time linear in its own size, not in the size of
//! the whole game.

use super::bitset::BitSet;
use super::explore::group_by;
use super::graph::{Graph, InitGroup, Label};
use super::states::StateStore;
use std::time::Instant;

/// A sub-game and where its nodes came from.
#[derive(Debug)]
pub struct SubGame {
    /// The sub-game.
    pub graph: Graph,
    /// For each of its states, the state of the whole game.
    pub state_of: Vec<u32>,
    /// For each of its choice nodes, the choice node of the whole game.
    pub choice_of: Vec<u32>,
}

impl Graph {
    /// The part of the game reachable from its initial states through states `keep`
    /// contains (initial states outside `keep` are dropped from their groups). State
    /// ids follow breadth-first order from the initial states.
    pub fn restrict(&self, keep: &BitSet) -> SubGame {
        self.restrict_by(keep, &|r, out| out.extend(self.entries(r)))
    }

    /// [`Graph::restrict`] where `entries(r, out)` appends, in increasing order, the
    /// entries of reply set `r` that may lead into `keep` (at least every entry that
    /// does; the others are skipped by the caller's knowledge instead of being looked
    /// at one by one). With every entry listed, it is [`Graph::restrict`].
    pub fn restrict_by(&self, keep: &BitSet, entries: &dyn Fn(u32, &mut Vec<u32>)) -> SubGame {
        let start = Instant::now();
        let kept = |s: u32| keep.contains(s as usize);
        // Reachable states, numbered in breadth-first order.
        let mut new_id = vec![u32::MAX; self.n_states()];
        let mut state_of: Vec<u32> = Vec::new();
        let mut visit = |s: u32, state_of: &mut Vec<u32>| {
            if kept(s) && new_id[s as usize] == u32::MAX {
                new_id[s as usize] = state_of.len() as u32;
                state_of.push(s);
            }
        };
        for grp in &self.init {
            for &s in &grp.states {
                visit(s, &mut state_of);
            }
        }
        let mut head = 0;
        let mut listed = Vec::new();
        while head < state_of.len() {
            let s = state_of[head];
            head += 1;
            for c in self.choices(s) {
                listed.clear();
                entries(self.choice_set[c as usize], &mut listed);
                for &e in &listed {
                    visit(self.entry_target[e as usize], &mut state_of);
                }
            }
        }
        let by_choice = |c: u32, out: &mut Vec<u32>| entries(self.choice_set[c as usize], out);
        let mut sub = self.copy_part(&state_of, &new_id, &Filter::replies(&by_choice));
        sub.graph.build_seconds = start.elapsed().as_secs_f64();
        sub
    }

    /// The game with only the environment moves and system replies `filter` keeps: a
    /// game in which the environment has fewer moves at some states and the system
    /// other replies at some choice nodes. With `every_state`, it keeps every state
    /// (ids unchanged, initial states as they were: a winning region of it is that of
    /// every state, reachable or not); otherwise the part reachable from the initial
    /// states, ids in breadth-first order.
    pub fn restrict_choices(&self, filter: &Filter<'_>, every_state: bool) -> SubGame {
        let start = Instant::now();
        let mut new_id = vec![u32::MAX; self.n_states()];
        let mut state_of: Vec<u32> = Vec::new();
        let mut visit = |s: u32, state_of: &mut Vec<u32>| {
            if new_id[s as usize] == u32::MAX {
                new_id[s as usize] = state_of.len() as u32;
                state_of.push(s);
            }
        };
        if every_state {
            for s in 0..self.n_states() as u32 {
                visit(s, &mut state_of);
            }
        }
        for grp in &self.init {
            for &s in &grp.states {
                visit(s, &mut state_of);
            }
        }
        let mut head = 0;
        let mut listed = Vec::new();
        while head < state_of.len() && !every_state {
            let s = state_of[head];
            head += 1;
            for c in self.choices(s).filter(|&c| (filter.keep_choice)(c)) {
                listed.clear();
                (filter.entries)(c, &mut listed);
                for &e in &listed {
                    visit(self.entry_target[e as usize], &mut state_of);
                }
            }
        }
        let mut sub = self.copy_part(&state_of, &new_id, filter);
        sub.graph.build_seconds = start.elapsed().as_secs_f64();
        sub
    }

    /// The arrays of the sub-game on `state_of` (its states in order; `new_id` maps a
    /// state of the whole game to its id there or `u32::MAX`).
    fn copy_part(&self, state_of: &[u32], new_id: &[u32], filter: &Filter<'_>) -> SubGame {
        let words = self.states.words();
        let mut states = StateStore::new(words);
        states.reserve(state_of.len());
        for &s in state_of {
            states.intern(self.states.get(s));
        }
        let mut state_choices = vec![0u32];
        let (mut choice_state, mut choice_set, mut choice_of) =
            (Vec::new(), Vec::new(), Vec::new());
        // Reply sets are filtered once per variant, the first time a kept choice node
        // uses them (variant 0 in a vector, the others in a map).
        let mut set_id = vec![u32::MAX; self.n_sets()];
        let mut variant_id: hashbrown::HashMap<(u32, u32), u32> = hashbrown::HashMap::new();
        let (mut set_move, mut set_entries, mut entry_target) =
            (Vec::new(), vec![0u32], Vec::new());
        let mut entry_of: Vec<u32> = Vec::new();
        let mut set_of: Vec<u32> = Vec::new();
        let mut listed = Vec::new();
        for (i, &s) in state_of.iter().enumerate() {
            for c in self.choices(s).filter(|&c| (filter.keep_choice)(c)) {
                let r = self.choice_set[c as usize];
                let variant = (filter.variant)(c);
                let known = if variant == 0 {
                    set_id[r as usize]
                } else {
                    variant_id.get(&(r, variant)).copied().unwrap_or(u32::MAX)
                };
                if known == u32::MAX {
                    let id = set_of.len() as u32;
                    if variant == 0 {
                        set_id[r as usize] = id;
                    } else {
                        variant_id.insert((r, variant), id);
                    }
                    set_of.push(r);
                    set_move.extend_from_slice(&self.set_move[r as usize * words..][..words]);
                    listed.clear();
                    (filter.entries)(c, &mut listed);
                    for &e in &listed {
                        let t = new_id[self.entry_target[e as usize] as usize];
                        if t != u32::MAX {
                            entry_target.push(t);
                            entry_of.push(e);
                        }
                    }
                    set_entries.push(entry_target.len() as u32);
                }
                let id = if variant == 0 {
                    set_id[r as usize]
                } else {
                    variant_id[&(r, variant)]
                };
                choice_state.push(i as u32);
                choice_set.push(id);
                choice_of.push(c);
            }
            state_choices.push(choice_state.len() as u32);
        }
        let n_sets = set_of.len();
        let mut entry_set = vec![0u32; entry_target.len()];
        for r in 0..n_sets {
            for e in set_entries[r]..set_entries[r + 1] {
                entry_set[e as usize] = r as u32;
            }
        }
        let (set_user_start, set_users) = group_by(&choice_set, n_sets);
        let (rev_start, rev_entries) = group_by(&entry_target, state_of.len());
        let relabel = |l: &Label| match l {
            Label::Choice(b) => Label::Choice(pick(b, &choice_of)),
            Label::Entry(b) => Label::Entry(pick(b, &entry_of)),
        };
        let init = self
            .init
            .iter()
            .map(|grp| InitGroup {
                env: grp.env.clone(),
                states: grp
                    .states
                    .iter()
                    .map(|&s| new_id[s as usize])
                    .filter(|&s| s != u32::MAX)
                    .collect(),
            })
            .collect();
        let graph = Graph {
            n_env: self.n_env,
            n_vars: self.n_vars,
            states,
            state_choices,
            choice_state,
            choice_set,
            set_move,
            set_entries,
            entry_target,
            entry_set,
            set_user_start,
            set_users,
            rev_start,
            rev_entries,
            assumptions: self.assumptions.iter().map(relabel).collect(),
            guarantees: self.guarantees.iter().map(relabel).collect(),
            init,
            build_seconds: 0.0,
        };
        SubGame {
            graph,
            state_of: state_of.to_vec(),
            choice_of,
        }
    }
}

/// Which environment moves and system replies a sub-game keeps.
pub struct Filter<'a> {
    /// Whether choice node c (an environment move of its state) is kept.
    pub keep_choice: &'a dyn Fn(u32) -> bool,
    /// The variant of choice node c's reply set: kept choice nodes with the same set
    /// and variant must keep the same entries (they share one filtered set).
    pub variant: &'a dyn Fn(u32) -> u32,
    /// Appends, in increasing order, the entries of choice node c's reply set that
    /// are kept.
    pub entries: &'a dyn Fn(u32, &mut Vec<u32>),
}

impl<'a> Filter<'a> {
    /// Every move kept, replies filtered per reply set by `entries(c, out)`.
    fn replies(entries: &'a dyn Fn(u32, &mut Vec<u32>)) -> Filter<'a> {
        Filter {
            keep_choice: &|_| true,
            variant: &|_| 0,
            entries,
        }
    }
}

/// The bits of `from` at positions `at`, in that order.
fn pick(from: &BitSet, at: &[u32]) -> BitSet {
    let mut out = BitSet::new(0);
    for &i in at {
        out.push(from.contains(i as usize));
    }
    out
}
