//! Shared machinery of the checkers: the spec's formulas compiled once, packing of
//! `0/1` state vectors into words, readable rendering of valuations, and a small
//! allocation-free set of packed keys.

use super::scc::Graph;
use super::CheckError;
use crate::logic::enumerate::{Enumerator, Target, Workspace};
use crate::logic::{get_bit, set_bit, NodeId, Program, VarId, Vocabulary};
use crate::solution::InitSemantics;
use crate::spec::Spec;

/// Name of a semantics for messages.
pub(crate) fn semantics_name(s: InitSemantics) -> &'static str {
    match s {
        InitSemantics::Slugs => "Slugs",
        InitSemantics::Robotics => "robotics",
    }
}

/// The spec compiled for checking.
pub(crate) struct Prepared<'a> {
    pub spec: &'a Spec,
    /// Packed state width.
    pub words: usize,
    /// Number of environment variables.
    pub n_env: usize,
    /// Number of variables.
    pub n_vars: usize,
    /// Mask of the environment bits in a packed state.
    pub env_mask: Vec<u64>,
    pub env_init: Vec<Program>,
    pub sys_init: Vec<Program>,
    pub env_safety: Vec<Program>,
    pub sys_safety: Vec<Program>,
    pub assumptions: Vec<Program>,
    pub guarantees: Vec<Program>,
    /// Environment moves x' from a state, by the reference enumerator (never the
    /// solver's propagating one, so that a bug there cannot fool both).
    pub env_moves: Remembered,
    /// System replies y' after a state and an environment move, likewise.
    pub sys_replies: Remembered,
    pub scratch: Vec<u8>,
    pub ws: Workspace,
    /// Scratch of the transition enumerators.
    pub trans_ws: Workspace,
}

fn compile(spec: &Spec, fs: &[NodeId]) -> Vec<Program> {
    fs.iter()
        .map(|f| Program::compile(&spec.arena, *f))
        .collect()
}

/// The spec's formulas by role, as arena nodes.
struct Formulas {
    env_init: Vec<NodeId>,
    sys_init: Vec<NodeId>,
    env_safety: Vec<NodeId>,
    sys_safety: Vec<NodeId>,
    assumptions: Vec<NodeId>,
    guarantees: Vec<NodeId>,
}

impl Formulas {
    /// Collects the formulas of `spec`.
    fn of(spec: &Spec) -> Formulas {
        Formulas {
            env_init: spec.env_init.iter().map(|l| l.formula).collect(),
            sys_init: spec.sys_init.iter().map(|l| l.formula).collect(),
            env_safety: spec.env_safety(),
            sys_safety: spec.sys_safety(),
            assumptions: spec.assumptions(),
            guarantees: spec.guarantees(),
        }
    }

    /// Rejects a formula that mentions a variable outside the vocabulary.
    fn check_in_vocabulary(&self, spec: &Spec) -> Result<(), CheckError> {
        let n_vars = spec.vocab.len();
        let all = self
            .env_init
            .iter()
            .chain(&self.sys_init)
            .chain(&self.env_safety)
            .chain(&self.sys_safety)
            .chain(&self.assumptions)
            .chain(&self.guarantees);
        for f in all {
            if let Some((v, _)) = spec
                .arena
                .support(*f)
                .into_iter()
                .find(|(v, _)| v.index() >= n_vars)
            {
                return Err(CheckError::Unsupported(format!(
                    "a formula mentions variable id {} but the vocabulary has {n_vars} variables",
                    v.0
                )));
            }
        }
        Ok(())
    }

    /// Rejects primed variables in the initial conditions, and system variables in θe
    /// under Slugs semantics.
    fn check_initial(&self, spec: &Spec, semantics: InitSemantics) -> Result<(), CheckError> {
        let vocab = &spec.vocab;
        let n_env = vocab.n_env();
        for (name, fs) in [("ENV_INIT", &self.env_init), ("SYS_INIT", &self.sys_init)] {
            for f in fs {
                for (v, primed) in spec.arena.support(*f) {
                    if primed {
                        return Err(CheckError::Unsupported(format!(
                            "{name} mentions the primed variable {}'",
                            vocab.name(v)
                        )));
                    }
                    if name == "ENV_INIT" && semantics == InitSemantics::Slugs && v.index() >= n_env
                    {
                        return Err(CheckError::Unsupported(format!(
                            "ENV_INIT mentions the system variable {} (Slugs semantics needs θe over inputs)",
                            vocab.name(v)
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// Rejects primed system variables in ρe.
    fn check_env_safety(&self, spec: &Spec) -> Result<(), CheckError> {
        let n_env = spec.vocab.n_env();
        for f in &self.env_safety {
            for (v, primed) in spec.arena.support(*f) {
                if primed && v.index() >= n_env {
                    return Err(CheckError::Unsupported(format!(
                        "ENV_TRANS mentions the primed system variable {}'",
                        spec.vocab.name(v)
                    )));
                }
            }
        }
        Ok(())
    }
}

impl<'a> Prepared<'a> {
    /// Compiles the spec and rejects the shapes the checker does not handle.
    pub fn new(spec: &'a Spec, semantics: InitSemantics) -> Result<Prepared<'a>, CheckError> {
        let vocab = &spec.vocab;
        let n_env = vocab.n_env();
        let words = vocab.words();
        let fs = Formulas::of(spec);
        fs.check_in_vocabulary(spec)?;
        fs.check_initial(spec, semantics)?;
        fs.check_env_safety(spec)?;
        let mut env_mask = vec![0u64; words];
        for i in 0..n_env {
            set_bit(&mut env_mask, i, true);
        }
        let env_vars: Vec<VarId> = vocab.env_vars().collect();
        let sys_vars: Vec<VarId> = vocab.sys_vars().collect();
        Ok(Prepared {
            spec,
            words,
            n_env,
            n_vars: vocab.len(),
            env_mask,
            env_init: compile(spec, &fs.env_init),
            sys_init: compile(spec, &fs.sys_init),
            env_safety: compile(spec, &fs.env_safety),
            sys_safety: compile(spec, &fs.sys_safety),
            assumptions: compile(spec, &fs.assumptions),
            guarantees: compile(spec, &fs.guarantees),
            env_moves: Remembered::new(spec, &fs.env_safety, env_vars),
            sys_replies: Remembered::new(spec, &fs.sys_safety, sys_vars),
            scratch: Vec::new(),
            ws: Workspace::default(),
            trans_ws: Workspace::default(),
        })
    }

    /// Adds an edge to `target` to the node `graph` is building, labelled with the
    /// assumptions (labels `0..na`) and then the guarantees (labels `na..`) that hold
    /// on the transition (cur, next).
    pub fn push_labelled_edge(
        &mut self,
        graph: &mut Graph,
        target: usize,
        cur: &[u64],
        next: &[u64],
    ) {
        let na = self.assumptions.len();
        let e = graph.push_edge(target as u32);
        for (k, prog) in self.assumptions.iter().enumerate() {
            if prog.eval(cur, next, &mut self.scratch) {
                graph.set_label(e, k);
            }
        }
        for (k, prog) in self.guarantees.iter().enumerate() {
            if prog.eval(cur, next, &mut self.scratch) {
                graph.set_label(e, na + k);
            }
        }
    }

    /// The first conjunct of ρe false on the transition (cur, next), if any (each
    /// conjunct evaluated on the full transition).
    pub fn env_violation(&mut self, cur: &[u64], next: &[u64]) -> Option<usize> {
        first_false(&self.env_safety, cur, next, &mut self.scratch)
    }

    /// The first conjunct of ρs false on the transition (cur, next), if any.
    pub fn sys_violation(&mut self, cur: &[u64], next: &[u64]) -> Option<usize> {
        first_false(&self.sys_safety, cur, next, &mut self.scratch)
    }

    /// The vocabulary.
    pub fn vocab(&self) -> &Vocabulary {
        &self.spec.vocab
    }

    /// Renders all variables of a packed state.
    pub fn show(&self, words: &[u64]) -> String {
        render(self.vocab(), words, 0..self.n_vars)
    }

    /// Renders the environment variables of a packed state.
    pub fn show_env(&self, words: &[u64]) -> String {
        render(self.vocab(), words, 0..self.n_env)
    }

    /// Renders the system variables of a packed state.
    pub fn show_sys(&self, words: &[u64]) -> String {
        render(self.vocab(), words, self.n_env..self.n_vars)
    }

    /// The packed state with its system bits cleared.
    pub fn env_part(&self, words: &[u64], out: &mut Vec<u64>) {
        out.clear();
        out.extend(words.iter().zip(&self.env_mask).map(|(w, m)| w & m));
    }
}

/// The reference enumerator with its answers remembered. What one call yields depends
/// only on the current-copy bits its conjuncts read and on the fixed next-copy bits
/// (`base`), so the answers are kept under exactly those bits and replayed for the
/// next call with the same ones (a counter-strategy visits the same position with
/// different memory many times). Bounded: the memory is emptied past 64 MiB.
pub(crate) struct Remembered {
    en: Enumerator,
    /// Current-copy bits the conjuncts read.
    read: Vec<u64>,
    words: usize,
    /// Per key: how many answers, and their words one after the other.
    answers: hashbrown::HashMap<Vec<u64>, (usize, Vec<u64>)>,
    bytes: usize,
}

/// Most bytes [`Remembered`] keeps before starting afresh.
const REMEMBERED_BYTES: usize = 64 << 20;

impl Remembered {
    fn new(spec: &Spec, conjuncts: &[NodeId], order: Vec<VarId>) -> Remembered {
        let words = spec.vocab.words();
        let mut read = vec![0u64; words];
        for f in conjuncts {
            for (v, primed) in spec.arena.support(*f) {
                if !primed {
                    set_bit(&mut read, v.index(), true);
                }
            }
        }
        Remembered {
            en: Enumerator::new(&spec.arena, conjuncts, order, Target::Next, words),
            read,
            words,
            answers: hashbrown::HashMap::new(),
            bytes: 0,
        }
    }

    /// [`Enumerator::for_each`] over the next copy from the current state `fixed` and
    /// the fixed next-copy values `base`, through the remembered answers.
    pub fn for_each(
        &mut self,
        fixed: &[u64],
        base: &[u64],
        ws: &mut Workspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        let mut key: Vec<u64> = fixed.iter().zip(&self.read).map(|(a, m)| a & m).collect();
        key.extend_from_slice(base);
        if !self.answers.contains_key(&key) {
            let (mut n, mut all) = (0usize, Vec::new());
            self.en.for_each(fixed, base, ws, &mut |y| {
                n += 1;
                all.extend_from_slice(y);
                true
            });
            self.bytes += (all.len() + key.len()) * 8;
            if self.bytes > REMEMBERED_BYTES {
                self.answers.clear();
                self.bytes = (all.len() + key.len()) * 8;
            }
            self.answers.insert(key.clone(), (n, all));
        }
        let (n, all) = &self.answers[&key];
        let w = self.words;
        (0..*n).all(|i| f(&all[i * w..(i + 1) * w]))
    }
}

/// Index of the first program that is false on (cur, next), if any.
pub(crate) fn first_false(
    progs: &[Program],
    cur: &[u64],
    next: &[u64],
    scratch: &mut Vec<u8>,
) -> Option<usize> {
    progs.iter().position(|p| !p.eval(cur, next, scratch))
}

/// `name=value` for the variables in `range`, space separated.
pub(crate) fn render(vocab: &Vocabulary, words: &[u64], range: std::ops::Range<usize>) -> String {
    if range.is_empty() {
        return "(no variables)".to_string();
    }
    let mut s = String::new();
    for i in range {
        if !s.is_empty() {
            s.push(' ');
        }
        s.push_str(vocab.name(VarId(i as u32)));
        s.push('=');
        s.push(if get_bit(words, i) { '1' } else { '0' });
    }
    s
}

/// Packs a `0/1` vector into `out` (bits `offset..`); returns the position of the first
/// entry that is neither 0 nor 1.
pub(crate) fn pack(bits: &[u8], out: &mut [u64]) -> Result<(), usize> {
    for (i, b) in bits.iter().enumerate() {
        match b {
            0 => set_bit(out, i, false),
            1 => set_bit(out, i, true),
            _ => return Err(i),
        }
    }
    Ok(())
}

/// Compares a strategy's variable list with the vocabulary.
pub(crate) fn check_variables(vocab: &Vocabulary, names: &[String]) -> Result<(), CheckError> {
    for (i, (id, var)) in vocab.iter().enumerate() {
        match names.get(i) {
            None => {
                return Err(CheckError::VariableMismatch {
                    detail: format!(
                        "the strategy has {} variables, the spec {}; first missing is {}",
                        names.len(),
                        vocab.len(),
                        vocab.name(id)
                    ),
                })
            }
            Some(n) if *n != var.name => {
                return Err(CheckError::VariableMismatch {
                    detail: format!(
                        "variable {i} is '{n}' in the strategy but '{}' in the spec",
                        var.name
                    ),
                })
            }
            Some(_) => {}
        }
    }
    if names.len() > vocab.len() {
        return Err(CheckError::VariableMismatch {
            detail: format!(
                "the strategy has {} variables, the spec {}; first extra is '{}'",
                names.len(),
                vocab.len(),
                names[vocab.len()]
            ),
        });
    }
    Ok(())
}

/// Rejects an initial node index outside the `n` nodes.
pub(crate) fn check_initial_indices(initial: &[u32], n: usize) -> Result<(), CheckError> {
    for &i in initial {
        if i as usize >= n {
            return Err(CheckError::BadInitialIndex {
                index: i as usize,
                nodes: n,
            });
        }
    }
    Ok(())
}

/// A set of fixed-width packed keys, filled, sorted once, then queried; reusable without
/// reallocating.
pub(crate) struct KeySet {
    stride: usize,
    flat: Vec<u64>,
    order: Vec<u32>,
}

impl KeySet {
    /// An empty set of keys `stride` words wide.
    pub fn new(stride: usize) -> KeySet {
        KeySet {
            stride,
            flat: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Empties the set.
    pub fn clear(&mut self) {
        self.flat.clear();
        self.order.clear();
    }

    /// Adds a key (call [`KeySet::finish`] before querying).
    pub fn push(&mut self, key: &[u64]) {
        debug_assert_eq!(key.len(), self.stride);
        self.flat.extend_from_slice(key);
    }

    fn key(&self, i: u32) -> &[u64] {
        let s = i as usize * self.stride;
        &self.flat[s..s + self.stride]
    }

    /// Sorts the keys for lookup.
    pub fn finish(&mut self) {
        let n = self.flat.len() / self.stride;
        let mut order: Vec<u32> = std::mem::take(&mut self.order);
        order.clear();
        order.extend(0..n as u32);
        order.sort_unstable_by(|a, b| self.key(*a).cmp(self.key(*b)));
        self.order = order;
    }

    /// Whether `key` was pushed (after [`KeySet::finish`]).
    pub fn contains(&self, key: &[u64]) -> bool {
        self.order
            .binary_search_by(|i| self.key(*i).cmp(key))
            .is_ok()
    }
}

/// Which nodes are reachable from `initial` along `succ` (iterative, no recursion).
pub(crate) fn reachable<'a>(
    n: usize,
    initial: &[u32],
    succ: impl Fn(usize) -> &'a [u32],
) -> Vec<bool> {
    let mut reached = vec![false; n];
    let mut queue: Vec<u32> = Vec::new();
    for &i in initial {
        if !reached[i as usize] {
            reached[i as usize] = true;
            queue.push(i);
        }
    }
    while let Some(u) = queue.pop() {
        for &t in succ(u as usize) {
            if !reached[t as usize] {
                reached[t as usize] = true;
                queue.push(t);
            }
        }
    }
    reached
}
