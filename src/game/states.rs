//! Interning of packed states: every distinct valuation is stored once in one flat word
//! array and gets a dense `u32` id. The same store interns any fixed-width word strings
//! (exploration uses one for the keys of reply sets).

use hashbrown::HashTable;
use std::hash::{BuildHasher, Hasher};

/// The reachable states of a game, as packed words, with an index from valuation to id.
#[derive(Debug)]
pub struct StateStore {
    words: usize,
    data: Vec<u64>,
    /// (id, hash) per stored item: growing the table reuses the hashes instead of
    /// rehashing every item's words.
    index: HashTable<(u32, u32)>,
    hasher: hashbrown::DefaultHashBuilder,
}

impl StateStore {
    /// An empty store for states of `words` u64 words.
    pub fn new(words: usize) -> StateStore {
        StateStore {
            words,
            data: Vec::new(),
            index: HashTable::new(),
            hasher: hashbrown::DefaultHashBuilder::default(),
        }
    }

    fn hash_with(hasher: &hashbrown::DefaultHashBuilder, s: &[u64]) -> u32 {
        let mut h = hasher.build_hasher();
        for w in s {
            h.write_u64(*w);
        }
        let h = h.finish();
        (h >> 32) as u32 ^ h as u32
    }

    /// The table hash of a stored 32-bit hash: spread over all 64 bits (hashbrown
    /// takes the bucket from the low bits and the tag from the high ones).
    #[inline]
    fn spread(h: u32) -> u64 {
        (h as u64 | 1 << 32).wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }

    /// The hash of `state` for [`StateStore::intern_hashed`]; it only reads the store,
    /// so other threads may compute it while the store is shared.
    pub fn hash(&self, state: &[u64]) -> u32 {
        Self::hash_with(&self.hasher, state)
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.data.len() / self.words
    }

    /// True when no state is stored.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Words per state.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The packed valuation of state `id`.
    pub fn get(&self, id: u32) -> &[u64] {
        let s = id as usize * self.words;
        &self.data[s..s + self.words]
    }

    /// The words of the states `ids`, one after the other.
    pub fn words_of(&self, ids: std::ops::Range<usize>) -> &[u64] {
        &self.data[ids.start * self.words..ids.end * self.words]
    }

    /// The id of `state`, interning it if new; the flag says whether it was new.
    pub fn intern(&mut self, state: &[u64]) -> (u32, bool) {
        let h = self.hash(state);
        self.intern_hashed(state, h)
    }

    /// [`StateStore::intern`] with `h == self.hash(state)` computed beforehand.
    pub fn intern_hashed(&mut self, state: &[u64], h: u32) -> (u32, bool) {
        debug_assert_eq!(state.len(), self.words);
        debug_assert_eq!(h, self.hash(state));
        let (data, words) = (&mut self.data, self.words);
        let id = (data.len() / words.max(1)) as u32;
        // One probe finds the state or the slot for it.
        match self.index.entry(
            Self::spread(h),
            |&(id, hid)| {
                let s = id as usize * words;
                hid == h && &data[s..s + words] == state
            },
            |&(_, hid)| Self::spread(hid),
        ) {
            hashbrown::hash_table::Entry::Occupied(o) => (o.get().0, false),
            hashbrown::hash_table::Entry::Vacant(v) => {
                v.insert((id, h));
                data.extend_from_slice(state);
                (id, true)
            }
        }
    }

    /// Makes room for `more` states without growing the index or the words again.
    pub fn reserve(&mut self, more: usize) {
        self.data.reserve(more * self.words);
        self.index.reserve(more, |&(_, hid)| Self::spread(hid));
    }

    /// The id of `state` if it is stored.
    pub fn find(&self, state: &[u64]) -> Option<u32> {
        self.find_hashed(state, self.hash(state))
    }

    /// [`StateStore::find`] with `h == self.hash(state)` computed beforehand.
    pub fn find_hashed(&self, state: &[u64], h: u32) -> Option<u32> {
        let words = self.words;
        self.index
            .find(Self::spread(h), |&(id, hid)| {
                let s = id as usize * words;
                hid == h && &self.data[s..s + words] == state
            })
            .map(|&(id, _)| id)
    }

    /// The stored words, `words()` per id in id order (the index is dropped).
    pub fn into_words(self) -> Vec<u64> {
        self.data
    }

    /// Approximate heap bytes used.
    pub fn heap_bytes(&self) -> usize {
        self.data.capacity() * 8 + self.index.capacity() * 9
    }
}
