//! Which entries of the repair game's reply sets lead into which candidate's states.
//!
//! A reply set of the whole repair game holds replies into the states of every
//! candidate applicable there (hundreds), but a sub-game switches on only a few. The
//! index lists, per reply set, the entries into states that run no candidate and, apart
//! and sorted by candidate, the entries into each candidate's states, so that building
//! a sub-game and reading a cut look only at the entries of the candidates that matter.

use crate::game::Graph;

/// Entries per reply set: those into states running no candidate, and those into
/// candidates' states by candidate.
pub struct EntryIndex {
    base_start: Vec<u32>,
    base: Vec<u32>,
    cand_start: Vec<u32>,
    /// (candidate, entry), sorted, per reply set.
    cand: Vec<(u32, u32)>,
}

impl EntryIndex {
    /// The index of `g`, where `candidate_at(t)` is the candidate running in state `t`.
    pub fn new(g: &Graph, candidate_at: &dyn Fn(u32) -> Option<usize>) -> EntryIndex {
        let mut idx = EntryIndex {
            base_start: vec![0],
            base: Vec::new(),
            cand_start: vec![0],
            cand: Vec::new(),
        };
        for r in 0..g.n_sets() as u32 {
            let from = idx.cand.len();
            for e in g.entries(r) {
                match candidate_at(g.entry_target[e as usize]) {
                    None => idx.base.push(e),
                    Some(c) => idx.cand.push((c as u32, e)),
                }
            }
            idx.cand[from..].sort_unstable();
            idx.base_start.push(idx.base.len() as u32);
            idx.cand_start.push(idx.cand.len() as u32);
        }
        idx
    }

    /// The entries of reply set `r` into candidates' states, sorted by candidate.
    pub fn candidate_entries(&self, r: u32) -> &[(u32, u32)] {
        &self.cand[self.cand_start[r as usize] as usize..self.cand_start[r as usize + 1] as usize]
    }

    /// Appends to `out`, in increasing order, the entries of reply set `r` into states
    /// that run no candidate or a candidate of `on` (sorted).
    pub fn entries_for(&self, r: u32, on: &[usize], out: &mut Vec<u32>) {
        let base = &self.base
            [self.base_start[r as usize] as usize..self.base_start[r as usize + 1] as usize];
        out.extend_from_slice(base);
        let cands = self.candidate_entries(r);
        let before = out.len();
        for &c in on {
            let c = c as u32;
            let lo = cands.partition_point(|&(d, _)| d < c);
            out.extend(
                cands[lo..]
                    .iter()
                    .take_while(|&&(d, _)| d == c)
                    .map(|&(_, e)| e),
            );
        }
        if out.len() > before {
            out.sort_unstable();
        }
    }
}
