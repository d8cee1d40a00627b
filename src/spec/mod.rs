//! The GR(1) specification ([`Spec`]) and its file formats: Slugs' infix
//! `.structuredslugs` (with integer variables) and prefix `.slugsin`, read with errors
//! that name file, line and column, and written so that Slugs accepts them.
//!
//! Integer variables are encoded to bits exactly as Slugs' `compiler.py` does: bit `i`
//! of `x: min...max` is the boolean `x@i` (bit 0 named `x@0.min.max`), holding
//! `value - min` least significant bit first, with the range constraints the compiler
//! adds (to `*_INIT` for the current copy and `*_TRANS` for the next copy).

mod error;
pub mod slugsin;
pub mod structured;
pub mod write;

pub use error::{SpecError, SpecErrorKind};

use crate::logic::{FormulaArena, NodeId, Player, VarId, Vocabulary};
use std::path::Path;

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

    /// Reads a spec file, choosing the format by extension (`.slugsin` is prefix, anything
    /// else structured).
    pub fn read_file(path: &Path) -> Result<Spec, SpecError> {
        let bytes = std::fs::read(path).map_err(|e| SpecError::io(path, &e))?;
        let text = String::from_utf8(bytes).map_err(|e| SpecError::not_utf8(path, &e))?;
        let name = path.display().to_string();
        if path.extension().and_then(|e| e.to_str()) == Some("slugsin") {
            slugsin::parse(&text, &name)
        } else {
            structured::parse(&text, &name)
        }
    }
}
