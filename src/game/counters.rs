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
//! O(sets + entries × classes in use), propagation O(entries + choice nodes); the classes
//! themselves ([`ClassMap`], O(choice nodes)) are computed once per pair of labels and
//! shared by every fixpoint over that pair.
//!
//! Counters are atomics so that one propagation round can run on many threads
//! ([`SetCounters::lose_shared`]); the serial path reaches them through `&mut` without
//! atomic instructions ([`SetCounters::lose`]). Each (entry, class) loses at most once
//! and each counter reaches zero once, so both paths see the same zero events, in any
//! order, and the work counts (`visits`) are the same.

use super::graph::Graph;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering::Relaxed};

/// Number of classes: two choice-level bits.
pub const CLASSES: usize = 4;

/// Each choice node's class, and per reply set the classes its users have.
#[derive(Clone, Debug)]
pub struct ClassMap {
    class: Vec<u8>,
    used: Vec<u8>,
}

impl ClassMap {
    /// Classes from `class_of(c)` (below [`CLASSES`]), computed in parallel.
    pub fn new(g: &Graph, class_of: impl Fn(u32) -> u8 + Sync) -> ClassMap {
        let class: Vec<u8> = (0..g.n_choices() as u32)
            .into_par_iter()
            .map(&class_of)
            .collect();
        let mut used = vec![0u8; g.n_sets()];
        for (c, &k) in class.iter().enumerate() {
            used[g.choice_set[c] as usize] |= 1 << k;
        }
        ClassMap { class, used }
    }

    /// The class of choice node `c`.
    #[inline]
    pub fn class(&self, c: u32) -> u8 {
        self.class[c as usize]
    }
}

/// Counters per (reply set, class) over a [`ClassMap`].
pub struct SetCounters<'a> {
    classes: &'a ClassMap,
    count: Vec<AtomicU32>,
    /// Entries and choice nodes looked at so far (a work measure).
    visits: AtomicU64,
}

impl<'a> SetCounters<'a> {
    /// `count[r][k]` = number of entries `e` of set `r` with `counts(k, e)`, for the
    /// classes `k` some user of `r` has (computed in parallel over sets).
    pub fn new(
        g: &Graph,
        classes: &'a ClassMap,
        counts: impl Fn(u8, u32) -> bool + Sync,
    ) -> SetCounters<'a> {
        let n_sets = g.n_sets();
        let per_set: Vec<([u32; CLASSES], u64)> = (0..n_sets)
            .into_par_iter()
            .map(|r| {
                let u = classes.used[r];
                let mut c = [0u32; CLASSES];
                let mut v = 0u64;
                for (k, slot) in c.iter_mut().enumerate() {
                    if u & (1 << k) != 0 {
                        let entries = g.entries(r as u32);
                        v += entries.len() as u64;
                        *slot = entries.filter(|&e| counts(k as u8, e)).count() as u32;
                    }
                }
                (c, v)
            })
            .collect();
        let visits = classes.class.len() as u64 + per_set.iter().map(|p| p.1).sum::<u64>();
        let count = per_set
            .into_iter()
            .flat_map(|(c, _)| c.map(AtomicU32::new))
            .collect();
        SetCounters {
            classes,
            count,
            visits: AtomicU64::new(visits),
        }
    }

    /// Counters with the values `count` (`CLASSES` per set, as [`SetCounters::counts`]
    /// gives them) and `visits` work done so far.
    pub fn from_counts(classes: &'a ClassMap, count: &[u32], visits: u64) -> SetCounters<'a> {
        SetCounters {
            classes,
            count: count.iter().map(|&c| AtomicU32::new(c)).collect(),
            visits: AtomicU64::new(visits),
        }
    }

    /// The counters' values, `CLASSES` per set.
    pub fn counts(&mut self) -> Vec<u32> {
        self.count.iter_mut().map(|c| *c.get_mut()).collect()
    }

    /// Entry `e` starts counting for every class `k` in use with `gained(k, e)` (the
    /// caller makes sure it did not count before).
    #[inline]
    pub fn gain(&mut self, g: &Graph, e: u32, gained: impl Fn(u8, u32) -> bool) {
        let r = g.entry_set[e as usize] as usize;
        let u = self.classes.used[r];
        for k in 0..CLASSES {
            if u & (1 << k) != 0 && gained(k as u8, e) {
                *self.count[r * CLASSES + k].get_mut() += 1;
            }
        }
    }

    /// Calls `zero(c)` for every user `c` of set `r` with class `k` (their shared
    /// counter just reached zero); returns the users looked at.
    #[inline]
    fn zero_users(&self, g: &Graph, r: u32, k: u8, zero: &mut impl FnMut(u32)) -> u64 {
        let users = g.users(r);
        for &c in users {
            if self.classes.class[c as usize] == k {
                zero(c);
            }
        }
        users.len() as u64
    }

    /// Entries and choice nodes looked at so far.
    pub fn visits(&mut self) -> u64 {
        *self.visits.get_mut()
    }

    /// Whether choice node `c`'s counter is zero.
    #[inline]
    pub fn is_zero(&mut self, g: &Graph, c: u32) -> bool {
        let k = self.classes.class[c as usize] as usize;
        *self.count[g.choice_set[c as usize] as usize * CLASSES + k].get_mut() == 0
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
        let u = self.classes.used[r as usize];
        let mut visits = 1u64;
        for k in 0..CLASSES as u8 {
            if u & (1 << k) == 0 || !lost(k, e) {
                continue;
            }
            let slot = self.count[r as usize * CLASSES + k as usize].get_mut();
            *slot -= 1;
            if *slot == 0 {
                visits += self.zero_users(g, r, k, &mut zero);
            }
        }
        *self.visits.get_mut() += visits;
    }

    /// [`SetCounters::lose`] through a shared reference, for one propagation round on
    /// many threads: the same zero events (each counter reaches zero on exactly one
    /// thread), in an order that depends on scheduling. Returns the visits made, which
    /// the caller adds with [`SetCounters::add_visits`].
    #[inline]
    pub fn lose_shared(
        &self,
        g: &Graph,
        e: u32,
        lost: impl Fn(u8, u32) -> bool,
        mut zero: impl FnMut(u32),
    ) -> u64 {
        let r = g.entry_set[e as usize];
        let u = self.classes.used[r as usize];
        let mut visits = 1u64;
        for k in 0..CLASSES as u8 {
            if u & (1 << k) == 0 || !lost(k, e) {
                continue;
            }
            if self.count[r as usize * CLASSES + k as usize].fetch_sub(1, Relaxed) == 1 {
                visits += self.zero_users(g, r, k, &mut zero);
            }
        }
        visits
    }

    /// Adds visits counted by [`SetCounters::lose_shared`].
    pub fn add_visits(&mut self, v: u64) {
        *self.visits.get_mut() += v;
    }
}
