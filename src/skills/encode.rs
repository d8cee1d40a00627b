//! The skills-based specification φ_skills (paper section 5.1, eqs. 2–5) and the full
//! specification φ_full (eq. 6) as a [`Spec`].
//!
//! Variables: every symbol is an environment variable (input), every skill partition a
//! system variable (output), in model order; the task's own inputs and outputs follow.
//! Sections:
//! * `[SYS_TRANS]`, eq. 2 (φ^s_t,pre), one line per skill a:
//!   `!(∨_{σp ∈ σ_pre(a)} ∧_{σ∈σp} σ') -> !a'`. Soft: synthesis-based repair may relax
//!   preconditions.
//! * `[ENV_TRANS]`, eq. 4 (φ^e_t,eff), one line per skill:
//!   `a -> ∨_j (∧ True_j' ∧ ∧ !False_j' ∧ ∧_{σ∈stay_j} (σ <-> σ'))`; then eq. 5
//!   (φ^e_t,no_act): `(∧_a !a) -> ∧_σ (σ <-> σ')`.
//! * `[ENV_TRANS_HARD]`, φ^e_t,mx_syms: at most one symbol of each factor holds, now and
//!   next, as `s_i -> !(s_{i+1} | ... | s_n)` per symbol.
//! * `[SYS_TRANS_HARD]`, φ^s_t,mx_skills: at most one skill runs, now and next, in the
//!   same form.
//! * `[ENV_INIT]`: at most one symbol of each factor holds at the start;
//!   `[SYS_INIT]`: no skill runs at the start.
//! * The task's sections are appended to the same sections, except its `[SYS_TRANS]`,
//!   which goes to `[SYS_TRANS_HARD]`: the paper treats φ^s_t,task as hard (section 5.2).

use super::predicates::{ground, GroundedPredicate, Predicate};
use super::{EncodeError, Partition, SkillModel};
use crate::logic::{FormulaArena, NodeId, Player, VarId, Vocabulary};
use crate::spec::{ExtraSection, IntVar, Line, Origin, Section, Spec};
use hashbrown::HashMap;

fn generated(formula: NodeId) -> Line {
    Line {
        formula,
        origin: Origin::Generated,
    }
}

/// `v_0 -> !(v_1 | ... | v_n)`, `v_1 -> !(v_2 | ...)`, ...: pairwise mutual exclusion in
/// n − 1 lines (the solver reads them as one at-most-one group).
fn at_most_one(arena: &mut FormulaArena, vars: &[VarId], primed: bool) -> Vec<NodeId> {
    let mut out = Vec::new();
    for i in 0..vars.len().saturating_sub(1) {
        let head = arena.var(vars[i], primed);
        let rest: Vec<NodeId> = vars[i + 1..]
            .iter()
            .map(|&v| arena.var(v, primed))
            .collect();
        let any = arena.or(rest);
        let none = arena.not(any);
        out.push(arena.implies(head, none));
    }
    out
}

/// The names a task file declares (a light scan: the full parse comes after the
/// model's variables have been added to the text).
struct TaskDeclarations {
    /// Declared in `[INPUT]`.
    inputs: Vec<String>,
    /// Declared in `[OUTPUT]`.
    outputs: Vec<String>,
}

/// The names `text` declares in `[INPUT]` and `[OUTPUT]`.
fn task_declarations(text: &str) -> TaskDeclarations {
    let (mut ins, mut outs) = (Vec::new(), Vec::new());
    let mut current: Option<bool> = None;
    for raw in text.lines() {
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        if body.starts_with('[') {
            current = match body {
                "[INPUT]" => Some(true),
                "[OUTPUT]" => Some(false),
                _ => None,
            };
            continue;
        }
        let name = body.split(':').next().unwrap_or("").trim().to_string();
        match current {
            Some(true) => ins.push(name),
            Some(false) => outs.push(name),
            None => {}
        }
    }
    TaskDeclarations {
        inputs: ins,
        outputs: outs,
    }
}

/// φ_skills alone (no task): eqs. 2–5 and both mutual exclusions.
pub fn encode_skills(model: &SkillModel) -> Result<Spec, EncodeError> {
    encode(model, "", "<no task>")
}

/// φ_full (eq. 6): the model's φ_skills plus the task, given as `.structuredslugs` text
/// over symbol and skill names and the task's own variables (`file` names it in errors).
/// The task need not declare symbols or skills; if it does, symbols must be inputs and
/// skills outputs.
pub fn encode(model: &SkillModel, task: &str, file: &str) -> Result<Spec, EncodeError> {
    encode_with_predicates(model, &[], task, file)
}

/// [`encode`] for a task that may also use named predicates grounded by example states
/// (see [`super::predicates`]): each use of a predicate (current or next) is replaced by
/// the symbols it grounds to, so predicates are not variables of the result.
pub fn encode_with_predicates(
    model: &SkillModel,
    predicates: &[Predicate],
    task: &str,
    file: &str,
) -> Result<Spec, EncodeError> {
    model.validate()?;
    let names = Names::new(model, predicates)?;
    let t = names.parse_task(task, file)?;
    let vocab = names.vocabulary(&t)?;
    let mut remap: HashMap<VarId, VarId> = HashMap::new();
    for (id, v) in t.vocab.iter() {
        // Every task name but the predicates (replaced below) is in the new vocabulary.
        if let Some(new) = vocab.get(&v.name) {
            remap.insert(id, new);
        }
    }
    let mut spec = Spec {
        vocab,
        ..Spec::default()
    };
    spec.ints = t
        .ints
        .iter()
        .map(|iv| IntVar {
            bits: iv.bits.iter().map(|b| remap[b]).collect(),
            ..iv.clone()
        })
        .collect();

    let vars = ModelVars::new(model, &names, spec.vocab.n_env());
    vars.write(&mut spec);
    TaskVars::new(&names, &t, &remap, &vars).write(&t, &mut spec);
    Ok(spec)
}

/// The names a task may use besides its own variables, and what each stands for.
struct Names {
    /// The model's symbols, in model order.
    symbols: Vec<String>,
    /// The model's skill partitions, in model order.
    skills: Vec<String>,
    /// Each given skill split into partitions, with the indices of its partitions.
    aliases: HashMap<String, Vec<usize>>,
    /// The task's predicates, grounded on the model.
    grounded: HashMap<String, GroundedPredicate>,
}

impl Names {
    /// The model's names, and the predicates grounded on it under names of their own.
    fn new(model: &SkillModel, predicates: &[Predicate]) -> Result<Self, EncodeError> {
        let symbols: Vec<String> = model.symbols.iter().map(|s| s.name.clone()).collect();
        let skills: Vec<String> = model.skill_vars().into_iter().map(|v| v.name).collect();
        let aliases = split_skill_aliases(model, &skills);
        let mut names = Names {
            symbols,
            skills,
            aliases,
            grounded: HashMap::new(),
        };
        for (i, p) in predicates.iter().enumerate() {
            let path = format!("predicates[{i}]");
            super::check_name(&p.name, &format!("{path}.name"))?;
            if names.symbols.contains(&p.name)
                || names.skills.contains(&p.name)
                || names.aliases.contains_key(&p.name)
                || names.grounded.contains_key(&p.name)
            {
                return Err(EncodeError::Duplicate(p.name.clone()));
            }
            names
                .grounded
                .insert(p.name.clone(), ground(model, p, &path)?);
        }
        Ok(names)
    }

    /// The task parsed with the model's variables declared, after checking that it
    /// declares no symbol or predicate as an output and no skill as an input.
    fn parse_task(&self, task: &str, file: &str) -> Result<Spec, EncodeError> {
        // Declare the model's variables in the task text so that it parses; they go at
        // the end so that the task's own line numbers stay right in errors.
        let TaskDeclarations {
            inputs: ins,
            outputs: outs,
        } = task_declarations(task);
        for n in &outs {
            if self.symbols.contains(n) || self.grounded.contains_key(n) {
                return Err(EncodeError::WrongPlayer {
                    name: n.clone(),
                    declared: "an output",
                    expected: "an input (a symbol)",
                });
            }
        }
        for n in &ins {
            if self.skills.contains(n) {
                return Err(EncodeError::WrongPlayer {
                    name: n.clone(),
                    declared: "an input",
                    expected: "an output (a skill)",
                });
            }
        }
        let mut text = task.to_string();
        text.push_str("\n[INPUT]\n");
        let mut preds: Vec<&String> = self.grounded.keys().collect();
        preds.sort();
        for n in self
            .symbols
            .iter()
            .chain(preds)
            .filter(|n| !ins.contains(n))
        {
            text.push_str(n);
            text.push('\n');
        }
        text.push_str("\n[OUTPUT]\n");
        let mut alias_names: Vec<&String> = self.aliases.keys().collect();
        alias_names.sort();
        for n in self
            .skills
            .iter()
            .chain(alias_names)
            .filter(|n| !outs.contains(n))
        {
            text.push_str(n);
            text.push('\n');
        }
        Ok(crate::spec::structured::parse(&text, file)?)
    }

    /// The encoded spec's vocabulary, in the final order: symbols, task inputs, skills,
    /// task outputs (predicates and aliases are replaced, so they are not variables).
    fn vocabulary(&self, t: &Spec) -> Result<Vocabulary, EncodeError> {
        let mut env = self.symbols.clone();
        let mut sys = self.skills.clone();
        for (_, v) in t.vocab.iter() {
            match v.player {
                Player::Env
                    if !self.symbols.contains(&v.name) && !self.grounded.contains_key(&v.name) =>
                {
                    env.push(v.name.clone())
                }
                Player::Sys
                    if !self.skills.contains(&v.name) && !self.aliases.contains_key(&v.name) =>
                {
                    sys.push(v.name.clone())
                }
                _ => {}
            }
        }
        Vocabulary::new(env, sys).map_err(EncodeError::Duplicate)
    }
}

/// A given skill split into partitions may still be named in the task (e.g. a fairness
/// `f_to_c -> green_at_C` written before learning split `f_to_c`): the name stands for
/// "one of its partitions runs". Maps each such name to its partitions' indices.
fn split_skill_aliases(model: &SkillModel, skills: &[String]) -> HashMap<String, Vec<usize>> {
    model
        .skills
        .iter()
        .filter(|s| s.partitions.len() > 1 && !skills.contains(&s.name))
        .map(|s| {
            let parts = model
                .skill_vars()
                .iter()
                .enumerate()
                .filter(|(_, v)| model.skills[v.skill].name == s.name)
                .map(|(k, _)| k)
                .collect();
            (s.name.clone(), parts)
        })
        .collect()
}

/// The model and the variables of the encoded spec that stand for its symbols and skills.
struct ModelVars<'m> {
    /// The model being encoded.
    model: &'m SkillModel,
    /// Each symbol's variable, in model order.
    sym_var: Vec<VarId>,
    /// Each skill partition's variable, in model order.
    skill_var: Vec<VarId>,
}

impl<'m> ModelVars<'m> {
    /// The symbols first, the skills after the `n_env` inputs.
    fn new(model: &'m SkillModel, names: &Names, n_env: usize) -> Self {
        let sym_var: Vec<VarId> = (0..names.symbols.len()).map(|i| VarId(i as u32)).collect();
        let skill_var: Vec<VarId> = (0..names.skills.len())
            .map(|i| VarId((n_env + i) as u32))
            .collect();
        ModelVars {
            model,
            sym_var,
            skill_var,
        }
    }

    /// The variable of the symbol named `name`.
    fn sym(&self, name: &str) -> VarId {
        // Validation proved every name in the model resolves.
        self.sym_var[self.model.symbol_index(name).unwrap_or(0)]
    }

    /// Fills `spec`'s sections with φ_skills: eqs. 2, 4 and 5, both mutual exclusions
    /// and the start.
    fn write(&self, spec: &mut Spec) {
        let a = &mut spec.arena;
        let mut env_trans = Vec::new();
        let mut sys_trans = Vec::new();
        for (k, v) in self.model.skill_vars().iter().enumerate() {
            let part = &self.model.skills[v.skill].partitions[v.partition];
            sys_trans.push(self.precondition(a, part, k));
            env_trans.push(self.effect(a, part, k));
        }
        env_trans.push(self.no_action(a));

        let factor_vars: Vec<Vec<VarId>> = (0..self.model.factors.len())
            .map(|f| {
                self.model
                    .symbols_of(f)
                    .into_iter()
                    .map(|i| self.sym_var[i])
                    .collect()
            })
            .collect();
        let mut env_hard = Vec::new();
        for vars in &factor_vars {
            env_hard.extend(at_most_one(a, vars, false));
            env_hard.extend(at_most_one(a, vars, true));
        }
        let mut sys_hard = at_most_one(a, &self.skill_var, false);
        sys_hard.extend(at_most_one(a, &self.skill_var, true));

        // The start, as the skills' own invariants require it: at most one symbol of
        // each factor (the transition rules exclude other starts anyway, since the
        // environment has no move there, but without this line every one of them is a
        // game state) and no skill running (without it, the robotics semantics would
        // have to win from every combination of running skills). They belong to the
        // model, not to a task, so that one task file encodes on any model of its
        // domain, learned or written.
        let mut env_init = Vec::new();
        for vars in &factor_vars {
            env_init.extend(at_most_one(a, vars, false));
        }
        let sys_init = self.none_running(a);

        spec.env_init = env_init.into_iter().map(generated).collect();
        spec.sys_init = sys_init.into_iter().map(generated).collect();
        spec.env_trans = env_trans.into_iter().map(generated).collect();
        spec.sys_trans = sys_trans.into_iter().map(generated).collect();
        spec.env_trans_hard = env_hard.into_iter().map(generated).collect();
        spec.sys_trans_hard = sys_hard.into_iter().map(generated).collect();
    }

    /// Eq. 2 for partition `k`: it may run next only where a precondition holds next.
    fn precondition(&self, a: &mut FormulaArena, part: &Partition, k: usize) -> NodeId {
        let combos: Vec<NodeId> = part
            .precondition
            .iter()
            .map(|c| {
                let lits: Vec<NodeId> = c.iter().map(|n| a.var(self.sym(n), true)).collect();
                a.and(lits)
            })
            .collect();
        let any = a.or(combos);
        let none = a.not(any);
        let run_next = a.var(self.skill_var[k], true);
        let not_run = a.not(run_next);
        a.implies(none, not_run)
    }

    /// Eq. 4 for partition `k`: while it runs, one of its outcomes happens next.
    fn effect(&self, a: &mut FormulaArena, part: &Partition, k: usize) -> NodeId {
        let outcomes: Vec<NodeId> = part
            .outcomes
            .iter()
            .map(|o| {
                let mut conj: Vec<NodeId> = Vec::new();
                conj.extend(o.becomes_true.iter().map(|n| a.var(self.sym(n), true)));
                for n in &o.becomes_false {
                    let x = a.var(self.sym(n), true);
                    conj.push(a.not(x));
                }
                for n in &o.stay {
                    let now = a.var(self.sym(n), false);
                    let next = a.var(self.sym(n), true);
                    conj.push(a.iff(now, next));
                }
                a.and(conj)
            })
            .collect();
        let effect = a.or(outcomes);
        let running = a.var(self.skill_var[k], false);
        a.implies(running, effect)
    }

    /// Eq. 5: while no skill runs, every symbol keeps its value.
    fn no_action(&self, a: &mut FormulaArena) -> NodeId {
        let idle = self.none_running(a);
        let idle = a.and(idle);
        let keep: Vec<NodeId> = self
            .sym_var
            .iter()
            .map(|&s| {
                let now = a.var(s, false);
                let next = a.var(s, true);
                a.iff(now, next)
            })
            .collect();
        let keep = a.and(keep);
        a.implies(idle, keep)
    }

    /// `!a` for every skill partition a, current copy.
    fn none_running(&self, a: &mut FormulaArena) -> Vec<NodeId> {
        self.skill_var
            .iter()
            .map(|&s| {
                let x = a.var(s, false);
                a.not(x)
            })
            .collect()
    }
}

/// What each of the task's variables becomes in the encoded spec.
struct TaskVars<'a> {
    /// The task's predicate variables, with what they ground to.
    by_var: HashMap<VarId, &'a GroundedPredicate>,
    /// The task's alias variables, with their partitions' indices.
    by_alias: HashMap<VarId, &'a Vec<usize>>,
    /// Every other task variable's new variable.
    remap: &'a HashMap<VarId, VarId>,
    /// The model's variables, which predicates and aliases are written over.
    vars: &'a ModelVars<'a>,
}

impl<'a> TaskVars<'a> {
    /// The replacements for the variables of the parsed task `t`.
    fn new(
        names: &'a Names,
        t: &Spec,
        remap: &'a HashMap<VarId, VarId>,
        vars: &'a ModelVars<'a>,
    ) -> Self {
        let by_var = t
            .vocab
            .iter()
            .filter_map(|(id, v)| names.grounded.get(&v.name).map(|g| (id, g)))
            .collect();
        let by_alias = t
            .vocab
            .iter()
            .filter_map(|(id, v)| names.aliases.get(&v.name).map(|a| (id, a)))
            .collect();
        TaskVars {
            by_var,
            by_alias,
            remap,
            vars,
        }
    }

    /// The formula that task variable `v` (next copy if `primed`) becomes in `arena`.
    fn leaf(&self, arena: &mut FormulaArena, v: VarId, primed: bool) -> NodeId {
        if let Some(g) = self.by_var.get(&v) {
            return g.formula(arena, &self.vars.sym_var, primed);
        }
        if let Some(parts) = self.by_alias.get(&v) {
            let lits: Vec<NodeId> = parts
                .iter()
                .map(|&k| arena.var(self.vars.skill_var[k], primed))
                .collect();
            return arena.or(lits);
        }
        arena.var(self.remap[&v], primed)
    }

    /// Appends the task `t`'s sections to `spec`'s, with its variables renumbered and
    /// its predicates replaced by their symbols.
    fn write(&self, t: &Spec, spec: &mut Spec) {
        let mut map =
            |arena: &mut FormulaArena, v: VarId, primed: bool| self.leaf(arena, v, primed);
        for (from, to) in [
            (Section::EnvInit, Section::EnvInit),
            (Section::SysInit, Section::SysInit),
            (Section::EnvTrans, Section::EnvTrans),
            (Section::EnvTransHard, Section::EnvTransHard),
            (Section::SysTrans, Section::SysTransHard),
            (Section::SysTransHard, Section::SysTransHard),
            (Section::EnvLiveness, Section::EnvLiveness),
            (Section::SysLiveness, Section::SysLiveness),
        ] {
            for l in t.section(from) {
                let formula = spec.arena.import_with(&t.arena, l.formula, &mut map);
                // Range lines of integers stay where the reader puts them, so that the
                // written file reads back the same.
                let to = if matches!(l.origin, Origin::RangeLimit(_)) {
                    from
                } else {
                    to
                };
                spec.section_mut(to).push(Line {
                    formula,
                    origin: l.origin,
                });
            }
        }
        for x in &t.extra {
            let lines = x
                .lines
                .iter()
                .map(|l| Line {
                    formula: spec.arena.import_with(&t.arena, l.formula, &mut map),
                    origin: l.origin,
                })
                .collect();
            spec.extra.push(ExtraSection {
                header: x.header.clone(),
                lines,
            });
        }
    }
}

/// The task's predicates as formulas over the symbols of `spec` (encoded from `model`),
/// current copy, built in `spec`'s arena: to read a state in the task's own words.
pub fn predicate_formulas(
    model: &SkillModel,
    predicates: &[Predicate],
    spec: &mut Spec,
) -> Result<Vec<(String, NodeId)>, EncodeError> {
    let sym_var: Vec<VarId> = (0..model.symbols.len()).map(|i| VarId(i as u32)).collect();
    let mut out = Vec::new();
    for (i, p) in predicates.iter().enumerate() {
        let g = ground(model, p, &format!("predicates[{i}]"))?;
        out.push((p.name.clone(), g.formula(&mut spec.arena, &sym_var, false)));
    }
    Ok(out)
}
