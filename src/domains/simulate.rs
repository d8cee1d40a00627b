//! Closed-loop execution of a synthesized strategy on a simulator (paper 7.6): sense
//! the symbols from the noisy continuous state through the model's groundings, follow
//! the strategy's reply to that input, execute the skill it chooses with the
//! simulator's noise and nondeterminism, and drive the user's variables (Switch,
//! React, ...) by a random environment that keeps to the spec's assumptions (it only
//! picks inputs the strategy has a successor for, so every environment move is one the
//! spec allows).
//!
//! Reported per run and in total: how often each liveness goal held (on a step, as
//! Slugs reads liveness: on the transition), safety violations (the sensed input is not
//! one the strategy allows from where it is: the world did something the model says
//! cannot happen), steps where some factor matched no symbol, steps where some factor
//! matched more than one, and skills the oracle refused.
//!
//! A skill of the model that the domain was not given (a repair's suggestion) runs as a
//! scripted move: refused unless the sensed symbols meet its precondition, else the
//! objects are moved to a configuration drawn from the domain's own (up to
//! [`SCRIPT_TRIES`] draws) whose sensed symbols are those of an outcome drawn by its
//! frequency (σ^True hold, σ^False do not, every other symbol as it was). An outcome no
//! draw reaches is counted as an unreachable move and leaves the world as it was.

use super::{Domain, World};
use crate::logic::eval::{set_bit, Partial, Program, Tri};
use crate::skills::grounding::seeded;
use crate::skills::SkillModel;
use crate::solution::{Deadline, Strategy};
use crate::spec::Spec;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How to simulate.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Runs.
    pub runs: usize,
    /// Steps per run.
    pub steps: usize,
    /// Seed of the whole simulation.
    pub seed: u64,
    /// The user changes its inputs (to another value the strategy allows) a few steps
    /// after the robot reached a goal, or after this many steps regardless.
    pub max_hold: usize,
    /// Keep the run's trace (worlds, skills) for drawing.
    pub trace: bool,
    /// Stop at this time: no new run starts, and the running one ends within a few
    /// hundred steps (the runs done so far, the last one cut short, are reported).
    pub deadline: Option<Deadline>,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            runs: 100,
            steps: 60,
            seed: 1,
            max_hold: 40,
            trace: false,
            deadline: None,
        }
    }
}

/// What one run did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunReport {
    /// Steps taken.
    pub steps: usize,
    /// Per liveness goal (spec order): steps on which it held (Slugs' reading; a goal
    /// `Switch -> X` holds whenever Switch is false).
    pub goals_visited: Vec<usize>,
    /// Per liveness goal: steps on which it held because of the world, not only the
    /// user's inputs (with the symbols unknown it would not be known to hold).
    pub goals_reached: Vec<usize>,
    /// Steps where the sensed input had no successor in the strategy.
    pub safety_violations: usize,
    /// Steps where some factor matched no symbol (on a factor the model never leaves
    /// without one: where some outcome does, "no symbol" is a state it names).
    pub no_symbol_steps: usize,
    /// Steps where some factor matched more than one symbol.
    pub ambiguous_steps: usize,
    /// Skills the strategy chose that the oracle refused (for a scripted skill: run
    /// outside its precondition).
    pub refused_skills: usize,
    /// Steps a scripted skill (one the domain was not given) moved the objects.
    pub scripted_moves: usize,
    /// Steps a scripted skill's drawn outcome was reached by no configuration drawn.
    pub unreachable_moves: usize,
    /// Whether the run stopped because the model could not be trusted: a sensing step
    /// matched no symbol of some factor, or several. The strategy then stops there
    /// (no skill runs on a state the model cannot name); in the total, the runs that
    /// stopped so.
    pub stopped_unknown: usize,
    /// Skills run, one per step (`-` when none).
    #[serde(skip)]
    pub skills: Vec<String>,
    /// The sensed states, one per step plus the start.
    #[serde(skip)]
    pub states: Vec<Vec<f64>>,
    /// The user inputs per step (0/1 each).
    #[serde(skip)]
    pub inputs: Vec<Vec<u8>>,
    /// The true configurations, one per step plus the start.
    #[serde(skip)]
    pub worlds: Vec<World>,
}

/// All runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Report {
    /// The liveness goals, as the spec writes them (by index: `goal 0`, ...).
    pub goals: usize,
    /// The user inputs the environment drove.
    pub user_inputs: Vec<String>,
    /// Per run.
    pub runs: Vec<RunReport>,
    /// Runs in which every goal was reached (not only held) at least once.
    pub runs_all_goals: usize,
    /// Sum over runs.
    pub total: RunReport,
    /// Whether the deadline stopped the simulation before all runs were done.
    pub stopped_by_deadline: bool,
    /// Whether the deadline also cut the last run short (its steps are those taken).
    pub last_run_cut: bool,
}

/// Why a simulation could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Strategy, spec and model do not fit together.
    #[error("{0}")]
    Mismatch(String),
    /// No random start satisfied the initial condition.
    #[error("no start found: {0}")]
    NoStart(String),
    /// The model rejected a state (dimension or non-finite value).
    #[error("{0}")]
    Model(#[from] crate::skills::ModelError),
}

/// How a skill variable of the spec runs on the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Runner {
    /// A given skill: its index in [`Domain::skills`].
    Given(usize),
    /// A skill the domain was not given: a scripted move by this partition of the
    /// model's skill.
    Scripted { skill: usize, partition: usize },
}

/// Configurations drawn to reach a scripted skill's outcome.
pub const SCRIPT_TRIES: usize = 4000;

/// Positions of everything the loop reads and writes.
struct Wiring {
    /// Per model symbol: its variable position.
    symbol_pos: Vec<usize>,
    /// User inputs: variable positions.
    user_pos: Vec<usize>,
    /// Per skill variable position: how it runs.
    skill_pos: Vec<(usize, Runner)>,
    n_env: usize,
    words: usize,
    /// Per factor: whether the model predicts states with no symbol of it (some
    /// outcome makes a symbol of it false and none true), so that sensing none of its
    /// symbols names a state.
    gaps: Vec<bool>,
}

/// Per factor of `model`: whether some outcome leaves it without a symbol.
fn gap_factors(model: &SkillModel) -> Vec<bool> {
    let factor_of = |name: &String| {
        model
            .symbol_index(name)
            .map(|i| model.symbols[i].factor.as_str())
    };
    model
        .factors
        .iter()
        .map(|f| {
            model.skills.iter().flat_map(|s| &s.partitions).any(|p| {
                p.outcomes.iter().any(|o| {
                    let here = |v: &Vec<String>| v.iter().any(|n| factor_of(n) == Some(&f.name));
                    here(&o.becomes_false) && !here(&o.becomes_true)
                })
            })
        })
        .collect()
}

fn wire(
    domain: &dyn Domain,
    model: &SkillModel,
    spec: &Spec,
    s: &Strategy,
) -> Result<Wiring, SimError> {
    let names: Vec<String> = spec.vocab.iter().map(|(_, v)| v.name.clone()).collect();
    if names != s.variables {
        return Err(SimError::Mismatch(
            "the strategy's variables are not the spec's".into(),
        ));
    }
    let pos = |n: &str| names.iter().position(|v| v == n);
    let symbol_pos = model
        .symbols
        .iter()
        .map(|sym| {
            pos(&sym.name).ok_or_else(|| {
                SimError::Mismatch(format!("symbol `{}` is not a spec variable", sym.name))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let n_env = spec.vocab.n_env();
    let user_pos = (0..n_env).filter(|i| !symbol_pos.contains(i)).collect();
    let given = domain.skills();
    let mut skill_pos = Vec::new();
    for v in model.skill_vars() {
        let skill = &model.skills[v.skill].name;
        let k = match given.iter().position(|g| g == skill) {
            Some(k) => Runner::Given(k),
            None => Runner::Scripted {
                skill: v.skill,
                partition: v.partition,
            },
        };
        let p = pos(&v.name).ok_or_else(|| {
            SimError::Mismatch(format!("skill `{}` is not a spec variable", v.name))
        })?;
        skill_pos.push((p, k));
    }
    Ok(Wiring {
        symbol_pos,
        user_pos,
        skill_pos,
        n_env,
        words: spec.vocab.words().max(1),
        gaps: gap_factors(model),
    })
}

fn pack(state: &[u8], words: usize) -> Vec<u64> {
    let mut w = vec![0u64; words];
    for (i, &b) in state.iter().enumerate() {
        set_bit(&mut w, i, b == 1);
    }
    w
}

/// The environment part a sensed state gives: symbols from the groundings, user inputs
/// as given; and whether some factor matched none / more than one symbol.
fn sense(
    model: &SkillModel,
    wiring: &Wiring,
    x: &[f64],
    user: &[u8],
) -> Result<(Vec<u8>, bool, bool), SimError> {
    let holding = model.holding(x)?;
    let mut env = vec![0u8; wiring.n_env];
    for &s in &holding {
        env[wiring.symbol_pos[s]] = 1;
    }
    for (k, &p) in wiring.user_pos.iter().enumerate() {
        env[p] = user[k];
    }
    let mut none = false;
    let mut many = false;
    for f in 0..model.factors.len() {
        let n = model
            .symbols_of(f)
            .iter()
            .filter(|s| holding.contains(s))
            .count();
        none |= n == 0 && !model.symbols_of(f).is_empty() && !wiring.gaps[f];
        many |= n > 1;
    }
    Ok((env, none, many))
}

/// What the model reads of the observed state `x`: `x` itself, or, for a model that
/// senses camera images (it carries a projection), the components of the image the
/// domain's camera takes of `x` (drawn from `rng`; models without one draw nothing, so
/// their runs are unchanged).
fn camera(
    domain: &dyn Domain,
    model: &SkillModel,
    x: &[f64],
    rng: &mut crate::skills::ChaCha,
) -> Result<Vec<f64>, SimError> {
    if model.projection.is_none() {
        return Ok(x.to_vec());
    }
    let im = domain.render(x, rng).ok_or_else(|| {
        SimError::Mismatch(format!(
            "the model senses camera images, and the {} simulator has no camera",
            domain.name()
        ))
    })?;
    Ok(model.sense_image(im.width, im.height, &im.pixels)?)
}

/// Everything one simulation reads, shared by its runs.
struct Loop<'a> {
    domain: &'a dyn Domain,
    model: &'a SkillModel,
    s: &'a Strategy,
    wiring: Wiring,
    goals: Vec<Program>,
    opts: &'a SimOptions,
}

/// Where a run starts: the world, its observation, the user inputs, the strategy's
/// initial node, and whether sensing found no symbol / several for some factor.
type Start = (World, Vec<f64>, Vec<u8>, usize, bool, bool);

/// How many steps a run takes between looks at the deadline (a step costs
/// microseconds, the clock tens of nanoseconds).
const STEPS_PER_CLOCK: usize = 256;

impl Loop<'_> {
    /// The environment part of a strategy node's state.
    fn env_of(&self, node: usize) -> &[u8] {
        &self.s.nodes[node].state[..self.wiring.n_env]
    }

    /// A random start the strategy has an initial node for, one whose sensing names a
    /// symbol of every factor when some draw gives one (a model may lack symbols for
    /// some configurations: blocks' spec 4 names no table height for green at F, G or
    /// B), else the first such start drawn.
    fn start(&self, rng: &mut ChaCha8Rng) -> Result<Start, SimError> {
        let (model, wiring) = (self.model, &self.wiring);
        let mut unnamed: Option<Start> = None;
        for _ in 0..10_000 {
            let world = self.domain.random_world(rng);
            let x = self.domain.observe(&world, rng);
            let user: Vec<u8> = wiring
                .user_pos
                .iter()
                .map(|_| rng.gen_range(0..2))
                .collect();
            let reading = camera(self.domain, model, &x, rng)?;
            let (env, none, many) = sense(model, wiring, &reading, &user)?;
            if let Some(&n) = self
                .s
                .initial
                .iter()
                .find(|&&n| self.env_of(n as usize) == env.as_slice())
            {
                if !(none || many) {
                    return Ok((world, x, user, n as usize, none, many));
                }
                if unnamed.is_none() {
                    unnamed = Some((world, x, user, n as usize, none, many));
                }
            }
        }
        if let Some(start) = unnamed {
            return Ok(start);
        }
        Err(SimError::NoStart(format!(
            "10000 random {} configurations matched no initial node of the strategy",
            self.domain.name()
        )))
    }

    /// The successor of `node` the run takes on the sensed input, if the strategy has
    /// one: the same user inputs while they are held (`since < hold`), else another
    /// value the strategy allows, at random. A change resets `since` and `hold`.
    fn choose(
        &self,
        node: usize,
        sensed: &[u8],
        (since, hold): (&mut usize, &mut usize),
        rng: &mut ChaCha8Rng,
    ) -> Option<usize> {
        let s = self.s;
        let matches_symbols = |m: usize| {
            self.wiring
                .symbol_pos
                .iter()
                .all(|&p| s.nodes[m].state[p] == sensed[p])
        };
        let options: Vec<usize> = s.nodes[node]
            .trans
            .iter()
            .map(|&m| m as usize)
            .filter(|&m| matches_symbols(m))
            .collect();
        let (keep, change): (Vec<usize>, Vec<usize>) =
            options.iter().partition(|&&m| self.env_of(m) == sensed);
        *since += 1;
        if options.is_empty() {
            None
        } else if !keep.is_empty() && (change.is_empty() || *since < *hold) {
            Some(keep[0])
        } else {
            *since = 0;
            *hold = self.opts.max_hold;
            let pool = if change.is_empty() { &keep } else { &change };
            Some(pool[rng.gen_range(0..pool.len())])
        }
    }

    /// Counts the goals the step from `node` to `next` fulfils. The goal is reached
    /// (not only held) when it holds and its truth depends on the world: with the
    /// symbols unknown (user inputs and skills as they are) it is not already true.
    /// `!BluePerson -> !blue_set` with BluePerson false depends on blue_set; with
    /// BluePerson true it holds whatever the plates do. A user who saw the robot
    /// finish changes its mind soon (not on the step of a change: the goal then was
    /// the old one), so a reached goal shortens `hold`.
    fn count_goals(
        &self,
        (node, next): (usize, usize),
        run: &mut RunReport,
        (since, hold): (usize, &mut usize),
        scratch: &mut Vec<u8>,
        rng: &mut ChaCha8Rng,
    ) {
        let (s, wiring) = (self.s, &self.wiring);
        let (a, b) = (
            pack(&s.nodes[node].state, wiring.words),
            pack(&s.nodes[next].state, wiring.words),
        );
        let mut known = vec![u64::MAX; wiring.words];
        for &p in &wiring.symbol_pos {
            set_bit(&mut known, p, false);
        }
        for (g, prog) in self.goals.iter().enumerate() {
            if !prog.eval(&a, &b, scratch) {
                continue;
            }
            run.goals_visited[g] += 1;
            let cur = Partial {
                value: &a,
                known: &known,
            };
            let nxt = Partial {
                value: &b,
                known: &known,
            };
            if prog.eval3(cur, nxt, scratch) != Tri::True {
                run.goals_reached[g] += 1;
                if *hold == self.opts.max_hold && since > 0 {
                    *hold = since + rng.gen_range(2..=6);
                }
            }
        }
    }

    /// With `opts.trace`, records one step: the skill run (`-` for none), the reading,
    /// the world and the user's inputs after it.
    fn trace(
        &self,
        run: &mut RunReport,
        running: Option<Runner>,
        x: Vec<f64>,
        world: &World,
        user: &[u8],
    ) {
        if !self.opts.trace {
            return;
        }
        run.skills.push(match running {
            Some(Runner::Given(k)) => self.domain.skills()[k].clone(),
            Some(Runner::Scripted { skill, .. }) => self.model.skills[skill].name.clone(),
            None => "-".into(),
        });
        run.states.push(x);
        run.worlds.push(world.clone());
        run.inputs.push(user.to_vec());
    }

    /// The symbols the model senses in `world` (one fresh observation).
    fn holding(&self, world: &World, rng: &mut ChaCha8Rng) -> Result<Vec<usize>, SimError> {
        let x = self.domain.observe(world, rng);
        let reading = camera(self.domain, self.model, &x, rng)?;
        Ok(self.model.holding(&reading)?)
    }

    /// A scripted skill (partition `part` of model skill `skill`) run in `world`: the
    /// world after it (see the module's notes); refusals and unreachable outcomes are
    /// counted in `run`.
    fn scripted(
        &self,
        world: &World,
        (skill, part): (usize, usize),
        run: &mut RunReport,
        rng: &mut ChaCha8Rng,
    ) -> Result<World, SimError> {
        let model = self.model;
        let p = &model.skills[skill].partitions[part];
        let now = self.holding(world, rng)?;
        let holds = |name: &String| model.symbol_index(name).is_some_and(|i| now.contains(&i));
        if !p.precondition.iter().any(|c| c.iter().all(holds)) {
            run.refused_skills += 1;
            return Ok(world.clone());
        }
        let Some(o) = pick_outcome(&p.outcomes, rng) else {
            run.unreachable_moves += 1;
            return Ok(world.clone());
        };
        // Per symbol: must it hold afterwards?
        let want: Vec<bool> = (0..model.symbols.len())
            .map(|i| {
                let name = &model.symbols[i].name;
                if o.becomes_true.contains(name) {
                    true
                } else if o.becomes_false.contains(name) {
                    false
                } else {
                    now.contains(&i)
                }
            })
            .collect();
        for _ in 0..SCRIPT_TRIES {
            let w = self.domain.random_world(rng);
            let h = self.holding(&w, rng)?;
            if (0..want.len()).all(|i| want[i] == h.contains(&i)) {
                run.scripted_moves += 1;
                return Ok(w);
            }
        }
        run.unreachable_moves += 1;
        Ok(world.clone())
    }

    /// One run of at most `opts.steps` steps; the flag says the deadline cut it short.
    fn run(
        &self,
        rng: &mut ChaCha8Rng,
        scratch: &mut Vec<u8>,
    ) -> Result<(RunReport, bool), SimError> {
        let (domain, wiring, opts) = (self.domain, &self.wiring, self.opts);
        let mut run = RunReport {
            goals_visited: vec![0; self.goals.len()],
            goals_reached: vec![0; self.goals.len()],
            ..RunReport::default()
        };
        // The user's state: steps since the last change, and after how many steps it
        // changes again (set when a goal is reached).
        let (mut since, mut hold) = (0usize, opts.max_hold);
        let (mut world, x, mut user, mut node, none, many) = self.start(rng)?;
        run.no_symbol_steps += usize::from(none);
        run.ambiguous_steps += usize::from(many);
        if opts.trace {
            run.states.push(x);
            run.worlds.push(world.clone());
            run.inputs.push(user.clone());
        }
        // A state the model cannot name (no symbol of a factor, or two) is not one the
        // strategy can act on: the run stops before any skill runs there.
        run.stopped_unknown = usize::from(none || many);
        for step in 0..opts.steps {
            if run.stopped_unknown > 0 {
                break;
            }
            if step % STEPS_PER_CLOCK == STEPS_PER_CLOCK - 1
                && opts.deadline.as_ref().is_some_and(Deadline::passed)
            {
                return Ok((run, true));
            }
            let cur = &self.s.nodes[node].state;
            let running = wiring
                .skill_pos
                .iter()
                .find(|&&(p, _)| cur[p] == 1)
                .map(|&(_, k)| k);
            match running {
                Some(Runner::Given(k)) => {
                    if domain.executable(&world).get(k) == Some(&true) {
                        world = domain.execute(&world, k, rng);
                    } else {
                        run.refused_skills += 1;
                    }
                }
                Some(Runner::Scripted { skill, partition }) => {
                    world = self.scripted(&world, (skill, partition), &mut run, rng)?;
                }
                None => {}
            }
            let x = domain.observe(&world, rng);
            let reading = camera(domain, self.model, &x, rng)?;
            let (sensed, none, many) = sense(self.model, wiring, &reading, &user)?;
            run.no_symbol_steps += usize::from(none);
            run.ambiguous_steps += usize::from(many);
            if none || many {
                // Counted, and the run stops here.
                run.stopped_unknown = 1;
                run.steps += 1;
                self.trace(&mut run, running, x, &world, &user);
                continue;
            }
            let Some(next) = self.choose(node, &sensed, (&mut since, &mut hold), rng) else {
                // The world left what the strategy allows: count it and resynchronise
                // on any node with this input, or stop the run.
                run.safety_violations += 1;
                match (0..self.s.nodes.len()).find(|&m| self.env_of(m) == sensed.as_slice()) {
                    Some(m) => {
                        node = m;
                        run.steps += 1;
                        continue;
                    }
                    None => break,
                }
            };
            user = wiring
                .user_pos
                .iter()
                .map(|&p| self.s.nodes[next].state[p])
                .collect();
            self.count_goals((node, next), &mut run, (since, &mut hold), scratch, rng);
            self.trace(&mut run, running, x, &world, &user);
            node = next;
            run.steps += 1;
        }
        Ok((run, false))
    }
}

impl Report {
    /// Adds a finished (or cut short) run to the totals and the list.
    fn add(&mut self, run: RunReport) {
        let t = &mut self.total;
        t.steps += run.steps;
        t.safety_violations += run.safety_violations;
        t.no_symbol_steps += run.no_symbol_steps;
        t.ambiguous_steps += run.ambiguous_steps;
        t.refused_skills += run.refused_skills;
        t.scripted_moves += run.scripted_moves;
        t.unreachable_moves += run.unreachable_moves;
        t.stopped_unknown += run.stopped_unknown;
        for g in 0..self.goals {
            t.goals_visited[g] += run.goals_visited[g];
            t.goals_reached[g] += run.goals_reached[g];
        }
        if run.goals_reached.iter().all(|&v| v > 0) {
            self.runs_all_goals += 1;
        }
        self.runs.push(run);
    }
}

/// One of `outcomes` drawn by frequency (uniformly when no frequency is positive).
fn pick_outcome<'o>(
    outcomes: &'o [crate::skills::Outcome],
    rng: &mut ChaCha8Rng,
) -> Option<&'o crate::skills::Outcome> {
    let total: f64 = outcomes.iter().map(|o| o.frequency.max(0.0)).sum();
    if outcomes.is_empty() {
        return None;
    }
    if total <= 0.0 {
        return outcomes.get(rng.gen_range(0..outcomes.len()));
    }
    let mut r = rng.gen_range(0.0..total);
    for o in outcomes {
        r -= o.frequency.max(0.0);
        if r < 0.0 {
            return Some(o);
        }
    }
    outcomes.last()
}

/// Runs the strategy `s` of `spec` (the encoding of `model` plus a task) on `domain`.
/// The deadline is looked at before each run and every few hundred steps; a run it
/// cuts short is reported with the steps it took.
pub fn simulate(
    domain: &dyn Domain,
    model: &SkillModel,
    spec: &Spec,
    s: &Strategy,
    opts: &SimOptions,
) -> Result<Report, SimError> {
    simulate_with_progress(domain, model, spec, s, opts, &|_| {})
}

/// [`simulate`], calling `progress` with the number of runs finished after each run.
pub fn simulate_with_progress(
    domain: &dyn Domain,
    model: &SkillModel,
    spec: &Spec,
    s: &Strategy,
    opts: &SimOptions,
    progress: &dyn Fn(usize),
) -> Result<Report, SimError> {
    let wiring = wire(domain, model, spec, s)?;
    let goals: Vec<Program> = spec
        .sys_liveness
        .iter()
        .map(|l| Program::compile(&spec.arena, l.formula))
        .collect();
    let mut report = Report {
        goals: goals.len(),
        user_inputs: wiring
            .user_pos
            .iter()
            .map(|&p| s.variables[p].clone())
            .collect(),
        total: RunReport {
            goals_visited: vec![0; goals.len()],
            goals_reached: vec![0; goals.len()],
            ..RunReport::default()
        },
        ..Report::default()
    };
    let sim = Loop {
        domain,
        model,
        s,
        wiring,
        goals,
        opts,
    };
    let mut scratch = Vec::new();
    let mut rng = seeded(opts.seed);
    for _ in 0..opts.runs {
        if opts.deadline.as_ref().is_some_and(Deadline::passed) {
            report.stopped_by_deadline = true;
            break;
        }
        let (run, cut) = sim.run(&mut rng, &mut scratch)?;
        report.add(run);
        progress(report.runs.len());
        if cut {
            report.stopped_by_deadline = true;
            report.last_run_cut = true;
            break;
        }
    }
    Ok(report)
}
