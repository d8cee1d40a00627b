//! All-solutions enumeration of a conjunction of formulas over one copy of the
//! variables, the others being fixed. Variables are assigned one at a time in a fixed
//! order; every conjunct that mentions the variable just assigned is re-evaluated
//! three-valued and the branch is cut as soon as one is false, so the work follows the
//! number of solutions (times the depth), never 2^n.

use super::eval::{set_bit, Partial, Program, Tri};
use super::formula::{FormulaArena, NodeId};
use super::vocab::VarId;

/// Which copy of the variables an enumeration assigns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The current-state copy (initial conditions).
    Current,
    /// The next-state (primed) copy (transitions).
    Next,
}

/// A conjunction prepared for enumeration over a fixed variable order.
#[derive(Clone, Debug)]
pub struct Enumerator {
    order: Vec<VarId>,
    programs: Vec<Program>,
    /// For each position in `order`, the conjuncts that mention that variable in the
    /// target copy.
    watch: Vec<Vec<u32>>,
    target: Target,
    words: usize,
}

/// Scratch memory of one enumeration, reusable across calls (one per thread).
#[derive(Default, Debug)]
pub struct Workspace {
    scratch: Vec<u8>,
    sat: Vec<bool>,
    trail: Vec<u32>,
    value: Vec<u64>,
    known: Vec<u64>,
    /// When set, a search gives up (returning `false`, as when stopped early, and
    /// setting `interrupted`) once this instant has passed; checked every few thousand
    /// assignments, so a search without solutions cannot run past a time limit.
    pub stop_at: Option<std::time::Instant>,
    /// Whether the last search gave up because of `stop_at`.
    pub interrupted: bool,
    steps: u32,
}

impl Enumerator {
    /// Prepares the conjunction of `conjuncts` for enumeration of the variables `order`
    /// in the `target` copy; `words` is the packed state width.
    pub fn new(
        arena: &FormulaArena,
        conjuncts: &[NodeId],
        order: Vec<VarId>,
        target: Target,
        words: usize,
    ) -> Enumerator {
        let position: hashbrown::HashMap<VarId, usize> =
            order.iter().enumerate().map(|(i, v)| (*v, i)).collect();
        let mut watch = vec![Vec::new(); order.len()];
        let mut programs = Vec::with_capacity(conjuncts.len());
        for (ci, &c) in conjuncts.iter().enumerate() {
            programs.push(Program::compile(arena, c));
            for (v, primed) in arena.support(c) {
                let in_target = primed == (target == Target::Next);
                if in_target {
                    if let Some(&p) = position.get(&v) {
                        watch[p].push(ci as u32);
                    }
                }
            }
        }
        Enumerator {
            order,
            programs,
            watch,
            target,
            words,
        }
    }

    /// Number of conjuncts.
    pub fn len(&self) -> usize {
        self.programs.len()
    }

    /// True when the conjunction is empty (every assignment is a solution).
    pub fn is_empty(&self) -> bool {
        self.programs.is_empty()
    }

    /// The variables assigned, in order.
    pub fn order(&self) -> &[VarId] {
        &self.order
    }

    /// Calls `f` with the target copy's packed values for every assignment of the order
    /// variables that satisfies all conjuncts. `fixed` is the other copy (fully known);
    /// `base` gives the target copy's values of variables outside the order (their bits
    /// are treated as known). `f` returns `false` to stop early; the result is `false`
    /// when stopped early.
    pub fn for_each(
        &self,
        fixed: &[u64],
        base: &[u64],
        ws: &mut Workspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        let all_known = vec![u64::MAX; self.words];
        ws.interrupted = false;
        ws.value.clear();
        ws.value.extend_from_slice(base);
        ws.value.resize(self.words, 0);
        ws.known.clear();
        ws.known.resize(self.words, u64::MAX);
        for v in &self.order {
            set_bit(&mut ws.known, v.index(), false);
            set_bit(&mut ws.value, v.index(), false);
        }
        ws.sat.clear();
        ws.sat.resize(self.programs.len(), false);
        ws.trail.clear();
        // Depth 0: conjuncts that are already decided.
        for (ci, p) in self.programs.iter().enumerate() {
            let r = self.eval(p, fixed, &all_known, ws);
            match r {
                Tri::False => return true,
                Tri::True => ws.sat[ci] = true,
                Tri::Unknown => {}
            }
        }
        self.dfs(fixed, &all_known, ws, f)
    }

    fn eval(&self, p: &Program, fixed: &[u64], all_known: &[u64], ws: &mut Workspace) -> Tri {
        let other = Partial {
            value: fixed,
            known: all_known,
        };
        let mine = Partial {
            value: &ws.value,
            known: &ws.known,
        };
        match self.target {
            Target::Next => p.eval3(other, mine, &mut ws.scratch),
            Target::Current => {
                // Initial conditions have no primed variables; the next copy is unused.
                p.eval3(mine, other, &mut ws.scratch)
            }
        }
    }

    /// The search over `order`, with an explicit stack of frames (one per assigned
    /// position: the next value to try and the trail mark) rather than native recursion,
    /// so a spec with hundreds of thousands of variables cannot overflow the stack.
    fn dfs(
        &self,
        fixed: &[u64],
        all_known: &[u64],
        ws: &mut Workspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        let n = self.order.len();
        // frames[p] = (next value to try at position p, 2 when both were tried; trail
        // length before position p was assigned).
        let mut frames: Vec<(u8, usize)> = Vec::new();
        let mut descend = true;
        loop {
            if descend {
                let pos = frames.len();
                if pos == n {
                    if !f(&ws.value) {
                        self.abandon(&frames, ws);
                        return false;
                    }
                    if frames.is_empty() {
                        return true;
                    }
                } else {
                    ws.steps = ws.steps.wrapping_add(1);
                    if ws.steps.is_multiple_of(4096)
                        && ws.stop_at.is_some_and(|t| std::time::Instant::now() >= t)
                    {
                        ws.interrupted = true;
                        self.abandon(&frames, ws);
                        return false;
                    }
                    set_bit(&mut ws.known, self.order[pos].index(), true);
                    frames.push((0, ws.trail.len()));
                }
            }
            // Try the next value of the deepest open position.
            let Some(pos) = frames.len().checked_sub(1) else {
                return true;
            };
            let (val, mark) = frames[pos];
            frames[pos].0 += 1;
            let var = self.order[pos].index();
            while ws.trail.len() > mark {
                if let Some(ci) = ws.trail.pop() {
                    ws.sat[ci as usize] = false;
                }
            }
            if val == 2 {
                set_bit(&mut ws.value, var, false);
                set_bit(&mut ws.known, var, false);
                frames.pop();
                if frames.is_empty() {
                    return true;
                }
                descend = false;
                continue;
            }
            set_bit(&mut ws.value, var, val == 1);
            let mut ok = true;
            for &ci in &self.watch[pos] {
                if ws.sat[ci as usize] {
                    continue;
                }
                match self.eval(&self.programs[ci as usize], fixed, all_known, ws) {
                    Tri::False => {
                        ok = false;
                        break;
                    }
                    Tri::True => {
                        ws.sat[ci as usize] = true;
                        ws.trail.push(ci);
                    }
                    Tri::Unknown => {}
                }
            }
            descend = ok;
        }
    }

    /// Undoes every open frame after an early stop, leaving the workspace as `for_each`
    /// found it (the order variables unknown and false, no conjunct marked satisfied).
    fn abandon(&self, frames: &[(u8, usize)], ws: &mut Workspace) {
        for pos in 0..frames.len() {
            let var = self.order[pos].index();
            set_bit(&mut ws.value, var, false);
            set_bit(&mut ws.known, var, false);
        }
        if let Some(&(_, mark)) = frames.first() {
            while ws.trail.len() > mark {
                if let Some(ci) = ws.trail.pop() {
                    ws.sat[ci as usize] = false;
                }
            }
        }
    }
}
