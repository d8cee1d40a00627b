//! Explicit strategies from the symbolic fixpoint, in the same shape (and JSON) as the
//! explicit solver's: memory is the current guarantee j; in a state the system answers
//! each environment move with the first candidate set of the fixpoint's order that has
//! a reply (a reply fulfilling goal j into Z first, then ring by ring: into `Y_r`, or
//! staying in `X_{r,i}` without assumption i), so the rank never increases along a play.
//! The reachable part from the winning initial states is enumerated state by state.

use super::manager::Manager;
use super::{BddError, Game};
use crate::solution::{Strategy, StrategyNode};
use hashbrown::HashMap;

/// The phase named in a time-limit error here.
const EXTRACTING: &str = "extracting the strategy from the BDDs";

/// The candidate transition sets for one guarantee, best first.
fn candidates<M: Manager>(m: &M, g: &Game<M>, z: &M::F, j: usize) -> Result<Vec<M::F>, BddError> {
    let z_next = m.to_next(z)?;
    let goal = m.and(&g.guarantees[j], &z_next)?;
    let mut out = vec![m.and(&g.sys_safety, &goal)?];
    // Re-run the middle fixpoint for goal j at the final Z, recording every ring.
    let mut live = goal;
    let mut y = m.ff();
    loop {
        let y_next = m.to_next(&y)?;
        live = m.or(&live, &y_next)?;
        out.push(m.and(&g.sys_safety, &y_next)?);
        let mut good = y.clone();
        for je in &g.assumptions {
            let not_je = m.not(je)?;
            let mut x = m.tt();
            loop {
                g.check(EXTRACTING)?;
                let x_next = m.to_next(&x)?;
                let stay = m.and(&x_next, &not_je)?;
                let t = m.or(&live, &stay)?;
                let nx = g.cox(m, &t)?;
                if m.same(&nx, &x) {
                    break;
                }
                x = nx;
            }
            let x_next = m.to_next(&x)?;
            let stay = m.and(&x_next, &not_je)?;
            out.push(m.and(&g.sys_safety, &stay)?);
            good = m.or(&good, &x)?;
        }
        if m.same(&good, &y) {
            break;
        }
        y = good;
    }
    Ok(out)
}

/// Every valuation of `vars` (spec variable, primed) satisfying `f` (which may depend
/// on no other variables), each as the values in `vars` order.
fn all_sat<M: Manager>(
    m: &M,
    f: &M::F,
    vars: &[(usize, bool)],
    out: &mut Vec<Vec<bool>>,
) -> Result<(), BddError> {
    fn go<M: Manager>(
        m: &M,
        f: &M::F,
        vars: &[(usize, bool)],
        cur: &mut Vec<bool>,
        out: &mut Vec<Vec<bool>>,
    ) -> Result<(), BddError> {
        if m.is_false(f) {
            return Ok(());
        }
        let Some(&(v, p)) = vars.get(cur.len()) else {
            out.push(cur.clone());
            return Ok(());
        };
        for b in [false, true] {
            let r = m.restrict(f, &[(v, p, b)])?;
            cur.push(b);
            go(m, &r, vars, cur, out)?;
            cur.pop();
        }
        Ok(())
    }
    go(m, f, vars, &mut Vec::new(), out)
}

/// One valuation of `vars` satisfying `f` (the smallest, false before true), if any.
pub(super) fn one_sat<M: Manager>(
    m: &M,
    f: &M::F,
    vars: &[(usize, bool)],
) -> Result<Option<Vec<bool>>, BddError> {
    if m.is_false(f) {
        return Ok(None);
    }
    let mut f = f.clone();
    let mut vals = Vec::with_capacity(vars.len());
    for &(v, p) in vars {
        let lo = m.restrict(&f, &[(v, p, false)])?;
        if m.is_false(&lo) {
            f = m.restrict(&f, &[(v, p, true)])?;
            vals.push(true);
        } else {
            f = lo;
            vals.push(false);
        }
    }
    Ok(Some(vals))
}

/// The strategy's nodes as they are found, one per (state, goal), and the queue of
/// those whose moves are still to be enumerated.
#[derive(Default)]
struct NodeTable {
    ids: HashMap<(Vec<bool>, usize), u32>,
    nodes: Vec<StrategyNode>,
    todo: Vec<(Vec<bool>, usize, u32)>,
}

impl NodeTable {
    /// The node of state `s` with memory `j`, made (and queued) if new.
    fn node_of(&mut self, s: Vec<bool>, j: usize) -> u32 {
        let NodeTable { ids, nodes, todo } = self;
        *ids.entry((s.clone(), j)).or_insert_with(|| {
            let id = nodes.len() as u32;
            nodes.push(StrategyNode {
                rank: j as u32,
                state: s.iter().map(|&b| b as u8).collect(),
                trans: Vec::new(),
            });
            todo.push((s, j, id));
            id
        })
    }
}

/// What extraction reads at every state: the game, the winning region, each goal's
/// candidate sets and the variables to enumerate.
struct Extractor<'a, M: Manager> {
    m: &'a M,
    g: &'a Game<M>,
    z: &'a M::F,
    /// `cands[j]`: [`candidates`] of goal j.
    cands: Vec<Vec<M::F>>,
    /// Every current variable, for the initial states.
    cur_all: Vec<(usize, bool)>,
    /// The environment's next variables, for its moves.
    next_env: Vec<(usize, bool)>,
    /// The system's next variables, for its replies.
    next_sys: Vec<(usize, bool)>,
}

/// Fixes the current copies of the variables to `s`.
fn fix_cur(s: &[bool]) -> Vec<(usize, bool, bool)> {
    s.iter().enumerate().map(|(v, &b)| (v, false, b)).collect()
}

impl<M: Manager> Extractor<'_, M> {
    /// The nodes of the winning initial states (memory 0), each once.
    fn initial(&self, table: &mut NodeTable) -> Result<Vec<u32>, BddError> {
        let m = self.m;
        let init = m.and(&self.g.env_init, &self.g.sys_init)?;
        let init = m.and(&init, self.z)?;
        let mut starts = Vec::new();
        all_sat(m, &init, &self.cur_all, &mut starts)?;
        let mut initial = Vec::new();
        for s in starts {
            let id = table.node_of(s, 0);
            if !initial.contains(&id) {
                initial.push(id);
            }
        }
        Ok(initial)
    }

    /// The successors of state `s` with memory `j`: for every environment move, the
    /// first candidate set's reply, with the memory moved on.
    fn transitions(
        &self,
        s: &[bool],
        j: usize,
        table: &mut NodeTable,
    ) -> Result<Vec<u32>, BddError> {
        let m = self.m;
        let fix = fix_cur(s);
        let here: Vec<M::F> = self.cands[j]
            .iter()
            .map(|c| m.restrict(c, &fix))
            .collect::<Result<_, _>>()?;
        let moves_f = m.restrict(&self.g.env_safety, &fix)?;
        let mut moves = Vec::new();
        all_sat(m, &moves_f, &self.next_env, &mut moves)?;
        let mut trans = Vec::new();
        for xn in moves {
            // No reply only when s is not winning for goal j, which the fixpoint rules
            // out; leave the move out so that the checker reports it.
            let Some(yn) = self.reply(&here, &xn)? else {
                continue;
            };
            let mut t = xn;
            t.extend(yn);
            let k = self.memory_after(&fix, &t, j)?;
            trans.push(table.node_of(t, k));
        }
        Ok(trans)
    }

    /// The system's reply to environment move `xn` from the first of the state's
    /// candidate sets `here` that has one.
    fn reply(&self, here: &[M::F], xn: &[bool]) -> Result<Option<Vec<bool>>, BddError> {
        let fix_x: Vec<(usize, bool, bool)> =
            xn.iter().enumerate().map(|(v, &b)| (v, true, b)).collect();
        for c in here {
            let r = self.m.restrict(c, &fix_x)?;
            if let Some(yn) = one_sat(self.m, &r, &self.next_sys)? {
                return Ok(Some(yn));
            }
        }
        Ok(None)
    }

    /// The memory after the transition from the state fixed by `fix` to `t` with
    /// memory `j`: moved past every goal the transition fulfils, but only into Z (a
    /// ring state outside Z is only known to reach goal j, not the next one).
    fn memory_after(
        &self,
        fix: &[(usize, bool, bool)],
        t: &[bool],
        j: usize,
    ) -> Result<usize, BddError> {
        let m = self.m;
        let goals = self.g.guarantees.len();
        let mut fix_t = fix.to_vec();
        fix_t.extend(t.iter().enumerate().map(|(v, &b)| (v, true, b)));
        let into_z = !m.is_false(&m.restrict(self.z, &fix_cur(t))?);
        let mut k = j;
        let mut turns = 0;
        while into_z && turns < goals && !m.is_false(&m.restrict(&self.g.guarantees[k], &fix_t)?) {
            k = (k + 1) % goals;
            turns += 1;
        }
        Ok(k)
    }
}

/// The strategy from the winning region `z`, over spec variables named `names`
/// (environment first, `n_env` of them).
pub fn strategy<M: Manager>(
    m: &M,
    g: &Game<M>,
    z: &M::F,
    names: &[String],
    n_env: usize,
) -> Result<Strategy, BddError> {
    if g.env_reads_next_sys {
        return Err(BddError::Unsupported(
            "strategies when environment safety reads next system values".into(),
        ));
    }
    let n = names.len();
    let ex = Extractor {
        m,
        g,
        z,
        cands: (0..g.guarantees.len())
            .map(|j| candidates(m, g, z, j))
            .collect::<Result<_, _>>()?,
        cur_all: (0..n).map(|v| (v, false)).collect(),
        next_env: (0..n_env).map(|v| (v, true)).collect(),
        next_sys: (n_env..n).map(|v| (v, true)).collect(),
    };
    let mut table = NodeTable::default();
    let initial = ex.initial(&mut table)?;
    let mut head = 0;
    while let Some((s, j, me)) = table.todo.get(head).cloned() {
        g.check(EXTRACTING)?;
        head += 1;
        let trans = ex.transitions(&s, j, &mut table)?;
        table.nodes[me as usize].trans = trans;
    }
    Ok(Strategy {
        variables: names.to_vec(),
        nodes: table.nodes,
        initial,
    })
}
