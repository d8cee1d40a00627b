//! Random edits of seed files, shared by the parser fuzzers.

use proptest::prelude::*;

/// One edit of a seed file.
#[derive(Clone, Debug)]
pub enum Mutation {
    Flip(usize, u8),
    Insert(usize, u8),
    InsertToken(usize, usize),
    Delete(usize, usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Truncate(usize),
}

/// A random edit; token insertions pick one of `tokens` tokens.
pub fn mutation(tokens: usize) -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Insert(p, b)),
        (any::<usize>(), 0..tokens).prop_map(|(p, t)| Mutation::InsertToken(p, t)),
        (any::<usize>(), 1..64usize).prop_map(|(p, n)| Mutation::Delete(p, n)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// `b` with edit `m` applied; `InsertToken` indexes `tokens`.
pub fn apply(mut b: Vec<u8>, m: &Mutation, tokens: &[&str]) -> Vec<u8> {
    let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
    match *m {
        Mutation::Flip(p, x) if !b.is_empty() => {
            let i = p % b.len();
            b[i] ^= x | 1;
        }
        Mutation::Flip(..) => {}
        Mutation::Insert(p, x) => {
            let i = at(p, b.len());
            b.insert(i, x);
        }
        Mutation::InsertToken(p, t) => {
            let i = at(p, b.len());
            b.splice(i..i, tokens[t].bytes());
        }
        Mutation::Delete(p, n) => {
            let i = at(p, b.len());
            let j = (i + n).min(b.len());
            b.drain(i..j);
        }
        Mutation::DuplicateLine(p) | Mutation::SwapLines(p, _) => {
            let mut lines: Vec<Vec<u8>> = b.split(|&c| c == b'\n').map(|l| l.to_vec()).collect();
            let i = p % lines.len();
            if let Mutation::SwapLines(_, q) = *m {
                let j = q % lines.len();
                lines.swap(i, j);
            } else {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            b = lines.join(&b'\n');
        }
        Mutation::Truncate(p) => {
            let i = at(p, b.len());
            b.truncate(i);
        }
    }
    b
}
