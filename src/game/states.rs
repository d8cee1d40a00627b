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
    index: HashTable<u32>,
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

    fn hash(hasher: &hashbrown::DefaultHashBuilder, s: &[u64]) -> u64 {
        let mut h = hasher.build_hasher();
        for w in s {
            h.write_u64(*w);
        }
        h.finish()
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

    /// The id of `state`, interning it if new; the flag says whether it was new.
    pub fn intern(&mut self, state: &[u64]) -> (u32, bool) {
        debug_assert_eq!(state.len(), self.words);
        let h = Self::hash(&self.hasher, state);
        let (data, words) = (&self.data, self.words);
        if let Some(&id) = self.index.find(h, |&id| {
            let s = id as usize * words;
            &data[s..s + words] == state
        }) {
            return (id, false);
        }
        let id = self.len() as u32;
        self.data.extend_from_slice(state);
        let (data, hasher) = (&self.data, &self.hasher);
        self.index.insert_unique(h, id, |&id| {
            let s = id as usize * words;
            Self::hash(hasher, &data[s..s + words])
        });
        (id, true)
    }

    /// The id of `state` if it is stored.
    pub fn find(&self, state: &[u64]) -> Option<u32> {
        let h = Self::hash(&self.hasher, state);
        let words = self.words;
        self.index
            .find(h, |&id| {
                let s = id as usize * words;
                &self.data[s..s + words] == state
            })
            .copied()
    }

    /// The stored words, `words()` per id in id order (the index is dropped).
    pub fn into_words(self) -> Vec<u64> {
        self.data
    }

    /// Approximate heap bytes used.
    pub fn heap_bytes(&self) -> usize {
        self.data.capacity() * 8 + self.index.capacity() * 5
    }
}
