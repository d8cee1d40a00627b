//! What a synthesis suggestion changes, written for people and applied: to a skill
//! model (new skills, precondition combinations added, outcomes removed) or to a plain
//! spec (its lines, and the repaired spec).

use super::extract::Found;
use super::field::{Field, Sym};
use crate::logic::{get_bit, NodeId, VarId};
use crate::repair::suggestion::{OutcomesRemoved, PreconditionAdded};
use crate::skills::{Outcome, Partition, Skill, SkillModel};
use crate::spec::{Line, Origin, Spec};

/// The symbols that hold in symbolic value `sym` (skill models: symbols are the
/// first variables, in model order).
fn holding(field: &Field, model: &SkillModel, sym: Sym) -> Vec<String> {
    let w = &field.syms[sym as usize];
    field
        .fs
        .symbols
        .iter()
        .filter(|&&i| get_bit(w, i))
        .map(|&i| model.symbols[i].name.clone())
        .collect()
}

/// The outcome that takes `from` to `to`: what becomes true, what false, the rest stays.
fn outcome(field: &Field, model: &SkillModel, from: Sym, to: Sym, frequency: f64) -> Outcome {
    let (a, b) = (holding(field, model, from), holding(field, model, to));
    let becomes_true: Vec<String> = b.iter().filter(|n| !a.contains(n)).cloned().collect();
    let becomes_false: Vec<String> = a.iter().filter(|n| !b.contains(n)).cloned().collect();
    let stay = model
        .symbols
        .iter()
        .map(|s| s.name.clone())
        .filter(|n| !becomes_true.contains(n) && !becomes_false.contains(n))
        .collect();
    Outcome {
        frequency,
        becomes_true,
        becomes_false,
        stay,
    }
}

/// The new skill an extra skill becomes: one partition per set of outcomes, its
/// precondition the states it is run from with those outcomes.
fn new_skill(field: &Field, model: &SkillModel, name: &str, uses: &[(Sym, Vec<Sym>)]) -> Skill {
    let mut partitions: Vec<Partition> = Vec::new();
    for (from, to) in uses {
        let f = 1.0 / to.len().max(1) as f64;
        let outcomes: Vec<Outcome> = to
            .iter()
            .map(|&t| outcome(field, model, *from, t, f))
            .collect();
        let combo = holding(field, model, *from);
        match partitions.iter_mut().find(|p| p.outcomes == outcomes) {
            Some(p) => p.precondition.push(combo),
            None => partitions.push(Partition {
                precondition: vec![combo],
                outcomes,
            }),
        }
    }
    Skill {
        name: name.to_string(),
        partitions,
    }
}

/// A skill model suggestion: new skills, precondition combinations added, outcomes
/// removed (skill variables by their spec names).
pub struct ModelChange {
    /// The new skills.
    pub skills: Vec<Skill>,
    /// Precondition combinations added to existing skills.
    pub added: Vec<PreconditionAdded>,
    /// Outcomes removed from existing skills.
    pub removed: Vec<OutcomesRemoved>,
}

/// `found` as changes of `model`; `names[k]` is skill variable k's name (the model's
/// skill variables, then the extra skills').
pub fn model_change(
    field: &Field,
    model: &SkillModel,
    names: &[String],
    found: &Found,
) -> ModelChange {
    let skills = found
        .extra
        .iter()
        .map(|(&k, uses)| new_skill(field, model, &names[k as usize], uses))
        .collect();
    let mut added: Vec<PreconditionAdded> = Vec::new();
    for &(sym, k) in &found.relaxed {
        let combo = holding(field, model, sym);
        let name = &names[k as usize];
        match added.iter_mut().find(|a| &a.skill == name) {
            Some(a) => a.combinations.push(combo),
            None => added.push(PreconditionAdded {
                skill: name.clone(),
                combinations: vec![combo],
            }),
        }
    }
    let vars = model.skill_vars();
    let mut removed: Vec<OutcomesRemoved> = Vec::new();
    for &((sym, k), ref gone) in &found.removed {
        let v = &vars[k as usize];
        let part = &model.skills[v.skill].partitions[v.partition];
        let out: Vec<Outcome> = part
            .outcomes
            .iter()
            .filter(|o| {
                gone.iter()
                    .any(|&t| effect_matches(field, model, sym, t, o))
            })
            .cloned()
            .collect();
        if out.is_empty() {
            continue;
        }
        match removed.iter_mut().find(|r| r.skill == v.name) {
            Some(r) => {
                for o in out {
                    if !r.outcomes.contains(&o) {
                        r.outcomes.push(o);
                    }
                }
            }
            None => removed.push(OutcomesRemoved {
                skill: v.name.clone(),
                outcomes: out,
            }),
        }
    }
    // A skill keeps at least one outcome: where the states it runs from want different
    // ones removed, none is (the suggestion is then left to the verification).
    removed.retain(|r| {
        vars.iter()
            .find(|v| v.name == r.skill)
            .map(|v| &model.skills[v.skill].partitions[v.partition])
            .is_some_and(|p| p.outcomes.iter().any(|o| !r.outcomes.contains(o)))
    });
    ModelChange {
        skills,
        added,
        removed,
    }
}

/// Whether outcome `o` applied at `from` gives `to`.
fn effect_matches(field: &Field, model: &SkillModel, from: Sym, to: Sym, o: &Outcome) -> bool {
    let (a, b) = (holding(field, model, from), holding(field, model, to));
    model.symbols.iter().all(|s| {
        let n = &s.name;
        let after = if o.becomes_true.contains(n) {
            true
        } else if o.becomes_false.contains(n) {
            false
        } else {
            a.contains(n)
        };
        after == b.contains(n)
    })
}

/// Symbolic value `sym` as a conjunction of literals over Σ (`'` after each when
/// `primed`), in the shape the repair tool of Pacheck et al. prints.
pub fn literals(field: &Field, spec: &Spec, sym: Sym, primed: bool) -> String {
    let w = &field.syms[sym as usize];
    let tick = if primed { "'" } else { "" };
    field
        .fs
        .symbols
        .iter()
        .map(|&i| {
            let name = spec.vocab.name(VarId(i as u32));
            if get_bit(w, i) {
                format!("{name}{tick}")
            } else {
                format!("!{name}{tick}")
            }
        })
        .collect::<Vec<_>>()
        .join(" & ")
}

/// The changed transitions of a plain spec's skills as spec lines
/// (`skill & pre -> ((post') | ...)`), and the added preconditions
/// (`relaxed: skill & pre`).
pub fn spec_lines(field: &Field, spec: &Spec, found: &Found) -> Vec<String> {
    let name = |k: u32| {
        spec.vocab
            .name(VarId(field.fs.skills[k as usize] as u32))
            .to_string()
    };
    let mut lines = Vec::new();
    for (&k, uses) in &found.extra {
        for (from, to) in uses {
            let posts: Vec<String> = to
                .iter()
                .map(|&t| format!("({})", literals(field, spec, t, true)))
                .collect();
            lines.push(format!(
                "{} & {} -> ({})",
                name(k),
                literals(field, spec, *from, false),
                posts.join(" | ")
            ));
        }
    }
    for &(sym, k) in &found.relaxed {
        lines.push(format!(
            "# precondition added: {}' & {}",
            name(k),
            literals(field, spec, sym, true)
        ));
    }
    lines
}

/// A conjunction of literals over Σ for `sym`, and skill variable `k` when given, in
/// `spec`'s arena.
fn guard(field: &Field, spec: &mut Spec, sym: Sym, k: Option<u32>, primed: bool) -> NodeId {
    let w = field.syms[sym as usize].clone();
    let a = &mut spec.arena;
    let mut lits: Vec<NodeId> = field
        .fs
        .symbols
        .iter()
        .map(|&i| {
            let x = a.var(VarId(i as u32), primed);
            if get_bit(&w, i) {
                x
            } else {
                a.not(x)
            }
        })
        .collect();
    if let Some(k) = k {
        lits.push(a.var(VarId(field.fs.skills[k as usize] as u32), primed));
    }
    a.and(lits)
}

/// The plain spec with `found` applied: at each changed (state, skill) the soft
/// environment lines give way to one line listing the outcomes, and each relaxed
/// (state, skill) may be entered whatever the soft system lines say.
pub fn repaired_spec(field: &Field, spec: &Spec, found: &Found) -> Spec {
    let mut out = spec.clone();
    let mut changed = Vec::new();
    let mut new_lines = Vec::new();
    for (&k, uses) in &found.extra {
        for (from, to) in uses {
            let g = guard(field, &mut out, *from, Some(k), false);
            let posts: Vec<NodeId> = to
                .iter()
                .map(|&t| guard(field, &mut out, t, None, true))
                .collect();
            let any = out.arena.or(posts);
            new_lines.push(out.arena.implies(g, any));
            changed.push(g);
        }
    }
    let changed = out.arena.or(changed);
    for l in &mut out.env_trans {
        l.formula = out.arena.or2(changed, l.formula);
    }
    let relaxed: Vec<NodeId> = found
        .relaxed
        .iter()
        .map(|&(sym, k)| guard(field, &mut out, sym, Some(k), true))
        .collect();
    let relaxed = out.arena.or(relaxed);
    for l in &mut out.sys_trans {
        l.formula = out.arena.or2(relaxed, l.formula);
    }
    out.env_trans
        .extend(new_lines.into_iter().map(|formula| Line {
            formula,
            origin: Origin::Generated,
        }));
    out
}
