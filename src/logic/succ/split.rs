//! Independent components of a compiled conjunction, and a per-thread cache of their
//! solutions ([`SplitCache`]).
//!
//! After CNF conversion, every clause and general part constrains some free positions
//! and reads some fixed slots. Free positions linked (transitively) by a constraint form
//! a *component*; constraints with no free position at all form the *global* part. The
//! solution set of a call is then the product of the components' solution sets, and a
//! component's solutions depend only on the fixed slots its own constraints read. In a
//! skill game's environment safety every object's location bits are one component,
//! reading that object's current location and the skill bits: a few thousand distinct
//! keys for millions of states, where the key of the whole enumeration (every bit ρe
//! reads) would repeat only for states differing in unread bits.
//!
//! Order. [`FastEnumerator::for_each`] reports solutions in increasing lexicographic
//! order of the order positions' values, false before true (its DFS decides open
//! positions in order, false first, and never revisits a position before the split).
//! With the order in increasing variable index, that is the order of the packed words
//! compared from word 0 and, inside a word, from the lowest bit: a product of cached
//! components, sorted that way, is the very sequence the enumerator would produce.

use super::{FastEnumerator, FastWorkspace};
use hashbrown::HashMap;
use std::cmp::Ordering;

/// Lookups after which the hit rate is judged.
const TRIAL_LOOKUPS: u64 = 4096;
/// Words of cached keys and solutions beyond which the cache stops growing (32 MiB).
const MAX_WORDS: usize = 4 << 20;

/// The components of a [`FastEnumerator`]'s constraints.
#[derive(Clone, Debug)]
pub(super) struct Split {
    words: usize,
    /// Number of components with free positions; the global part has index `n_comp`.
    n_comp: usize,
    /// Fixed slots read per component and by the global part: `2 * words` each.
    read: Vec<u64>,
    /// The order variables of each component: `words` each.
    vars: Vec<u64>,
    /// All order variables.
    order_mask: Vec<u64>,
    /// The order is in increasing variable index (else the product's order could not
    /// be the enumerator's, and the cache passes every call through).
    increasing: bool,
}

/// Constraints as (free positions, fixed slots read), stored flat so that thousands
/// of clauses cost no allocation each.
#[derive(Default, Debug)]
pub(super) struct Constraints {
    free: Vec<u32>,
    fixed: Vec<u32>,
    /// Per constraint: the ends of its free positions and of its fixed slots.
    ends: Vec<(u32, u32)>,
}

impl Constraints {
    /// Appends one constraint.
    pub(super) fn push(
        &mut self,
        free: impl IntoIterator<Item = u32>,
        fixed: impl IntoIterator<Item = u32>,
    ) {
        self.free.extend(free);
        self.fixed.extend(fixed);
        self.ends
            .push((self.free.len() as u32, self.fixed.len() as u32));
    }

    /// The constraints in the order they were pushed.
    pub(super) fn iter(&self) -> impl Iterator<Item = (&[u32], &[u32])> + '_ {
        let mut start = (0usize, 0usize);
        self.ends.iter().map(move |&(f, x)| {
            let (f, x) = (f as usize, x as usize);
            let r = (&self.free[start.0..f], &self.fixed[start.1..x]);
            start = (f, x);
            r
        })
    }
}

/// Union-find root of `i`, with path halving.
fn root(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[parent[i as usize] as usize];
        parent[i as usize] = p;
        i = p;
    }
    i
}

impl Split {
    /// The components of the constraints `(free positions, fixed slots read)` over the
    /// variables `order` (position `p` is variable `order[p]`), on `words`-word states.
    pub(super) fn new(words: usize, order: &[u32], constraints: &Constraints) -> Split {
        let n = order.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for (free, _) in constraints.iter() {
            if let Some((&first, rest)) = free.split_first() {
                // `a` stays the root of everything joined so far: each union links two
                // roots, the smaller one winning, so component numbering is by first
                // position.
                let mut a = root(&mut parent, first);
                for &p in rest {
                    let b = root(&mut parent, p);
                    if a != b {
                        let (lo, hi) = (a.min(b), a.max(b));
                        parent[hi as usize] = lo;
                        a = lo;
                    }
                }
            }
        }
        let mut comp_of_root = vec![u32::MAX; n];
        let mut comp_of = vec![0u32; n];
        let mut n_comp = 0usize;
        for p in 0..n as u32 {
            let r = root(&mut parent, p) as usize;
            if comp_of_root[r] == u32::MAX {
                comp_of_root[r] = n_comp as u32;
                n_comp += 1;
            }
            comp_of[p as usize] = comp_of_root[r];
        }
        let w2 = 2 * words;
        let mut read = vec![0u64; (n_comp + 1) * w2];
        let mut vars = vec![0u64; n_comp * words];
        let mut order_mask = vec![0u64; words];
        for (p, &v) in order.iter().enumerate() {
            let v = v as usize;
            vars[comp_of[p] as usize * words + v / 64] |= 1 << (v % 64);
            order_mask[v / 64] |= 1 << (v % 64);
        }
        for (free, fixed) in constraints.iter() {
            let c = free
                .first()
                .map_or(n_comp, |&p| comp_of[p as usize] as usize);
            for &s in fixed {
                read[c * w2 + s as usize / 64] |= 1 << (s % 64);
            }
        }
        Split {
            words,
            n_comp,
            read,
            vars,
            order_mask,
            increasing: order.windows(2).all(|w| w[0] < w[1]),
        }
    }

    /// The order variables as a mask over `words` words.
    pub(super) fn order_mask(&self) -> &[u64] {
        &self.order_mask
    }

    /// Number of components with free positions.
    pub(super) fn components(&self) -> usize {
        self.n_comp
    }
}

/// Words of the longest key stored inline ([`KeyMap::Four`]).
const SHORT: usize = 4;

/// A short key of exactly `N` words. It hashes word by word (an array of `u64` would
/// hash as bytes, through the hasher's slow path).
#[derive(Clone, Copy, PartialEq, Eq)]
struct ShortKey<const N: usize>([u64; N]);

impl<const N: usize> ShortKey<N> {
    #[inline]
    fn of(key: &[u64]) -> ShortKey<N> {
        let mut k = [0u64; N];
        k.copy_from_slice(key);
        ShortKey(k)
    }
}

impl<const N: usize> std::hash::Hash for ShortKey<N> {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        for &w in &self.0 {
            h.write_u64(w);
        }
    }
}

/// A multiply-rotate hasher for word keys: the keys here are a few machine words, in
/// per-thread tables that no adversary fills, so a strong hash only costs time.
#[derive(Default, Clone, Copy)]
struct WordHasher(u64);

impl std::hash::Hasher for WordHasher {
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }

    #[inline]
    fn write_u64(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(23) ^ w).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }

    #[inline]
    fn finish(&self) -> u64 {
        // hashbrown takes the bucket from the low bits and the tag from the top ones.
        let h = self.0 ^ (self.0 >> 32);
        h.wrapping_mul(0xD6E8_FEB8_6659_FD93) ^ (h >> 29)
    }
}

type WordBuild = std::hash::BuildHasherDefault<WordHasher>;

/// A hash map from word strings of one fixed length: the empty key is a single slot,
/// keys of up to [`SHORT`] words are stored inline at their exact length and compared
/// without a call, longer ones boxed.
enum KeyMap<V> {
    Empty(Option<V>),
    One(HashMap<ShortKey<1>, V, WordBuild>),
    Two(HashMap<ShortKey<2>, V, WordBuild>),
    Four(HashMap<ShortKey<SHORT>, V, WordBuild>),
    Long(HashMap<Box<[u64]>, V>),
}

impl<V: Copy> KeyMap<V> {
    /// A map for keys of `len` words; `len` is then fixed.
    fn new(len: usize) -> KeyMap<V> {
        match len {
            0 => KeyMap::Empty(None),
            1 => KeyMap::One(HashMap::default()),
            2 => KeyMap::Two(HashMap::default()),
            3..=SHORT => KeyMap::Four(HashMap::default()),
            _ => KeyMap::Long(HashMap::new()),
        }
    }

    /// A three-word key padded with a zero word (all keys of a map have one length).
    #[inline]
    fn four(key: &[u64]) -> ShortKey<SHORT> {
        let mut k = [0u64; SHORT];
        k[..key.len()].copy_from_slice(key);
        ShortKey(k)
    }

    #[inline]
    fn get(&self, key: &[u64]) -> Option<V> {
        match self {
            KeyMap::Empty(v) => *v,
            KeyMap::One(m) => m.get(&ShortKey::of(key)).copied(),
            KeyMap::Two(m) => m.get(&ShortKey::of(key)).copied(),
            KeyMap::Four(m) => m.get(&Self::four(key)).copied(),
            KeyMap::Long(m) => m.get(key).copied(),
        }
    }

    fn insert(&mut self, key: &[u64], v: V) {
        match self {
            KeyMap::Empty(slot) => *slot = Some(v),
            KeyMap::One(m) => {
                m.insert(ShortKey::of(key), v);
            }
            KeyMap::Two(m) => {
                m.insert(ShortKey::of(key), v);
            }
            KeyMap::Four(m) => {
                m.insert(Self::four(key), v);
            }
            KeyMap::Long(m) => {
                m.insert(key.into(), v);
            }
        }
    }

    fn len(&self) -> usize {
        match self {
            KeyMap::Empty(v) => usize::from(v.is_some()),
            KeyMap::One(m) => m.len(),
            KeyMap::Two(m) => m.len(),
            KeyMap::Four(m) => m.len(),
            KeyMap::Long(m) => m.len(),
        }
    }
}

/// Where a key reads its words: (word index into `fixed ++ base`, mask) pairs.
#[derive(Default)]
struct KeyWords {
    at: Vec<u32>,
    mask: Vec<u64>,
}

impl KeyWords {
    fn push(&mut self, i: usize, m: u64) {
        self.at.push(i as u32);
        self.mask.push(m);
    }

    fn len(&self) -> usize {
        self.at.len()
    }

    /// Appends the masked words of a call (`word(i)` is word `i` of `fixed ++ base`).
    fn extend_into(&self, key: &mut Vec<u64>, word: &impl Fn(usize) -> u64) {
        key.extend(
            self.at
                .iter()
                .zip(&self.mask)
                .map(|(&i, &m)| word(i as usize) & m),
        );
    }
}

/// The cached solutions of one component (or of the global part).
struct Comp {
    /// The key starts with the id of the call's shared words (see [`SplitCache`]).
    uses_shared: bool,
    /// The words the component reads beyond the shared ones.
    own: KeyWords,
    /// Key → (first solution, number of solutions) in `sols`.
    index: KeyMap<(u32, u32)>,
    /// Solutions restricted to the component's variables, `words` each.
    sols: Vec<u64>,
}

impl Comp {
    /// This component's key for a call whose shared words have id `shared`, written
    /// into `key`.
    fn key_into(&self, key: &mut Vec<u64>, shared: u32, word: &impl Fn(usize) -> u64) {
        key.clear();
        if self.uses_shared {
            key.push(shared as u64);
        }
        self.own.extend_into(key, word);
    }
}

/// Per-thread cache of component solutions for one [`FastEnumerator`]: calls through
/// it report the same solutions in the same order as [`FastEnumerator::for_each`]. It
/// switches itself off when whole calls rarely hit (then it would only cost time and
/// memory), and stops growing beyond a fixed number of words.
///
/// Bits that several components read (in a skill game every object's component reads
/// every skill bit) are looked up once per call: those *shared words* get an id, and
/// each such component's key is that id plus its own words, a couple of words instead
/// of the whole state.
#[derive(Default)]
pub struct SplitCache {
    comps: Vec<Comp>,
    /// The shared words and their ids.
    shared: KeyWords,
    shared_ids: Option<KeyMap<u32>>,
    ready: bool,
    enabled: bool,
    lookups: u64,
    hits: u64,
    words_used: usize,
    key: Vec<u64>,
    /// Per component, the (start, len) found for this call.
    found: Vec<(u32, u32)>,
    /// Per component, whether this call missed it.
    missed: Vec<bool>,
    /// Solutions of this call: the product on a hit, the enumeration on a miss.
    out: Vec<u64>,
    order: Vec<u32>,
    digits: Vec<u32>,
    proj: Vec<u64>,
}

/// Lexicographic comparison of packed solutions in the enumerator's order: from word
/// 0, inside a word from the lowest bit, false before true.
pub(super) fn lex(a: &[u64], b: &[u64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        let d = x ^ y;
        if d != 0 {
            let low = d & d.wrapping_neg();
            return if x & low == 0 {
                Ordering::Less
            } else {
                Ordering::Greater
            };
        }
    }
    Ordering::Equal
}

impl SplitCache {
    /// An empty cache; it learns the enumerator's components on its first call, and
    /// must then be used with that enumerator only.
    pub fn new() -> SplitCache {
        SplitCache::default()
    }

    fn prepare(&mut self, en: &FastEnumerator) {
        let s = &en.split;
        let w2 = 2 * s.words;
        let read = |c: usize, i: usize| s.read[c * w2 + i];
        // A word's shared bits: those every component reading the word reads, when at
        // least two do.
        let common: Vec<u64> = (0..w2)
            .map(|i| {
                let readers: Vec<u64> = (0..=s.n_comp)
                    .map(|c| read(c, i))
                    .filter(|&m| m != 0)
                    .collect();
                if readers.len() < 2 {
                    0
                } else {
                    readers.iter().fold(!0, |a, &m| a & m)
                }
            })
            .collect();
        self.shared = KeyWords::default();
        for (i, &m) in common.iter().enumerate() {
            if m != 0 {
                self.shared.push(i, m);
            }
        }
        self.shared_ids = Some(KeyMap::new(self.shared.len()));
        self.comps = (0..=s.n_comp)
            .map(|c| {
                let mut own = KeyWords::default();
                let mut uses_shared = false;
                for (i, &common) in common.iter().enumerate() {
                    let m = read(c, i);
                    uses_shared |= m & common != 0;
                    if m & !common != 0 {
                        own.push(i, m & !common);
                    }
                }
                Comp {
                    uses_shared,
                    index: KeyMap::new(own.len() + usize::from(uses_shared)),
                    own,
                    sols: Vec::new(),
                }
            })
            .collect();
        self.enabled = s.increasing && !en.always_false && s.words > 0;
        self.ready = true;
    }

    /// Lookups and hits (whole calls answered from the cache) so far.
    pub fn hit_rate(&self) -> (u64, u64) {
        (self.lookups, self.hits)
    }

    /// [`FastEnumerator::for_each`] through the cache: the same solutions, in the same
    /// order, with the same result.
    pub fn for_each(
        &mut self,
        en: &FastEnumerator,
        fixed: &[u64],
        base: &[u64],
        ws: &mut FastWorkspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        if !self.ready {
            self.prepare(en);
        }
        if !self.enabled {
            return en.for_each(fixed, base, ws, f);
        }
        self.lookups += 1;
        if self.lookups == TRIAL_LOOKUPS && self.hits * 2 < self.lookups {
            self.enabled = false;
            self.comps = Vec::new();
            self.shared_ids = None;
            return en.for_each(fixed, base, ws, f);
        }
        let s = &en.split;
        let w = s.words;
        let word = |i: usize| -> u64 {
            if i < w {
                fixed.get(i).copied().unwrap_or(0)
            } else {
                base.get(i - w).copied().unwrap_or(0)
            }
        };
        let n = self.comps.len();
        self.found.clear();
        self.missed.clear();
        self.key.clear();
        self.shared.extend_into(&mut self.key, &word);
        // u32::MAX: these shared words are new, so every component reading them misses.
        let shared = self
            .shared_ids
            .as_ref()
            .and_then(|ids| ids.get(&self.key))
            .unwrap_or(u32::MAX);
        let mut all_hit = true;
        for comp in &self.comps {
            let hit = if comp.uses_shared && shared == u32::MAX {
                None
            } else {
                comp.key_into(&mut self.key, shared, &word);
                comp.index.get(&self.key)
            };
            match hit {
                Some(r) => {
                    self.found.push(r);
                    self.missed.push(false);
                }
                None => {
                    self.found.push((0, 0));
                    self.missed.push(true);
                    all_hit = false;
                }
            }
        }
        self.out.clear();
        if all_hit {
            self.hits += 1;
            // The product of the components' solutions over the base's other bits.
            let mut rest = std::mem::take(&mut self.proj);
            rest.clear();
            rest.extend((0..w).map(|i| base.get(i).copied().unwrap_or(0) & !s.order_mask[i]));
            self.digits.clear();
            self.digits.resize(n - 1, 0);
            if self.found[..n - 1].iter().all(|&(_, len)| len > 0) {
                loop {
                    let at = self.out.len();
                    self.out.extend_from_slice(&rest);
                    for (c, &d) in self.digits.iter().enumerate() {
                        let (start, _) = self.found[c];
                        let sol = &self.comps[c].sols[(start + d) as usize * w..][..w];
                        for (o, &v) in self.out[at..].iter_mut().zip(sol) {
                            *o |= v;
                        }
                    }
                    // Next digit vector (mixed radix); done when it wraps.
                    let mut c = 0;
                    loop {
                        if c == n - 1 {
                            break;
                        }
                        self.digits[c] += 1;
                        if self.digits[c] < self.found[c].1 {
                            break;
                        }
                        self.digits[c] = 0;
                        c += 1;
                    }
                    if c == n - 1 {
                        break;
                    }
                }
            }
            self.proj = rest;
            let count = self.out.len() / w;
            self.order.clear();
            self.order.extend(0..count as u32);
            let out = &self.out;
            if count > 1 {
                self.order.sort_unstable_by(|&a, &b| {
                    lex(&out[a as usize * w..][..w], &out[b as usize * w..][..w])
                });
            }
            for &i in &self.order {
                if !f(&out[i as usize * w..][..w]) {
                    return false;
                }
            }
            return true;
        }

        // A miss: enumerate, report as we go, and remember the components missed.
        let mut out = std::mem::take(&mut self.out);
        let done = en.for_each(fixed, base, ws, &mut |sol: &[u64]| {
            out.extend_from_slice(sol);
            f(sol)
        });
        let count = out.len() / w;
        // Only a complete, non-empty enumeration shows every component's own solutions
        // (an empty product hides which factor was empty).
        if done && !ws.interrupted && count > 0 && self.words_used < MAX_WORDS {
            let mut shared = shared;
            if shared == u32::MAX {
                if let Some(ids) = self.shared_ids.as_mut() {
                    self.key.clear();
                    self.shared.extend_into(&mut self.key, &word);
                    shared = ids.len() as u32;
                    ids.insert(&self.key, shared);
                    self.words_used += self.key.len() + 2;
                }
            }
            for c in 0..n {
                if !self.missed[c] {
                    continue;
                }
                self.comps[c].key_into(&mut self.key, shared, &word);
                let comp = &mut self.comps[c];
                let start = (comp.sols.len() / w) as u32;
                if c < n - 1 {
                    let vars = &s.vars[c * w..(c + 1) * w];
                    self.proj.clear();
                    for sol in out.chunks_exact(w) {
                        self.proj.extend(sol.iter().zip(vars).map(|(a, m)| a & m));
                    }
                    let mut rows: Vec<&[u64]> = self.proj.chunks_exact(w).collect();
                    rows.sort_unstable_by(|a, b| lex(a, b));
                    rows.dedup();
                    for r in rows {
                        comp.sols.extend_from_slice(r);
                    }
                }
                let len = (comp.sols.len() / w) as u32 - start;
                self.words_used += self.key.len() + len as usize * w + 4;
                comp.index.insert(&self.key, (start, len));
            }
        }
        self.out = out;
        done
    }
}
