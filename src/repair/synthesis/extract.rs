//! From a winning strategy of the repaired game to what changed: the extra skills it
//! runs (where and with which outcomes), the preconditions it relies on that were
//! relaxed, and the outcomes it relies on being removed.

use super::field::{Changes, Field, Sym, IDLE};
use crate::game::extract::machine;
use crate::game::fixpoint::Winning;
use crate::game::restrict::SubGame;
use crate::game::BitSet;
use std::collections::BTreeMap;

/// What a strategy of the repaired game uses of the changes, over the field's ids.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Found {
    /// Per extra skill the strategy runs: each symbolic state it runs it from, with
    /// the outcomes the repaired game gives it there.
    pub extra: BTreeMap<u32, Vec<(Sym, Vec<Sym>)>>,
    /// (state, skill) the strategy enters through a relaxed precondition.
    pub relaxed: Vec<(Sym, u32)>,
    /// (state, skill) where the strategy relies on outcomes being removed: the
    /// outcomes removed.
    pub removed: Vec<((Sym, u32), Vec<Sym>)>,
}

/// One change a suggestion makes, comparable across suggestions.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Atom {
    /// An extra skill (a fresh one: any, so `None`) run from a state with outcomes.
    Extra(Option<u32>, Sym, Vec<Sym>),
    /// A state added to a skill's precondition.
    Relaxed(Sym, u32),
    /// Outcomes removed from a skill at a state.
    Removed(Sym, u32, Vec<Sym>),
}

impl Found {
    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        self.extra.is_empty() && self.relaxed.is_empty() && self.removed.is_empty()
    }

    /// Its changes (`fresh`: the extra skills are interchangeable fresh variables).
    pub fn atoms(&self, fresh: bool) -> std::collections::BTreeSet<Atom> {
        let mut out = std::collections::BTreeSet::new();
        for (&k, uses) in &self.extra {
            for (sym, to) in uses {
                out.insert(Atom::Extra((!fresh).then_some(k), *sym, to.clone()));
            }
        }
        out.extend(self.relaxed.iter().map(|&(s, k)| Atom::Relaxed(s, k)));
        out.extend(
            self.removed
                .iter()
                .map(|((s, k), gone)| Atom::Removed(*s, *k, gone.clone())),
        );
        out
    }
}

/// The states of `sub` a strategy should enter only where it must: changed ones.
fn changed_states(field: &Field, ch: &Changes, sub: &SubGame) -> BitSet {
    let mut avoid = BitSet::new(sub.graph.n_states());
    for (i, &s) in sub.state_of.iter().enumerate() {
        let key = field.key(s);
        if key.1 != IDLE
            && (field.fs.extra[key.1 as usize]
                || ch.relaxed.contains(&key)
                || ch.restricted.contains_key(&key))
        {
            avoid.insert(i);
        }
    }
    avoid
}

/// What a strategy of the realizable repaired game `sub` (winning region `win`) that
/// enters changed states as rarely as it can uses of the changes `ch`. Extra skills of
/// a plain spec (its own skills, changeable) count only where their outcomes differ
/// from the spec's own.
pub fn extract(field: &Field, ch: &Changes, sub: &SubGame, win: &Winning) -> Found {
    let avoid = changed_states(field, ch, sub);
    let m = machine(&sub.graph, win, Some(&avoid));
    let mut visited: Vec<(Sym, u32)> = m
        .nodes
        .iter()
        .map(|&(s, _)| field.key(sub.state_of[s as usize]))
        .filter(|k| k.1 != IDLE)
        .collect();
    visited.sort_unstable();
    visited.dedup();
    let masks = field.masks(ch);
    let mut found = Found::default();
    let mut changed_skill = vec![false; field.fs.skills.len()];
    for &key in &visited {
        let k = key.1 as usize;
        if ch.relaxed.contains(&key) {
            found.relaxed.push(key);
            changed_skill[k] = true;
        }
        if field.fs.extra[k] {
            let outcomes = field.kept_outcomes(&masks, key);
            if field.fs.fresh || outcomes != field.own_outcomes(key) {
                changed_skill[k] = true;
            }
            found
                .extra
                .entry(key.1)
                .or_default()
                .push((key.0, outcomes));
        } else if ch.restricted.contains_key(&key) {
            let kept = field.kept_outcomes(&masks, key);
            let removed: Vec<Sym> = field
                .own_outcomes(key)
                .into_iter()
                .filter(|o| kept.binary_search(o).is_err())
                .collect();
            if !removed.is_empty() {
                found.removed.push((key, removed));
            }
        }
    }
    found.extra.retain(|&k, _| changed_skill[k as usize]);
    found
}

/// Forbids the changes of `found` (made by `made`) in later searches (`ch`), so that
/// each finds another suggestion. A fresh extra skill may then start nowhere the
/// suggestion starts one (another extra skill there would be the same suggestion
/// renamed).
pub fn forbid(field: &Field, made: &Changes, ch: &mut Changes, found: &Found) {
    let extras: Vec<u32> = (0..field.fs.skills.len() as u32)
        .filter(|&k| field.fs.extra[k as usize])
        .collect();
    for (&k, uses) in &found.extra {
        for &(sym, _) in uses {
            if field.fs.fresh {
                ch.no_extra_at.extend(extras.iter().map(|&e| (sym, e)));
            } else if made.restricted.contains_key(&(sym, k)) {
                ch.no_restrict.insert((sym, k));
            } else {
                ch.no_extra_at.insert((sym, k));
            }
        }
    }
    ch.no_relax.extend(found.relaxed.iter().copied());
    ch.no_restrict
        .extend(found.removed.iter().map(|(key, _)| *key));
}
