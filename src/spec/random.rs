//! Random well-formed GR(1) specs, for differential testing of the solvers.
//!
//! A [`RandomSpec`] is a small syntax tree of a `.structuredslugs` file (declarations
//! and formula lines), so it can be printed, parsed into a [`Spec`] by the ordinary
//! reader (integer variables are then bit-encoded exactly as for files), and shrunk
//! line by line and subformula by subformula ([`RandomSpec::shrink`]). [`generate`]
//! makes one from a seed and a [`GenConfig`]; [`strategy`] is the same as a proptest
//! `Strategy`. The generator covers boolean and integer variables, sums and
//! comparisons, next-state references where the section allows them (never y' in
//! environment safety), soft and `_HARD` safety, empty sections, and on purpose now
//! and then unsatisfiable or vacuous initial conditions and environment or system
//! deadlocks.

use super::{Section, Spec, SpecError};
use proptest::strategy::{BoxedStrategy, Strategy};
use std::fmt;

/// Deepest formula nesting [`generate`] builds, whatever [`GenConfig::max_depth`] asks:
/// every walk over an [`Expr`] (printing, shrinking, dropping) recurses once per level,
/// and the reader refuses formulas nested deeper than 2000.
pub const MAX_DEPTH: usize = 64;
/// Most lines per formula section [`generate`] builds, whatever
/// [`GenConfig::max_lines`] asks.
pub const MAX_LINES: usize = 1000;
/// Most formula nodes of one generated line.
pub const MAX_LINE_NODES: usize = 1024;
/// Most formula nodes of one generated spec: the lines share this budget evenly, so
/// that generating, printing, reading and shrinking a spec stays within milliseconds
/// (a random tree of growing depth grows exponentially otherwise).
pub const MAX_SPEC_NODES: usize = 100_000;

/// Sizes of generated specs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GenConfig {
    /// Most boolean state bits in total (booleans plus the bits of integers).
    pub max_bits: usize,
    /// Most lines per formula section (at most [`MAX_LINES`] is used).
    pub max_lines: usize,
    /// Deepest formula nesting (at most [`MAX_DEPTH`] is used).
    pub max_depth: usize,
    /// Largest upper bound of an integer variable's range.
    pub max_int: i64,
}

impl Default for GenConfig {
    fn default() -> Self {
        GenConfig {
            max_bits: 6,
            max_lines: 3,
            max_depth: 3,
            max_int: 3,
        }
    }
}

/// A declared variable: boolean (`range == None`) or integer `min...max`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decl {
    /// Its name.
    pub name: String,
    /// The integer range, if it is an integer.
    pub range: Option<(i64, i64)>,
}

/// One summand of a comparison.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Term {
    /// An integer variable, current or next.
    Int(String, bool),
    /// A numeral.
    Num(i64),
}

/// A formula.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Expr {
    /// `TRUE` / `FALSE`.
    Const(bool),
    /// A boolean variable, current or next.
    Bool(String, bool),
    /// `lhs op rhs` between sums.
    Cmp(Vec<Term>, &'static str, Vec<Term>),
    /// `!a`.
    Not(Box<Expr>),
    /// `(a op b)` with op one of `& | -> <-> ^`.
    Bin(&'static str, Box<Expr>, Box<Expr>),
}

/// A generated spec: declarations and the lines of each formula section.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RandomSpec {
    /// `[INPUT]`.
    pub inputs: Vec<Decl>,
    /// `[OUTPUT]`.
    pub outputs: Vec<Decl>,
    /// Lines of each of [`Section::FORMULAS`], in that order.
    pub lines: Vec<Vec<Expr>>,
}

fn sum(f: &mut fmt::Formatter<'_>, ts: &[Term]) -> fmt::Result {
    for (k, t) in ts.iter().enumerate() {
        if k > 0 {
            write!(f, "+")?;
        }
        match t {
            Term::Int(n, p) => write!(f, "{n}{}", if *p { "'" } else { "" })?,
            Term::Num(v) => write!(f, "{v}")?,
        }
    }
    Ok(())
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Const(true) => write!(f, "TRUE"),
            Expr::Const(false) => write!(f, "FALSE"),
            Expr::Bool(n, p) => write!(f, "{n}{}", if *p { "'" } else { "" }),
            Expr::Cmp(l, op, r) => {
                write!(f, "(")?;
                sum(f, l)?;
                write!(f, " {op} ")?;
                sum(f, r)?;
                write!(f, ")")
            }
            Expr::Not(a) => write!(f, "!{a}"),
            Expr::Bin(op, a, b) => write!(f, "({a} {op} {b})"),
        }
    }
}

/// SplitMix64: a tiny, good-enough generator, so a seed alone fixes the spec.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (`n > 0`; 0 when `n == 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 1.0 < p
    }
}

/// Bits an integer `min...max` takes (as Slugs' compiler encodes it).
fn bits(min: i64, max: i64) -> usize {
    let span = (max - min) as u64;
    (64 - span.leading_zeros()) as usize
}

/// Which variables a section may read.
#[derive(Clone, Copy)]
struct Scope {
    /// Current system variables (current environment ones are always visible).
    cur_sys: bool,
    next_env: bool,
    next_sys: bool,
}

struct Gen<'a> {
    rng: Rng,
    cfg: &'a GenConfig,
    inputs: &'a [Decl],
    outputs: &'a [Decl],
    /// Formula nodes the line being generated may still take; at zero every further
    /// subformula is an atom. Never reached by small configurations, so the budget does
    /// not change their specs (it draws no random numbers).
    left: usize,
}

impl<'a> Gen<'a> {
    /// The variables visible in `scope`: (decl, primed).
    fn vars(&self, scope: Scope, ints: bool) -> Vec<(&'a Decl, bool)> {
        let mut v = Vec::new();
        let want = |d: &&Decl| d.range.is_some() == ints;
        let (inputs, outputs): (&'a [Decl], &'a [Decl]) = (self.inputs, self.outputs);
        for d in inputs.iter().filter(want) {
            v.push((d, false));
            if scope.next_env {
                v.push((d, true));
            }
        }
        for d in outputs.iter().filter(want) {
            if scope.cur_sys {
                v.push((d, false));
            }
            if scope.next_sys {
                v.push((d, true));
            }
        }
        v
    }

    fn term(&mut self, scope: Scope) -> Term {
        let ints = self.vars(scope, true);
        if ints.is_empty() || self.rng.chance(0.25) {
            Term::Num(self.rng.below(self.cfg.max_int as usize + 2) as i64)
        } else {
            let (d, p) = ints[self.rng.below(ints.len())];
            Term::Int(d.name.clone(), p)
        }
    }

    fn atom(&mut self, scope: Scope) -> Expr {
        let bools = self.vars(scope, false);
        let has_ints = !self.vars(scope, true).is_empty();
        if has_ints && (bools.is_empty() || self.rng.chance(0.4)) {
            let nl = 1 + self.rng.below(2);
            let nr = 1 + self.rng.below(2);
            let l = (0..nl).map(|_| self.term(scope)).collect();
            let r = (0..nr).map(|_| self.term(scope)).collect();
            let op = ["=", "!=", "<", "<=", ">", ">="][self.rng.below(6)];
            return Expr::Cmp(l, op, r);
        }
        if bools.is_empty() || self.rng.chance(0.05) {
            return Expr::Const(self.rng.chance(0.5));
        }
        let (d, p) = bools[self.rng.below(bools.len())];
        Expr::Bool(d.name.clone(), p)
    }

    fn expr(&mut self, scope: Scope, depth: usize) -> Expr {
        self.left = self.left.saturating_sub(1);
        if depth == 0 || self.left == 0 || self.rng.chance(0.3) {
            let a = self.atom(scope);
            return if self.rng.chance(0.3) {
                Expr::Not(Box::new(a))
            } else {
                a
            };
        }
        if self.rng.chance(0.15) {
            return Expr::Not(Box::new(self.expr(scope, depth - 1)));
        }
        let op = ["&", "|", "->", "<->", "^", "&", "|"][self.rng.below(7)];
        let a = self.expr(scope, depth - 1);
        let b = self.expr(scope, depth - 1);
        Expr::Bin(op, Box::new(a), Box::new(b))
    }
}

/// Makes a random spec from `seed`.
pub fn generate(seed: u64, cfg: &GenConfig) -> RandomSpec {
    let mut rng = Rng::new(seed);
    let mut budget = cfg.max_bits.max(1);
    let mut decls: [Vec<Decl>; 2] = [Vec::new(), Vec::new()];
    let wanted = 1 + rng.below(budget);
    let mut k = 0;
    while budget > 0 && k < wanted {
        let side = rng.below(2);
        let prefix = if side == 0 { "e" } else { "s" };
        if rng.chance(0.3) && cfg.max_int >= 1 {
            let min = rng.below(2) as i64;
            let max = min + rng.below(cfg.max_int as usize + 1) as i64;
            let b = bits(min, max);
            if b > budget {
                continue;
            }
            budget -= b;
            decls[side].push(Decl {
                name: format!("{prefix}n{k}"),
                range: Some((min, max)),
            });
        } else {
            budget -= 1;
            decls[side].push(Decl {
                name: format!("{prefix}{k}"),
                range: None,
            });
        }
        k += 1;
    }
    let [inputs, outputs] = decls;
    let cfg = &GenConfig {
        max_depth: cfg.max_depth.min(MAX_DEPTH),
        max_lines: cfg.max_lines.min(MAX_LINES),
        ..*cfg
    };
    let line_nodes =
        (MAX_SPEC_NODES / (Section::FORMULAS.len() * cfg.max_lines.max(1))).min(MAX_LINE_NODES);
    let mut g = Gen {
        rng,
        cfg,
        inputs: &inputs,
        outputs: &outputs,
        left: 0,
    };
    let mut lines = Vec::new();
    for s in Section::FORMULAS {
        let scope = match s {
            // The reader (as Slugs' compiler) rejects output variables in ENV_INIT.
            Section::EnvInit => Scope {
                cur_sys: false,
                next_env: false,
                next_sys: false,
            },
            Section::SysInit => Scope {
                cur_sys: true,
                next_env: false,
                next_sys: false,
            },
            Section::EnvTrans | Section::EnvTransHard => Scope {
                cur_sys: true,
                next_env: true,
                next_sys: false,
            },
            _ => Scope {
                cur_sys: true,
                next_env: true,
                next_sys: true,
            },
        };
        let hard = matches!(s, Section::EnvTransHard | Section::SysTransHard);
        let n = if hard && g.rng.chance(0.6) {
            0
        } else {
            g.rng.below(g.cfg.max_lines + 1)
        };
        let mut sec: Vec<Expr> = (0..n)
            .map(|_| {
                g.left = line_nodes;
                g.expr(scope, g.cfg.max_depth)
            })
            .collect();
        // Now and then the corner cases on purpose: unsatisfiable initial conditions,
        // and deadlocks (an impossible move).
        if matches!(s, Section::EnvInit | Section::SysInit) && g.rng.chance(0.05) {
            sec.push(Expr::Const(false));
        }
        if matches!(s, Section::EnvTrans | Section::SysTrans) && g.rng.chance(0.05) {
            let a = g.atom(scope);
            let na = Expr::Not(Box::new(a.clone()));
            sec.push(Expr::Bin("&", Box::new(a), Box::new(na)));
        }
        lines.push(sec);
    }
    RandomSpec {
        inputs,
        outputs,
        lines,
    }
}

/// [`generate`] as a proptest strategy (shrinking is by seed only; use
/// [`RandomSpec::shrink`] for structural shrinking).
pub fn strategy(cfg: GenConfig) -> BoxedStrategy<RandomSpec> {
    proptest::num::u64::ANY
        .prop_map(move |seed| generate(seed, &cfg))
        .boxed()
}

fn decl_line(d: &Decl) -> String {
    match d.range {
        None => d.name.clone(),
        Some((a, b)) => format!("{}: {a}...{b}", d.name),
    }
}

impl Expr {
    /// Every variable name this formula reads.
    fn names<'a>(&'a self, out: &mut Vec<&'a str>) {
        match self {
            Expr::Const(_) => {}
            Expr::Bool(n, _) => out.push(n),
            Expr::Cmp(l, _, r) => {
                for t in l.iter().chain(r) {
                    if let Term::Int(n, _) = t {
                        out.push(n);
                    }
                }
            }
            Expr::Not(a) => a.names(out),
            Expr::Bin(_, a, b) => {
                a.names(out);
                b.names(out);
            }
        }
    }

    /// Smaller formulas to try in place of this one: constants, and each child.
    fn smaller(&self) -> Vec<Expr> {
        let mut v = Vec::new();
        if !matches!(self, Expr::Const(_)) {
            v.push(Expr::Const(true));
            v.push(Expr::Const(false));
        }
        match self {
            Expr::Not(a) => {
                v.push((**a).clone());
                for s in a.smaller() {
                    v.push(Expr::Not(Box::new(s)));
                }
            }
            Expr::Bin(op, a, b) => {
                v.push((**a).clone());
                v.push((**b).clone());
                for s in a.smaller() {
                    v.push(Expr::Bin(op, Box::new(s), b.clone()));
                }
                for s in b.smaller() {
                    v.push(Expr::Bin(op, a.clone(), Box::new(s)));
                }
            }
            Expr::Cmp(l, op, r) if l.len() > 1 || r.len() > 1 => {
                if l.len() > 1 {
                    v.push(Expr::Cmp(l[..1].to_vec(), op, r.clone()));
                }
                if r.len() > 1 {
                    v.push(Expr::Cmp(l.clone(), op, r[..1].to_vec()));
                }
            }
            _ => {}
        }
        v
    }
}

impl RandomSpec {
    /// The spec as `.structuredslugs` text.
    pub fn to_structured(&self) -> String {
        let mut s = String::new();
        s.push_str("[INPUT]\n");
        for d in &self.inputs {
            s.push_str(&decl_line(d));
            s.push('\n');
        }
        s.push_str("\n[OUTPUT]\n");
        for d in &self.outputs {
            s.push_str(&decl_line(d));
            s.push('\n');
        }
        for (sec, lines) in Section::FORMULAS.iter().zip(&self.lines) {
            if lines.is_empty() {
                continue;
            }
            s.push('\n');
            s.push_str(sec.header());
            s.push('\n');
            for l in lines {
                s.push_str(&l.to_string());
                s.push('\n');
            }
        }
        s
    }

    /// Parses [`RandomSpec::to_structured`] with the ordinary reader.
    pub fn to_spec(&self) -> Result<Spec, SpecError> {
        super::structured::parse(&self.to_structured(), "<random>")
    }

    /// Specs one step simpler (a line removed, a subformula replaced by a constant or
    /// a child, an unused variable dropped), simplest changes first.
    pub fn shrink(&self) -> Vec<RandomSpec> {
        self.simpler().collect()
    }

    /// [`RandomSpec::shrink`] one candidate at a time: a spec of many lines has as many
    /// candidates, each a whole copy, so they are made only when asked for.
    pub fn simpler(&self) -> impl Iterator<Item = RandomSpec> + '_ {
        let removed = self.lines.iter().enumerate().flat_map(move |(k, sec)| {
            (0..sec.len()).map(move |i| {
                let mut c = self.clone();
                c.lines[k].remove(i);
                c
            })
        });
        let mut used: Vec<&str> = Vec::new();
        for l in self.lines.iter().flatten() {
            l.names(&mut used);
        }
        let unused = |d: &&Decl| !used.contains(&d.name.as_str());
        let dropped: Vec<(usize, usize)> = [&self.inputs, &self.outputs]
            .iter()
            .enumerate()
            .flat_map(|(side, decls)| {
                decls
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| unused(d))
                    .map(move |(i, _)| (side, i))
            })
            .collect();
        let dropped = dropped.into_iter().map(move |(side, i)| {
            let mut c = self.clone();
            if side == 0 {
                c.inputs.remove(i);
            } else {
                c.outputs.remove(i);
            }
            c
        });
        let replaced = self.lines.iter().enumerate().flat_map(move |(k, sec)| {
            sec.iter().enumerate().flat_map(move |(i, l)| {
                l.smaller().into_iter().map(move |s| {
                    let mut c = self.clone();
                    c.lines[k][i] = s;
                    c
                })
            })
        });
        removed.chain(dropped).chain(replaced)
    }

    /// Shrinks greedily while `still_fails` holds: takes the first simpler spec that
    /// still fails, until none does (at most `max_steps` steps) or `stop` says so
    /// (looked at before each candidate; the smallest failing spec so far is returned).
    pub fn minimise(
        &self,
        max_steps: usize,
        still_fails: &mut dyn FnMut(&RandomSpec) -> bool,
        stop: &dyn Fn() -> bool,
    ) -> RandomSpec {
        let mut cur = self.clone();
        for _ in 0..max_steps {
            let next = cur
                .simpler()
                .take_while(|_| !stop())
                .find(|c| still_fails(c));
            match next {
                Some(c) => cur = c,
                None => break,
            }
        }
        cur
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_specs_parse_and_respect_the_bit_budget() {
        let cfg = GenConfig::default();
        for seed in 0..500 {
            let r = generate(seed, &cfg);
            let s = r
                .to_spec()
                .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{}", r.to_structured()));
            assert!(s.vocab.len() <= cfg.max_bits, "seed {seed}");
            for c in r.shrink().iter().take(20) {
                c.to_spec()
                    .unwrap_or_else(|e| panic!("seed {seed} shrunk: {e}\n{}", c.to_structured()));
            }
        }
    }

    #[test]
    fn minimise_keeps_only_what_the_failure_needs() {
        let cfg = GenConfig {
            max_lines: 3,
            ..GenConfig::default()
        };
        let sys_trans = Section::FORMULAS
            .iter()
            .position(|s| *s == Section::SysTrans)
            .expect("a formula section");
        let r = (0..100)
            .map(|seed| generate(seed, &cfg))
            .find(|r| r.lines[sys_trans].len() >= 2 && !r.lines[0].is_empty())
            .expect("some spec has two SYS_TRANS lines");
        // "Fails" while SYS_TRANS is not empty: shrinks to one constant line.
        let small = r.minimise(1000, &mut |c| !c.lines[sys_trans].is_empty(), &|| false);
        let total: usize = small.lines.iter().map(Vec::len).sum();
        assert_eq!(total, 1);
        assert!(matches!(small.lines[sys_trans][0], Expr::Const(_)));
        assert!(small.inputs.is_empty() && small.outputs.is_empty());
    }

    #[test]
    fn same_seed_same_spec() {
        let cfg = GenConfig::default();
        assert_eq!(generate(7, &cfg), generate(7, &cfg));
        assert_ne!(generate(7, &cfg), generate(8, &cfg));
    }
}
