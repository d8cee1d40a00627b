//! Counter-based backward propagation over shared reply sets: the engine of every
//! linear-time fixpoint and attractor on the [`Graph`].
//!
//! A counter per choice node ("how many of its replies still count") would cost
//! O(edges) to set up and to propagate, and edges are what reply sets avoid storing.
//! Whether an edge (c, e) counts depends on the entry e (its target, its entry-level
//! labels) and on at most two choice-level label bits of c: the choice node's *class*
//! (0..4). So the counters live on (reply set, class): every choice node of class `k`
//! using set `r` shares `count[r][k]`. A choice node's counter reaches zero exactly when
//! the shared one does; then its users of that class are visited once. Set-up costs
//! O(choice nodes + entries × classes in use), propagation O(entries + choice nodes).

use super::graph::Graph;

/// Number of classes: two choice-level bits.
pub const CLASSES: usize = 4;

/// Counters per (reply set, class), with each choice node's class.
pub struct SetCounters {
    class: Vec<u8>,
    used: Vec<u8>,
    count: Vec<u32>,
    /// Entries and choice nodes looked at so far (a work measure).
    pub visits: u64,
}

impl SetCounters {
    /// Classes from `class_of(c)` (below [`CLASSES`]); `count[r][k]` = number of entries
    /// `e` of set `r` with `counts(k, e)`, for the classes `k` some user of `r` has.
    pub fn new(
        g: &Graph,
        class_of: impl Fn(u32) -> u8,
        counts: impl Fn(u8, u32) -> bool,
    ) -> SetCounters {
        let n_sets = g.n_sets();
        let class: Vec<u8> = (0..g.n_choices() as u32).map(&class_of).collect();
        let mut used = vec![0u8; n_sets];
        for (c, &k) in class.iter().enumerate() {
            used[g.choice_set[c] as usize] |= 1 << k;
        }
        let mut count = vec![0u32; n_sets * CLASSES];
        let mut visits = class.len() as u64;
        for r in 0..n_sets {
            let u = used[r];
            for k in 0..CLASSES as u8 {
                if u & (1 << k) != 0 {
                    let entries = g.entries(r as u32);
                    visits += entries.len() as u64;
                    count[r * CLASSES + k as usize] =
                        entries.filter(|&e| counts(k, e)).count() as u32;
                }
            }
        }
        SetCounters {
            class,
            used,
            count,
            visits,
        }
    }

    /// Whether choice node `c`'s counter is zero.
    #[inline]
    pub fn is_zero(&self, g: &Graph, c: u32) -> bool {
        self.count[g.choice_set[c as usize] as usize * CLASSES + self.class[c as usize] as usize]
            == 0
    }

    /// Entry `e` stops counting for every class `k` in use with `lost(k, e)` (the caller
    /// makes sure this happens at most once per entry and class); `zero(c)` is called for
    /// every choice node whose counter thereby reaches zero.
    #[inline]
    pub fn lose(
        &mut self,
        g: &Graph,
        e: u32,
        lost: impl Fn(u8, u32) -> bool,
        mut zero: impl FnMut(u32),
    ) {
        let r = g.entry_set[e as usize];
        let u = self.used[r as usize];
        self.visits += 1;
        for k in 0..CLASSES as u8 {
            if u & (1 << k) == 0 || !lost(k, e) {
                continue;
            }
            let slot = &mut self.count[r as usize * CLASSES + k as usize];
            *slot -= 1;
            if *slot == 0 {
                let users = g.users(r);
                self.visits += users.len() as u64;
                for &c in users {
                    if self.class[c as usize] == k {
                        zero(c);
                    }
                }
            }
        }
    }
}
