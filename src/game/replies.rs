//! A cache of system reply sets. The legal replies y' after (v, x') depend only on the
//! bits of v and x' that ρs reads; in skill games ρs reads only the next symbols (the
//! preconditions), so thousands of choice nodes share a handful of reply sets. The
//! cache enumerates each distinct set once and replays it, and switches itself off when
//! keys rarely repeat (then it would only cost memory).

use crate::logic::succ::{FastEnumerator, FastWorkspace};
use crate::logic::{set_bit, FormulaArena, NodeId, Player, Vocabulary};
use hashbrown::HashMap;

/// Lookups after which the hit rate is judged.
const TRIAL_LOOKUPS: u64 = 4096;
/// Words of cached replies beyond which the cache stops growing (64 MiB per thread).
const MAX_WORDS: usize = 8 << 20;

/// Reply sets keyed by the bits of (v, x') that ρs reads. Cloning an empty cache is the
/// cheap way to give every thread one (the masks are computed once).
#[derive(Clone)]
pub struct ReplyCache {
    words: usize,
    cur_mask: Vec<u64>,
    next_mask: Vec<u64>,
    sys_mask: Vec<u64>,
    index: HashMap<Vec<u64>, (u32, u32)>,
    replies: Vec<u64>,
    key: Vec<u64>,
    fresh: Vec<u64>,
    lookups: u64,
    hits: u64,
    enabled: bool,
}

impl ReplyCache {
    /// A cache for the replies of `sys_safety` over `vocab`.
    pub fn new(arena: &FormulaArena, sys_safety: &[NodeId], vocab: &Vocabulary) -> ReplyCache {
        let words = vocab.words();
        let mut cur_mask = vec![0u64; words];
        let mut next_mask = vec![0u64; words];
        let mut sys_mask = vec![0u64; words];
        for v in vocab.sys_vars() {
            set_bit(&mut sys_mask, v.index(), true);
        }
        for &f in sys_safety {
            for (v, primed) in arena.support(f) {
                if !primed {
                    set_bit(&mut cur_mask, v.index(), true);
                } else if vocab.player(v) == Player::Env {
                    set_bit(&mut next_mask, v.index(), true);
                }
            }
        }
        ReplyCache {
            words,
            cur_mask,
            next_mask,
            sys_mask,
            index: HashMap::new(),
            replies: Vec::new(),
            key: Vec::with_capacity(2 * words),
            fresh: Vec::new(),
            lookups: 0,
            hits: 0,
            enabled: true,
        }
    }

    /// Calls `f` with every legal next state (x', y') after state `cur` and move `xn`
    /// (system bits of `xn` zero), like `sys.for_each(cur, xn, ..)`; `false` from `f`
    /// stops early and is returned.
    pub fn for_each(
        &mut self,
        sys: &FastEnumerator,
        ws: &mut FastWorkspace,
        cur: &[u64],
        xn: &[u64],
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        if !self.enabled {
            return sys.for_each(cur, xn, ws, f);
        }
        self.lookups += 1;
        // A quarter of hits already pays: a replay costs a fraction of a search (in
        // skill games every key comes twice, once per value of an input ρs ignores).
        if self.lookups == TRIAL_LOOKUPS && self.hits * 4 < self.lookups {
            // Keys rarely repeat: every choice node reads different bits.
            self.enabled = false;
            self.index = HashMap::new();
            self.replies = Vec::new();
            return sys.for_each(cur, xn, ws, f);
        }
        self.key.clear();
        self.key
            .extend(cur.iter().zip(&self.cur_mask).map(|(a, m)| a & m));
        self.key
            .extend(xn.iter().zip(&self.next_mask).map(|(a, m)| a & m));
        let w = self.words;
        if let Some(&(start, len)) = self.index.get(self.key.as_slice()) {
            self.hits += 1;
            let mut next = vec![0u64; w];
            for r in 0..len as usize {
                let at = (start as usize + r) * w;
                for i in 0..w {
                    next[i] = xn[i] | self.replies[at + i];
                }
                if !f(&next) {
                    return false;
                }
            }
            return true;
        }
        let mut fresh = std::mem::take(&mut self.fresh);
        fresh.clear();
        let sys_mask = &self.sys_mask;
        let done = sys.for_each(cur, xn, ws, &mut |next: &[u64]| {
            fresh.extend(next.iter().zip(sys_mask).map(|(a, m)| a & m));
            f(next)
        });
        // Only a complete enumeration may be replayed later.
        if done && self.replies.len() + fresh.len() <= MAX_WORDS {
            let start = (self.replies.len() / w) as u32;
            let len = (fresh.len() / w) as u32;
            self.replies.extend_from_slice(&fresh);
            self.index.insert(self.key.clone(), (start, len));
        }
        self.fresh = fresh;
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::structured;

    fn sorted(mut v: Vec<Vec<u64>>) -> Vec<Vec<u64>> {
        v.sort();
        v
    }

    /// Over every reachable state and move of a skill game, replies replayed from the
    /// cache equal a fresh enumeration, on the first (filling) and second (replayed) use.
    #[test]
    fn cached_replies_equal_fresh_enumeration() {
        let text = include_str!("../../datasets/examples/pickplace_2x3.structuredslugs");
        let spec = structured::parse(text, "pickplace_2x3").expect("bundled example parses");
        let words = spec.vocab.words();
        let n = spec.vocab.len();
        let env = FastEnumerator::new(
            &spec.arena,
            &spec.env_safety(),
            spec.vocab.env_vars().collect(),
            words,
            n,
        );
        let sys_safety = spec.sys_safety();
        let sys = FastEnumerator::new(
            &spec.arena,
            &sys_safety,
            spec.vocab.sys_vars().collect(),
            words,
            n,
        );
        let mut cache = ReplyCache::new(&spec.arena, &sys_safety, &spec.vocab);
        let (mut ws, mut ws2) = (FastWorkspace::default(), FastWorkspace::default());
        let graph = crate::game::graph::explore(&spec, 1 << 20, 1 << 30).expect("small game");
        for s in 0..graph.n_states() as u32 {
            let cur = graph.states.get(s).to_vec();
            let mut moves = Vec::new();
            env.for_each(&cur, &vec![0; words], &mut ws, &mut |x| {
                moves.push(x.to_vec());
                true
            });
            for x in moves {
                let mut direct = Vec::new();
                sys.for_each(&cur, &x, &mut ws2, &mut |y| {
                    direct.push(y.to_vec());
                    true
                });
                for _ in 0..2 {
                    let mut cached = Vec::new();
                    cache.for_each(&sys, &mut ws2, &cur, &x, &mut |y| {
                        cached.push(y.to_vec());
                        true
                    });
                    assert_eq!(sorted(cached), sorted(direct.clone()));
                }
            }
        }
        assert!(cache.hits > 0, "the cache was never hit");
    }
}
