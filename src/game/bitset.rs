//! Fixed-size sets of dense ids (states, choice nodes, edges) as packed u64 words.

/// A set of ids `0..len`, one bit each.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct BitSet {
    words: Vec<u64>,
    len: usize,
}

impl BitSet {
    /// The empty set over `0..len`.
    pub fn new(len: usize) -> BitSet {
        BitSet {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    /// The full set `0..len`.
    pub fn full(len: usize) -> BitSet {
        let mut s = BitSet {
            words: vec![u64::MAX; len.div_ceil(64)],
            len,
        };
        s.trim();
        s
    }

    fn trim(&mut self) {
        let r = self.len % 64;
        if r != 0 {
            if let Some(w) = self.words.last_mut() {
                *w &= (1u64 << r) - 1;
            }
        }
    }

    /// The universe size.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the universe is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends one element position to the universe, a member when `v`; used to build
    /// edge labels while edges are discovered.
    #[inline]
    pub fn push(&mut self, v: bool) {
        if self.len.is_multiple_of(64) {
            self.words.push(0);
        }
        if v {
            self.words[self.len >> 6] |= 1u64 << (self.len & 63);
        }
        self.len += 1;
    }

    /// Heap bytes used.
    pub fn heap_bytes(&self) -> usize {
        self.words.capacity() * 8
    }

    /// Membership.
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        (self.words[i >> 6] >> (i & 63)) & 1 == 1
    }

    /// Adds `i`; returns whether it was new.
    #[inline]
    pub fn insert(&mut self, i: usize) -> bool {
        let w = &mut self.words[i >> 6];
        let m = 1u64 << (i & 63);
        let new = *w & m == 0;
        *w |= m;
        new
    }

    /// Removes `i`; returns whether it was present.
    #[inline]
    pub fn remove(&mut self, i: usize) -> bool {
        let w = &mut self.words[i >> 6];
        let m = 1u64 << (i & 63);
        let had = *w & m != 0;
        *w &= !m;
        had
    }

    /// Number of members.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// `self ∪= other`.
    pub fn union_with(&mut self, other: &BitSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a |= *b;
        }
    }

    /// `self ∩= other`.
    pub fn intersect_with(&mut self, other: &BitSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= *b;
        }
    }

    /// Whether `self ⊆ other`.
    pub fn is_subset(&self, other: &BitSet) -> bool {
        self.words
            .iter()
            .zip(&other.words)
            .all(|(a, b)| a & !b == 0)
    }

    /// The members in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(wi, &w)| {
            let mut w = w;
            std::iter::from_fn(move || {
                if w == 0 {
                    None
                } else {
                    let b = w.trailing_zeros() as usize;
                    w &= w - 1;
                    Some(wi * 64 + b)
                }
            })
        })
    }
}

/// A [`BitSet`] whose members can be removed from many threads at once (one
/// propagation round of a parallel attractor); `&mut` access needs no atomics.
pub struct AtomicBits {
    words: Vec<std::sync::atomic::AtomicU64>,
    len: usize,
}

impl AtomicBits {
    /// The members of `s`.
    pub fn from_set(s: BitSet) -> AtomicBits {
        AtomicBits {
            words: s
                .words
                .into_iter()
                .map(std::sync::atomic::AtomicU64::new)
                .collect(),
            len: s.len,
        }
    }

    /// Back to a plain set.
    pub fn into_set(self) -> BitSet {
        BitSet {
            words: self.words.into_iter().map(|w| w.into_inner()).collect(),
            len: self.len,
        }
    }

    /// Removes `i`; returns whether it was present (true on exactly one thread when
    /// several remove it at once).
    #[inline]
    pub fn remove(&self, i: usize) -> bool {
        let m = 1u64 << (i & 63);
        self.words[i >> 6].fetch_and(!m, std::sync::atomic::Ordering::Relaxed) & m != 0
    }

    /// [`AtomicBits::remove`] without atomic instructions.
    #[inline]
    pub fn remove_mut(&mut self, i: usize) -> bool {
        let w = self.words[i >> 6].get_mut();
        let m = 1u64 << (i & 63);
        let had = *w & m != 0;
        *w &= !m;
        had
    }
}
