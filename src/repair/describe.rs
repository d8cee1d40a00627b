//! Candidate skills in words: the task's predicates (grounded by example states, so
//! they carry the domain's names, such as `green_at_C`) where they describe the
//! precondition and the effect, symbol names where they do not.
//!
//! A candidate reads "FROM → TO when CONDITION, with the precondition of OWNERS":
//! * TO: the predicates that say exactly what the effect leaves on its factors (they
//!   touch the same factors and one of their examples has the effect's values), else
//!   the effect's symbols;
//! * FROM: the predicates over the effect's factors that some precondition
//!   combination allows, when that excludes some of them (written as the ones it
//!   excludes when those are fewer); else the symbols on those factors that every
//!   combination requires; nothing when there are none;
//! * CONDITION: the predicates over other factors that every combination implies.

use super::candidates::{CandidateSpace, Effect};
use crate::skills::predicates::{GroundedPredicate, Term};
use crate::skills::SkillModel;

/// One example of a grounded predicate: (factor, term) per factor it touches.
type Alternative = Vec<(usize, Term)>;

/// A grounded predicate by factor: its name and its alternatives.
struct Named {
    name: String,
    alts: Vec<Alternative>,
}

/// The names of some predicates.
fn names<'p>(v: &[&'p Named]) -> Vec<&'p str> {
    v.iter().map(|p| p.name.as_str()).collect()
}

/// Words for the candidates of one model.
pub struct Describer<'a> {
    model: &'a SkillModel,
    predicates: Vec<Named>,
}

/// The factor a term speaks of (the factor of its first symbol).
fn term_factor(model: &SkillModel, t: &Term) -> Option<usize> {
    let syms = match t {
        Term::OneOf(s) | Term::NoneOf(s) => s,
    };
    syms.first().and_then(|&s| model.factor_of(s))
}

/// An image predicate's examples each show the whole scene: what the predicate names
/// is the same in all of them, the rest varies from image to image. Keeps the factors
/// on which every example agrees (one alternative then says it all), or everything when
/// the examples agree on none.
fn scene_independent(alts: Vec<Alternative>) -> Vec<Alternative> {
    let Some((first, rest)) = alts.split_first() else {
        return alts;
    };
    let common: Alternative = first
        .iter()
        .filter(|ft| rest.iter().all(|alt| alt.contains(ft)))
        .cloned()
        .collect();
    if common.is_empty() {
        alts
    } else {
        vec![common]
    }
}

impl<'a> Describer<'a> {
    /// A describer over the grounded predicates of the task (possibly none).
    pub fn new(model: &'a SkillModel, grounded: &[GroundedPredicate]) -> Describer<'a> {
        let predicates = grounded
            .iter()
            .map(|g| {
                let alts: Vec<Alternative> = g
                    .alternatives
                    .iter()
                    .map(|alt| {
                        alt.iter()
                            .filter_map(|t| term_factor(model, t).map(|f| (f, t.clone())))
                            .collect()
                    })
                    .collect();
                let alts = if model.projection.is_some() {
                    scene_independent(alts)
                } else {
                    alts
                };
                Named {
                    name: g.name.clone(),
                    alts,
                }
            })
            .collect();
        Describer { model, predicates }
    }

    /// The factors a predicate touches, sorted.
    fn touched(alts: &[Alternative]) -> Vec<usize> {
        let mut f: Vec<usize> = alts.iter().flatten().map(|(f, _)| *f).collect();
        f.sort_unstable();
        f.dedup();
        f
    }

    fn name(&self, s: usize) -> &str {
        &self.model.symbols[s].name
    }

    /// Predicates that say exactly what `e` leaves on its factors.
    fn fitting(&self, e: &Effect) -> Vec<&str> {
        let mut mask: Vec<usize> = e.values.iter().map(|&(f, _)| f).collect();
        mask.sort_unstable();
        self.predicates
            .iter()
            .filter(|p| Self::touched(&p.alts) == mask)
            .filter(|p| {
                p.alts.iter().any(|alt| {
                    alt.iter().all(|(f, t)| {
                        let v = e.values.iter().find(|(g, _)| g == f).map(|&(_, v)| v);
                        match (t, v) {
                            (Term::OneOf(syms), Some(Some(s))) => syms.contains(&s),
                            (Term::NoneOf(_), Some(None)) => true,
                            _ => false,
                        }
                    })
                })
            })
            .map(|p| p.name.as_str())
            .collect()
    }

    /// Whether a predicate may hold where the combination `combo` holds.
    fn allows(alts: &[Alternative], model: &SkillModel, combo: &[usize]) -> bool {
        alts.iter().any(|alt| {
            alt.iter().all(
                |(f, t)| match combo.iter().find(|&&s| model.factor_of(s) == Some(*f)) {
                    None => true,
                    Some(s) => matches!(t, Term::OneOf(syms) if syms.contains(s)),
                },
            )
        })
    }

    /// Whether a predicate holds wherever `combo` holds.
    fn implied(alts: &[Alternative], model: &SkillModel, combo: &[usize]) -> bool {
        alts.iter().any(|alt| {
            alt.iter().all(
                |(f, t)| match combo.iter().find(|&&s| model.factor_of(s) == Some(*f)) {
                    None => false,
                    Some(s) => matches!(t, Term::OneOf(syms) if syms.contains(s)),
                },
            )
        })
    }

    /// The effect in words.
    fn to_words(&self, e: &Effect) -> String {
        let fit = self.fitting(e);
        if !fit.is_empty() {
            return fit.join(" or ");
        }
        e.values
            .iter()
            .map(|&(f, v)| match v {
                Some(s) => self.name(s).to_string(),
                None => format!("no {} symbol", self.model.factors[f].name),
            })
            .collect::<Vec<_>>()
            .join(" ∧ ")
    }

    /// Where the candidate starts, on the effect's factors, in words (`None`: anywhere).
    fn start_words(&self, mask: &[usize], combos: &[Vec<usize>]) -> Option<String> {
        let objects: Vec<&Named> = self
            .predicates
            .iter()
            .filter(|p| Self::touched(&p.alts) == mask)
            .collect();
        let (allowed, excluded): (Vec<&Named>, Vec<&Named>) = objects
            .iter()
            .partition(|p| combos.iter().any(|c| Self::allows(&p.alts, self.model, c)));
        if !allowed.is_empty() && !excluded.is_empty() {
            return Some(if allowed.len() <= excluded.len() {
                names(&allowed).join(" or ")
            } else {
                format!("not {}", names(&excluded).join(", not "))
            });
        }
        let common: Vec<&str> = combos
            .first()
            .map(|first| {
                first
                    .iter()
                    .filter(|&&s| self.model.factor_of(s).is_some_and(|f| mask.contains(&f)))
                    .filter(|s| combos.iter().all(|c| c.contains(s)))
                    .map(|&s| self.name(s))
                    .collect()
            })
            .unwrap_or_default();
        (!common.is_empty()).then(|| common.join(" ∧ "))
    }

    /// What else every precondition combination implies, in words.
    fn condition_words(&self, mask: &[usize], combos: &[Vec<usize>]) -> Option<String> {
        let implied: Vec<&str> = self
            .predicates
            .iter()
            .filter(|p| Self::touched(&p.alts).iter().all(|f| !mask.contains(f)))
            .filter(|p| {
                !combos.is_empty() && combos.iter().all(|c| Self::implied(&p.alts, self.model, c))
            })
            .map(|p| p.name.as_str())
            .collect();
        if !implied.is_empty() {
            return Some(implied.join(" ∧ "));
        }
        let common: Vec<&str> = combos
            .first()
            .map(|first| {
                first
                    .iter()
                    .filter(|&&s| self.model.factor_of(s).is_some_and(|f| !mask.contains(&f)))
                    .filter(|s| combos.iter().all(|c| c.contains(s)))
                    .map(|&s| self.name(s))
                    .collect()
            })
            .unwrap_or_default();
        (!common.is_empty()).then(|| common.join(" ∧ "))
    }

    /// Candidate `c` of `space` in words.
    pub fn candidate(&self, space: &CandidateSpace, c: usize) -> String {
        let cand = space.candidates[c];
        let e = &space.effects[cand.effect];
        let pre = &space.preconditions[cand.precondition];
        let mut mask: Vec<usize> = e.values.iter().map(|&(f, _)| f).collect();
        mask.sort_unstable();
        let mut out = match self.start_words(&mask, &pre.combos) {
            Some(from) => format!("{from} → {}", self.to_words(e)),
            None => format!("to {}", self.to_words(e)),
        };
        if let Some(cond) = self.condition_words(&mask, &pre.combos) {
            out.push_str(" when ");
            out.push_str(&cond);
        }
        let vars = self.model.skill_vars();
        let owners: Vec<&str> = pre.owners.iter().map(|&k| vars[k].name.as_str()).collect();
        if pre.combos.is_empty() {
            out.push_str(" (never: the precondition of ");
        } else {
            out.push_str(", with the precondition of ");
        }
        out.push_str(&owners.join(", "));
        if pre.combos.is_empty() {
            out.push(')');
        }
        out
    }
}
