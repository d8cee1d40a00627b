//! A plain spec prepared for synthesis-based repair, in the sections of the repair tool
//! of Pacheck et al. (2020): `[ENV_TRANS]` holds the skills' transitions, which may
//! change, `[SYS_TRANS]` their preconditions, which may be relaxed, the `_HARD`
//! sections what may not change; `[CHANGE_CONS]` relates a changed outcome (as the
//! current state) to the one it replaces it with (as the next), and a change at a
//! state and outcome is made only where `[NOT_ALLOWED_REPAIR]` holds (state as current,
//! outcome as next).

use super::field::FieldSpec;
use crate::logic::NodeId;
use crate::spec::Spec;

/// A plain spec and how synthesis-based repair reads it.
#[derive(Clone, Debug)]
pub struct PlainSpec {
    /// The spec as read.
    pub spec: Spec,
}

impl PlainSpec {
    /// Wraps `spec`.
    pub fn new(spec: Spec) -> PlainSpec {
        PlainSpec { spec }
    }

    /// The conjunction of the lines of the extra section `header`, if there is one.
    fn extra(spec: &mut Spec, header: &str) -> Option<NodeId> {
        let lines: Vec<NodeId> = spec
            .extra
            .iter()
            .filter(|x| x.header == header)
            .flat_map(|x| x.lines.iter().map(|l| l.formula))
            .collect();
        (!lines.is_empty()).then(|| spec.arena.and(lines))
    }

    /// The field: the game with ρe hard only and ρs hard only (the soft lines are
    /// evaluated per move and reply); every output is a skill and may change, as far
    /// as `[NOT_ALLOWED_REPAIR]` lets it; Σ are the inputs the soft environment lines
    /// read in the next state (the others are the user's).
    pub fn field_spec(&self) -> FieldSpec {
        let mut spec = self.spec.clone();
        let soft_env: Vec<NodeId> = spec.env_trans.drain(..).map(|l| l.formula).collect();
        let soft_sys: Vec<NodeId> = spec.sys_trans.drain(..).map(|l| l.formula).collect();
        let change_cons = Self::extra(&mut spec, "[CHANGE_CONS]");
        let not_allowed = Self::extra(&mut spec, "[NOT_ALLOWED_REPAIR]");
        let n_env = spec.vocab.n_env();
        let mut symbols: Vec<usize> = Vec::new();
        for &l in &soft_env {
            for (v, primed) in spec.arena.support(l) {
                if primed && v.index() < n_env && !symbols.contains(&v.index()) {
                    symbols.push(v.index());
                }
            }
        }
        symbols.sort_unstable();
        let n = spec.vocab.n_sys();
        FieldSpec {
            spec,
            soft_sys,
            soft_env,
            change_cons,
            not_allowed,
            skills: (n_env..n_env + n).collect(),
            extra: vec![true; n],
            relaxable: vec![true; n],
            restrictable: vec![true; n],
            fresh: false,
            symbols,
        }
    }
}
