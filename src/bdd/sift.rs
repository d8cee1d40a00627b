//! Dynamic variable reordering for the OxiDD manager: Rudell's sifting over blocks.
//!
//! Every spec variable owns two adjacent levels, its current copy above its next copy
//! (see [`super::manager`]); a block is such a pair and blocks move as units (group
//! sifting), so renaming current ↔ next stays an order-preserving relabelling and the
//! frame axioms `x ↔ x'` stay linear. Each block in turn, largest first, is moved
//! through every block position, towards the nearer end first, and left where the
//! whole store had the fewest nodes; a direction is given up once the store grows past
//! [`MAX_GROWTH`] times the best size seen (CUDD's default, which Slugs runs with).
//!
//! Safety of the store: OxiDD's level swap aborts the process when the node store is
//! full, so a block swap is only started when the store has room for the most it can
//! create. Swapping adjacent levels U above L creates at most two new nodes per node
//! of U (the cofactors of its rewritten children) and leaves U's node count at most
//! doubled on its new level; the four level swaps that move block A (levels A0 A1)
//! below block B therefore create at most 2·a1 + 2·a0 + 4·a1 + 4·a0 = 6·|A| nodes.

use oxidd::{HasLevel, LevelNo, Manager};
use oxidd_core::LevelView;

/// The largest growth of the store, relative to the best size seen while one block
/// moves, before that block stops moving in its current direction.
pub const MAX_GROWTH: f64 = 1.2;

/// Nodes kept free beyond the bound of a block swap (terminals, rounding).
const SLACK: usize = 1 << 12;

/// What one sifting pass may use and what it did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SiftReport {
    /// Inner nodes before sifting.
    pub before: usize,
    /// Inner nodes after sifting.
    pub after: usize,
    /// Block swaps done (each is four level swaps).
    pub swaps: usize,
    /// Whether the pass stopped early (`stop` said so, or the store had no room).
    pub cut_short: bool,
}

/// One sifting pass over the blocks of `m`, which must have an even number of levels
/// with each block's current copy directly above its next copy. `capacity` is the
/// node store's size; `stop` is asked between block swaps and ends the pass when true
/// (every order reached is valid, so stopping anywhere is safe).
pub fn sift<M: Manager>(m: &mut M, capacity: usize, stop: &dyn Fn() -> bool) -> SiftReport
where
    M::InnerNode: HasLevel,
{
    let blocks = (m.num_levels() / 2) as usize;
    let before = m.num_inner_nodes();
    let mut report = SiftReport {
        before,
        after: before,
        ..SiftReport::default()
    };
    if blocks < 2 {
        return report;
    }
    m.reorder(|m| {
        let mut order: Vec<usize> = (0..blocks).collect();
        let sizes: Vec<usize> = (0..blocks).map(|b| block_size(m, b)).collect();
        order.sort_by_key(|&b| std::cmp::Reverse(sizes[b]));
        // Blocks are named by the variable at their upper level (even var numbers).
        let names: Vec<u32> = order
            .iter()
            .map(|&b| m.level_to_var((2 * b) as LevelNo))
            .collect();
        let mut sifter = Sifter {
            m,
            capacity,
            blocks,
            stop,
            report: &mut report,
        };
        for var in names {
            if !sifter.sift_block(var) {
                sifter.report.cut_short = true;
                break;
            }
        }
    });
    report.after = m.num_inner_nodes();
    report
}

/// Nodes at the two levels of block position `b`.
fn block_size<M: Manager>(m: &M, b: usize) -> usize {
    m.level((2 * b) as LevelNo).len() + m.level((2 * b + 1) as LevelNo).len()
}

/// The state of one sifting pass inside [`Manager::reorder`].
struct Sifter<'a, M: Manager> {
    m: &'a mut M,
    capacity: usize,
    blocks: usize,
    stop: &'a dyn Fn() -> bool,
    report: &'a mut SiftReport,
}

impl<M: Manager> Sifter<'_, M>
where
    M::InnerNode: HasLevel,
{
    /// Moves the block whose upper variable is `var` to its best position; false when
    /// the pass must end (asked to stop, or no room for a swap).
    fn sift_block(&mut self, var: u32) -> bool {
        let start = (self.m.var_to_level(var) / 2) as usize;
        let mut best = (self.m.num_inner_nodes(), start);
        let mut pos = start;
        let last = self.blocks - 1;
        let down_first = start >= self.blocks / 2;
        let ends = if down_first { [last, 0] } else { [0, last] };
        for end in ends {
            while pos != end {
                let next = if end > pos { pos + 1 } else { pos - 1 };
                if (self.stop)() || !self.swap(pos.min(next)) {
                    self.settle(pos, best.1);
                    return false;
                }
                pos = next;
                let size = self.m.num_inner_nodes();
                if size < best.0 {
                    best = (size, pos);
                }
                if size as f64 > MAX_GROWTH * best.0 as f64 {
                    break;
                }
            }
        }
        self.settle(pos, best.1)
    }

    /// Moves the block at `pos` back to `to`, even when `stop` asks to end (a pass cut
    /// short then never leaves a block where the store was larger than at its best
    /// position, and the moves back are at most the moves out); false if a swap had no
    /// room (the block then stays where it got to, which is still a valid order).
    fn settle(&mut self, mut pos: usize, to: usize) -> bool {
        while pos != to {
            let next = if to > pos { pos + 1 } else { pos - 1 };
            if !self.swap(pos.min(next)) {
                return false;
            }
            pos = next;
        }
        true
    }

    /// Swaps the blocks at positions `b` and `b + 1` if the store has room for the
    /// most the swap can create (see the module comment); false otherwise.
    fn swap(&mut self, b: usize) -> bool {
        let bound = 6 * block_size(&*self.m, b) + SLACK;
        if self.m.approx_num_inner_nodes() + bound > self.capacity {
            return false;
        }
        let l = (2 * b) as LevelNo;
        // Levels A0 A1 B0 B1 become B0 B1 A0 A1.
        for upper in [l + 1, l, l + 2, l + 1] {
            // SAFETY: called inside `Manager::reorder` on a manager we hold by `&mut`
            // (no concurrent access to any level); `upper + 1` is a level because
            // `b + 1 < blocks`.
            unsafe { oxidd_reorder::level_down(&*self.m, upper) };
        }
        self.report.swaps += 1;
        true
    }
}
