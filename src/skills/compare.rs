//! Comparing two skill models over the same state variables, e.g. a learned model with
//! the ground truth: which symbols correspond (same factor variables, each one's mean in
//! the other's grounding box), and, through that correspondence, which skills have the
//! same partitions, preconditions and effects.
//!
//! Symbols are matched by their groundings, not their names (a learner names symbols
//! after factors and numbers them). Skills are matched by name. Partitions are compared
//! as sets, since partition order is arbitrary; preconditions as sets of symbol
//! combinations and outcomes by their True/False sets, both rewritten into the
//! reference's symbol names. "Differs" is syntactic after the mapping: two
//! preconditions that differ only on combinations no reachable state has (e.g. green's
//! height instead of its y at C) are reported as different; the report says how.

use super::SkillModel;
use std::collections::BTreeSet;

/// How two models compare.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Comparison {
    /// Pairs (symbol of the model, symbol of the reference) that correspond.
    pub matched: Vec<(String, String)>,
    /// Symbols of the model with no counterpart in the reference.
    pub model_only: Vec<String>,
    /// Symbols of the reference with no counterpart in the model.
    pub reference_only: Vec<String>,
    /// Skills of both whose partitions agree after the mapping.
    pub same_skills: Vec<String>,
    /// Skills of both that differ, with a line saying how.
    pub different_skills: Vec<(String, String)>,
    /// Skill names in only one model.
    pub missing_skills: Vec<String>,
}

/// A partition in the reference's names: (precondition combinations, outcomes as
/// (True set, False set)), each sorted.
type Shape = (BTreeSet<Vec<String>>, BTreeSet<(Vec<String>, Vec<String>)>);

/// Whether `x` (over factor variables `vars`) lies in symbol `s`'s box of `m`, where
/// `s`'s factor has the same variables in possibly another order.
fn inside(m: &SkillModel, s: usize, vars: &[String], x: &[f64]) -> bool {
    let Some(f) = m.factor_of(s) else {
        return false;
    };
    let b = m.bounds(s);
    m.factors[f].variables.iter().enumerate().all(|(j, v)| {
        vars.iter()
            .position(|w| w == v)
            .is_some_and(|i| b.low[j] < x[i] && x[i] < b.high[j])
    })
}

/// The factor variables of symbol `s`, sorted (to compare factors by their variables).
fn factor_vars(m: &SkillModel, s: usize) -> Vec<String> {
    let mut v = m
        .factor_of(s)
        .map(|f| m.factors[f].variables.clone())
        .unwrap_or_default();
    v.sort();
    v
}

/// Compares `model` with `reference`. Both must be valid models (see
/// [`SkillModel::validate`]); the result is empty of matches when their state variables
/// differ (e.g. a model over image components against one over positions).
pub fn compare(model: &SkillModel, reference: &SkillModel) -> Comparison {
    let mut out = Comparison::default();
    // Symbol correspondence: same factor variables, each mean inside the other's box.
    let mut to_ref: Vec<Option<usize>> = vec![None; model.symbols.len()];
    let mut ref_used = vec![false; reference.symbols.len()];
    for (s, sym) in model.symbols.iter().enumerate() {
        let vars_s = factor_vars(model, s);
        let (mean_s, _) = sym.grounding.mean_sd();
        let order_s = model
            .factor_of(s)
            .map(|f| model.factors[f].variables.clone())
            .unwrap_or_default();
        for (r, rsym) in reference.symbols.iter().enumerate() {
            if ref_used[r] || factor_vars(reference, r) != vars_s {
                continue;
            }
            let (mean_r, _) = rsym.grounding.mean_sd();
            let order_r = reference
                .factor_of(r)
                .map(|f| reference.factors[f].variables.clone())
                .unwrap_or_default();
            if inside(reference, r, &order_s, &mean_s) && inside(model, s, &order_r, &mean_r) {
                to_ref[s] = Some(r);
                ref_used[r] = true;
                break;
            }
        }
    }
    for (s, r) in to_ref.iter().enumerate() {
        match r {
            Some(r) => out.matched.push((
                model.symbols[s].name.clone(),
                reference.symbols[*r].name.clone(),
            )),
            None => out.model_only.push(model.symbols[s].name.clone()),
        }
    }
    out.reference_only = reference
        .symbols
        .iter()
        .zip(&ref_used)
        .filter(|(_, &u)| !u)
        .map(|(s, _)| s.name.clone())
        .collect();

    // A name of the model in the reference's names (unmatched symbols keep a marked
    // name, so that they can never compare equal).
    let rename = |n: &String| -> String {
        match model.symbol_index(n).and_then(|s| to_ref[s]) {
            Some(r) => reference.symbols[r].name.clone(),
            None => format!("?{n}"),
        }
    };
    let sorted = |v: Vec<String>| -> Vec<String> {
        let mut v = v;
        v.sort();
        v
    };
    let shapes = |m: &SkillModel, skill: usize, map: &dyn Fn(&String) -> String| -> Vec<Shape> {
        let mut parts: Vec<Shape> = m.skills[skill]
            .partitions
            .iter()
            .map(|p| {
                let pre = p
                    .precondition
                    .iter()
                    .map(|c| sorted(c.iter().map(map).collect()))
                    .collect();
                let outs = p
                    .outcomes
                    .iter()
                    .map(|o| {
                        (
                            sorted(o.becomes_true.iter().map(map).collect()),
                            sorted(o.becomes_false.iter().map(map).collect()),
                        )
                    })
                    .collect();
                (pre, outs)
            })
            .collect();
        parts.sort();
        parts
    };
    for (i, sk) in model.skills.iter().enumerate() {
        let Some(j) = reference.skills.iter().position(|r| r.name == sk.name) else {
            out.missing_skills.push(sk.name.clone());
            continue;
        };
        let a = shapes(model, i, &rename);
        let b = shapes(reference, j, &|n: &String| n.clone());
        if a == b {
            out.same_skills.push(sk.name.clone());
            continue;
        }
        let why = if a.len() != b.len() {
            format!("{} partitions, the reference has {}", a.len(), b.len())
        } else {
            let pre_differs = a.iter().zip(&b).filter(|(x, y)| x.0 != y.0).count();
            let eff_differs = a.iter().zip(&b).filter(|(x, y)| x.1 != y.1).count();
            let mut parts = Vec::new();
            if pre_differs > 0 {
                // Over all partitions (in order): combinations only this model allows,
                // and combinations only the reference allows.
                let (mut extra, mut fewer) = (Vec::new(), Vec::new());
                for (x, y) in a.iter().zip(&b) {
                    extra.extend(x.0.difference(&y.0).map(|c| c.join("&")));
                    fewer.extend(y.0.difference(&x.0).map(|c| c.join("&")));
                }
                let eg = |v: &[String]| -> String {
                    v.first()
                        .map(|c| format!(" (e.g. {c})"))
                        .unwrap_or_default()
                };
                parts.push(format!(
                    "precondition of {pre_differs} partition(s) differs: {} combination(s) more{}, {} fewer{}",
                    extra.len(),
                    eg(&extra),
                    fewer.len(),
                    eg(&fewer)
                ));
            }
            if eff_differs > 0 {
                parts.push(format!("effects of {eff_differs} partition(s) differ"));
            }
            parts.join("; ")
        };
        out.different_skills.push((sk.name.clone(), why));
    }
    for r in &reference.skills {
        if !model.skills.iter().any(|s| s.name == r.name) {
            out.missing_skills.push(r.name.clone());
        }
    }
    out
}
