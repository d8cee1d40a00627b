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
        self.dfs(0, fixed, &all_known, ws, f)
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

    fn dfs(
        &self,
        pos: usize,
        fixed: &[u64],
        all_known: &[u64],
        ws: &mut Workspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        if pos == self.order.len() {
            return f(&ws.value);
        }
        let var = self.order[pos].index();
        set_bit(&mut ws.known, var, true);
        for val in [false, true] {
            set_bit(&mut ws.value, var, val);
            let mark = ws.trail.len();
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
            let cont = !ok || self.dfs(pos + 1, fixed, all_known, ws, f);
            while ws.trail.len() > mark {
                if let Some(ci) = ws.trail.pop() {
                    ws.sat[ci as usize] = false;
                }
            }
            if !cont {
                set_bit(&mut ws.value, var, false);
                set_bit(&mut ws.known, var, false);
                return false;
            }
        }
        set_bit(&mut ws.value, var, false);
        set_bit(&mut ws.known, var, false);
        true
    }
}
