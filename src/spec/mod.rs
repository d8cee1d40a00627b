//! The GR(1) specification ([`Spec`]) and its file formats: Slugs' infix
//! `.structuredslugs` (with integer variables) and prefix `.slugsin`, read with errors
//! that name file, line and column, and written so that Slugs accepts them.
//!
//! Integer variables are encoded to bits exactly as Slugs' `compiler.py` does: bit `i`
//! of `x: min...max` is the boolean `x@i` (bit 0 named `x@0.min.max`), holding
//! `value - min` least significant bit first, with the range constraints the compiler
//! adds (to `*_INIT` for the current copy and `*_TRANS` for the next copy).

mod common;
mod error;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod random;
pub mod readable;
pub mod slugsin;
pub mod structured;
pub mod write;

pub use error::{SpecError, SpecErrorKind};

use crate::logic::{FormulaArena, NodeId, Player, VarId, Vocabulary};
use std::path::Path;

/// The largest spec file [`Spec::read_file`] reads: far above any real spec (the
/// largest conformance file has 1.4 MB), low enough that reading cannot exhaust memory.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// The most formula nodes a spec may need. Reading stops with
/// [`SpecErrorKind::TooManyNodes`] beyond it: far above real specs (the largest
/// conformance file needs well under a million), low enough that no file can make the
/// reader exhaust memory (each node costs about a hundred bytes; a few megabytes of
/// integer comparisons with different constants would otherwise need gigabytes).
pub const MAX_FORMULA_NODES: usize = 10_000_000;

/// The most tokens one formula line may have (about 20 to 40 MB of text): the tokens of
/// a line are held in memory while it is parsed, at tens of bytes each.
pub const MAX_LINE_TOKENS: usize = 10_000_000;

/// A position in a source file, 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Pos {
    /// Line number, from 1.
    pub line: u32,
    /// Column (in characters), from 1.
    pub col: u32,
}

/// Where a spec line came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Written in the source file at this position.
    Source(Pos),
    /// Added for the range of integer variable `ints[index]` (Slugs' compiler adds these;
    /// the `.structuredslugs` writer leaves them out since the declaration implies them).
    RangeLimit(usize),
    /// Made by a program (e.g. the skill encoder), no position.
    Generated,
}

/// One conjunct of a section: a formula and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// The formula, in the spec's arena.
    pub formula: NodeId,
    /// Its origin.
    pub origin: Origin,
}

/// An integer variable `name: min...max`, encoded as `bits` (least significant first).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IntVar {
    /// The declared name.
    pub name: String,
    /// Who controls it.
    pub player: Player,
    /// Smallest value.
    pub min: i64,
    /// Largest value.
    pub max: i64,
    /// Its boolean bits, least significant first (value - min in binary).
    pub bits: Vec<VarId>,
}

/// The sections of a spec file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    /// `[INPUT]`
    Input,
    /// `[OUTPUT]`
    Output,
    /// `[ENV_INIT]`
    EnvInit,
    /// `[SYS_INIT]`
    SysInit,
    /// `[ENV_TRANS]`
    EnvTrans,
    /// `[SYS_TRANS]`
    SysTrans,
    /// `[ENV_TRANS_HARD]` (repair fork: safety that repair must not weaken)
    EnvTransHard,
    /// `[SYS_TRANS_HARD]`
    SysTransHard,
    /// `[ENV_LIVENESS]`
    EnvLiveness,
    /// `[SYS_LIVENESS]`
    SysLiveness,
}

impl Section {
    /// The formula sections, in the order they are written.
    pub const FORMULAS: [Section; 8] = [
        Section::EnvInit,
        Section::SysInit,
        Section::EnvTrans,
        Section::EnvTransHard,
        Section::SysTrans,
        Section::SysTransHard,
        Section::EnvLiveness,
        Section::SysLiveness,
    ];

    /// The header as written in files, e.g. `[ENV_TRANS]`.
    pub fn header(self) -> &'static str {
        match self {
            Section::Input => "[INPUT]",
            Section::Output => "[OUTPUT]",
            Section::EnvInit => "[ENV_INIT]",
            Section::SysInit => "[SYS_INIT]",
            Section::EnvTrans => "[ENV_TRANS]",
            Section::SysTrans => "[SYS_TRANS]",
            Section::EnvTransHard => "[ENV_TRANS_HARD]",
            Section::SysTransHard => "[SYS_TRANS_HARD]",
            Section::EnvLiveness => "[ENV_LIVENESS]",
            Section::SysLiveness => "[SYS_LIVENESS]",
        }
    }

    /// Parses a header such as `[SYS_LIVENESS]`.
    pub fn from_header(h: &str) -> Option<Section> {
        [
            Section::Input,
            Section::Output,
            Section::EnvInit,
            Section::SysInit,
            Section::EnvTrans,
            Section::SysTrans,
            Section::EnvTransHard,
            Section::SysTransHard,
            Section::EnvLiveness,
            Section::SysLiveness,
        ]
        .into_iter()
        .find(|s| s.header() == h)
    }

    /// Whether primed variables may appear in this section.
    pub fn allows_primes(self) -> bool {
        !matches!(
            self,
            Section::EnvInit | Section::SysInit | Section::Input | Section::Output
        )
    }
}

/// A section of the repair fork that Slugs does not know (`[CHANGE_CONS]`,
/// `[NOT_ALLOWED_REPAIR]`): read and written back in `.structuredslugs`, left out of
/// `.slugsin` output. Its formulas may use any variable, primed or not.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExtraSection {
    /// The header as written, e.g. `[CHANGE_CONS]`.
    pub header: String,
    /// Its formulas.
    pub lines: Vec<Line>,
}

/// A GR(1) specification: variables, initial conditions, safety (soft and hard) and
/// liveness for both players. Formulas live in `arena`.
#[derive(Clone, Debug, Default)]
pub struct Spec {
    /// The boolean variables (integer variables appear as their bits).
    pub vocab: Vocabulary,
    /// Where every formula of this spec is stored.
    pub arena: FormulaArena,
    /// Declared integer variables, in declaration order.
    pub ints: Vec<IntVar>,
    /// θe: environment initial condition (over current variables).
    pub env_init: Vec<Line>,
    /// θs: system initial condition.
    pub sys_init: Vec<Line>,
    /// ρe, the part repair may change.
    pub env_trans: Vec<Line>,
    /// ρe, the hard part (`[ENV_TRANS_HARD]`).
    pub env_trans_hard: Vec<Line>,
    /// ρs, the part repair may change.
    pub sys_trans: Vec<Line>,
    /// ρs, the hard part (`[SYS_TRANS_HARD]`).
    pub sys_trans_hard: Vec<Line>,
    /// Assumptions Je_i (transition formulas, as in Slugs).
    pub env_liveness: Vec<Line>,
    /// Guarantees Js_j.
    pub sys_liveness: Vec<Line>,
    /// Sections of the repair fork that Slugs does not know, in file order.
    pub extra: Vec<ExtraSection>,
}

impl Spec {
    /// The lines of one formula section.
    pub fn section(&self, s: Section) -> &[Line] {
        match s {
            Section::EnvInit => &self.env_init,
            Section::SysInit => &self.sys_init,
            Section::EnvTrans => &self.env_trans,
            Section::EnvTransHard => &self.env_trans_hard,
            Section::SysTrans => &self.sys_trans,
            Section::SysTransHard => &self.sys_trans_hard,
            Section::EnvLiveness => &self.env_liveness,
            Section::SysLiveness => &self.sys_liveness,
            Section::Input | Section::Output => &[],
        }
    }

    /// Mutable access to the lines of one formula section.
    ///
    /// # Panics
    /// On `Input`/`Output`, which hold declarations, not formulas (a programming error).
    pub fn section_mut(&mut self, s: Section) -> &mut Vec<Line> {
        match s {
            Section::EnvInit => &mut self.env_init,
            Section::SysInit => &mut self.sys_init,
            Section::EnvTrans => &mut self.env_trans,
            Section::EnvTransHard => &mut self.env_trans_hard,
            Section::SysTrans => &mut self.sys_trans,
            Section::SysTransHard => &mut self.sys_trans_hard,
            Section::EnvLiveness => &mut self.env_liveness,
            Section::SysLiveness => &mut self.sys_liveness,
            Section::Input | Section::Output => {
                panic!("declaration sections hold no formulas")
            }
        }
    }

    /// The formulas of a section.
    pub fn formulas(&self, s: Section) -> Vec<NodeId> {
        self.section(s).iter().map(|l| l.formula).collect()
    }

    /// ρe as solved: soft and hard parts together.
    pub fn env_safety(&self) -> Vec<NodeId> {
        let mut v = self.formulas(Section::EnvTrans);
        v.extend(self.formulas(Section::EnvTransHard));
        v
    }

    /// ρs as solved: soft and hard parts together.
    pub fn sys_safety(&self) -> Vec<NodeId> {
        let mut v = self.formulas(Section::SysTrans);
        v.extend(self.formulas(Section::SysTransHard));
        v
    }

    /// The assumptions as solved: an empty section means one assumption `true`, as in Slugs.
    pub fn assumptions(&self) -> Vec<NodeId> {
        let v = self.formulas(Section::EnvLiveness);
        if v.is_empty() {
            vec![crate::logic::formula::TRUE]
        } else {
            v
        }
    }

    /// The guarantees as solved: an empty section means one guarantee `true`, as in Slugs.
    pub fn guarantees(&self) -> Vec<NodeId> {
        let v = self.formulas(Section::SysLiveness);
        if v.is_empty() {
            vec![crate::logic::formula::TRUE]
        } else {
            v
        }
    }

    /// Writes this spec as `.structuredslugs` (see [`write::to_structuredslugs`]).
    pub fn write_structured(&self) -> String {
        write::to_structuredslugs(self)
    }

    /// Writes this spec as `.slugsin` (see [`write::to_slugsin`]).
    pub fn write_slugsin(&self) -> String {
        write::to_slugsin(self)
    }

    /// The spec as Slugs sees it once written to `.slugsin`: `_HARD` lines appended to the
    /// soft `*_TRANS` sections, extra sections and integer declarations dropped (the bits
    /// stay as plain booleans). `slugsin::parse(&write::to_slugsin(s))` is
    /// [`spec_equal`] to `s.to_plain()`.
    pub fn to_plain(&self) -> Spec {
        let mut s = self.clone();
        let eh = std::mem::take(&mut s.env_trans_hard);
        s.env_trans.extend(eh);
        let sh = std::mem::take(&mut s.sys_trans_hard);
        s.sys_trans.extend(sh);
        s.extra.clear();
        s.ints.clear();
        s
    }

    /// Reads a spec file, choosing the format by extension (`.slugsin` is prefix, anything
    /// else structured). Files over [`MAX_FILE_BYTES`] are refused (reading stops there,
    /// so even an endless device such as `/dev/zero` cannot exhaust memory).
    pub fn read_file(path: &Path) -> Result<Spec, SpecError> {
        use std::io::Read;
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| SpecError::io(path, &e))?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(SpecError {
                file: path.display().to_string(),
                pos: None,
                kind: SpecErrorKind::TooLarge(MAX_FILE_BYTES),
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| SpecError::not_utf8(path, &e))?;
        let name = path.display().to_string();
        if path.extension().and_then(|e| e.to_str()) == Some("slugsin") {
            slugsin::parse(&text, &name)
        } else {
            structured::parse(&text, &name)
        }
    }
}

/// Copies `root` of `from` into `to` in a normal form that the prefix format can express
/// exactly: nested `And`/`Or` flattened, `a -> b` as `!a | b`, `a <-> b` as `!(a ^ b)`.
fn normalise(
    to: &mut FormulaArena,
    from: &FormulaArena,
    root: NodeId,
    map_var: &dyn Fn(VarId) -> Option<VarId>,
) -> Option<NodeId> {
    use crate::logic::Node;
    let mut map: hashbrown::HashMap<NodeId, NodeId> = hashbrown::HashMap::new();
    for n in from.reachable(root) {
        let m = |c: &NodeId| map[c];
        let flat = |to: &FormulaArena, kids: Vec<NodeId>, and: bool| -> Vec<NodeId> {
            let mut out = Vec::with_capacity(kids.len());
            for k in kids {
                match to.node(k) {
                    Node::And(cs) if and => out.extend(cs.iter().copied()),
                    Node::Or(cs) if !and => out.extend(cs.iter().copied()),
                    _ => out.push(k),
                }
            }
            out
        };
        let new = match from.node(n) {
            Node::Const(b) => to.constant(*b),
            Node::Var { var, primed } => {
                let v = map_var(*var)?;
                to.var(v, *primed)
            }
            Node::Not(a) => to.not(m(a)),
            Node::And(cs) => {
                let k = flat(to, cs.iter().map(m).collect(), true);
                to.and(k)
            }
            Node::Or(cs) => {
                let k = flat(to, cs.iter().map(m).collect(), false);
                to.or(k)
            }
            Node::Xor(a, b) => to.xor(m(a), m(b)),
            Node::Iff(a, b) => {
                let x = to.xor(m(a), m(b));
                to.not(x)
            }
            Node::Implies(a, b) => {
                let na = to.not(m(a));
                let k = flat(to, vec![na, m(b)], false);
                to.or(k)
            }
        };
        map.insert(n, new);
    }
    Some(map[&root])
}

/// Whether two specs are the same up to what the file formats cannot keep apart: same
/// variables (names, players, order), same integer declarations, and in every section
/// (and extra section) the same formulas in the same order, compared structurally across
/// the two arenas after flattening nested `&`/`|` and rewriting `->`/`<->` (see
/// `normalise`). Origins and positions are ignored.
pub fn spec_equal(a: &Spec, b: &Spec) -> bool {
    let va: Vec<_> = a.vocab.iter().map(|(_, v)| v).collect();
    let vb: Vec<_> = b.vocab.iter().map(|(_, v)| v).collect();
    if va != vb || a.vocab.n_env() != b.vocab.n_env() || a.ints != b.ints {
        return false;
    }
    let mut arena = FormulaArena::new();
    let same = |arena: &mut FormulaArena, x: &[Line], y: &[Line]| -> bool {
        x.len() == y.len()
            && x.iter().zip(y).all(|(p, q)| {
                let id = |v: VarId| Some(v);
                normalise(arena, &a.arena, p.formula, &id)
                    == normalise(arena, &b.arena, q.formula, &id)
            })
    };
    for s in Section::FORMULAS {
        if !same(&mut arena, a.section(s), b.section(s)) {
            return false;
        }
    }
    a.extra.len() == b.extra.len()
        && a.extra
            .iter()
            .zip(&b.extra)
            .all(|(x, y)| x.header == y.header && same(&mut arena, &x.lines, &y.lines))
}

#[cfg(test)]
mod tests;
