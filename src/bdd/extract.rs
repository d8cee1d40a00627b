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
    let goals = g.guarantees.len();
    let cands: Vec<Vec<M::F>> = (0..goals)
        .map(|j| candidates(m, g, z, j))
        .collect::<Result<_, _>>()?;
    let cur_all: Vec<(usize, bool)> = (0..n).map(|v| (v, false)).collect();
    let next_env: Vec<(usize, bool)> = (0..n_env).map(|v| (v, true)).collect();
    let next_sys: Vec<(usize, bool)> = (n_env..n).map(|v| (v, true)).collect();
    let fix_cur = |s: &[bool]| -> Vec<(usize, bool, bool)> {
        s.iter().enumerate().map(|(v, &b)| (v, false, b)).collect()
    };

    let mut ids: HashMap<(Vec<bool>, usize), u32> = HashMap::new();
    let mut nodes: Vec<StrategyNode> = Vec::new();
    let mut todo: Vec<(Vec<bool>, usize, u32)> = Vec::new();
    let mut node_of = |s: Vec<bool>, j: usize, nodes: &mut Vec<StrategyNode>, todo: &mut Vec<_>| {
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
    };

    let init = m.and(&g.env_init, &g.sys_init)?;
    let init = m.and(&init, z)?;
    let mut starts = Vec::new();
    all_sat(m, &init, &cur_all, &mut starts)?;
    let mut initial = Vec::new();
    for s in starts {
        let id = node_of(s, 0, &mut nodes, &mut todo);
        if !initial.contains(&id) {
            initial.push(id);
        }
    }
    let mut head = 0;
    while head < todo.len() {
        g.check(EXTRACTING)?;
        let (s, j, me) = todo[head].clone();
        head += 1;
        let fix = fix_cur(&s);
        let here: Vec<M::F> = cands[j]
            .iter()
            .map(|c| m.restrict(c, &fix))
            .collect::<Result<_, _>>()?;
        let moves_f = m.restrict(&g.env_safety, &fix)?;
        let mut moves = Vec::new();
        all_sat(m, &moves_f, &next_env, &mut moves)?;
        let mut trans = Vec::new();
        for xn in moves {
            let fix_x: Vec<(usize, bool, bool)> =
                xn.iter().enumerate().map(|(v, &b)| (v, true, b)).collect();
            let mut reply = None;
            for c in &here {
                let r = m.restrict(c, &fix_x)?;
                if let Some(yn) = one_sat(m, &r, &next_sys)? {
                    reply = Some(yn);
                    break;
                }
            }
            // No reply only when s is not winning for goal j, which the fixpoint rules
            // out; leave the move out so that the checker reports it.
            let Some(yn) = reply else { continue };
            let mut t = xn.clone();
            t.extend(yn);
            // Move the memory past every goal this transition fulfils, but only into Z:
            // a ring state outside Z is only known to reach goal j, not the next one.
            let mut fix_t = fix.clone();
            fix_t.extend(t.iter().enumerate().map(|(v, &b)| (v, true, b)));
            let fix_z: Vec<(usize, bool, bool)> =
                t.iter().enumerate().map(|(v, &b)| (v, false, b)).collect();
            let into_z = !m.is_false(&m.restrict(z, &fix_z)?);
            let mut k = j;
            let mut turns = 0;
            while into_z && turns < goals && !m.is_false(&m.restrict(&g.guarantees[k], &fix_t)?) {
                k = (k + 1) % goals;
                turns += 1;
            }
            let id = node_of(t, k, &mut nodes, &mut todo);
            trans.push(id);
        }
        nodes[me as usize].trans = trans;
    }
    Ok(Strategy {
        variables: names.to_vec(),
        nodes,
        initial,
    })
}
