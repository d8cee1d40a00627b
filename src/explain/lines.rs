//! The lines an unrealizable core is chosen from, and the spec with only some of them.
//!
//! Only system lines can belong to a core: removing an environment line (an initial
//! condition, a safety assumption or a liveness assumption) gives the environment more
//! freedom, so a spec that is unrealizable stays unrealizable without it. Every system
//! line removed gives the system more freedom (more initial outputs, more replies,
//! fewer goals), so realizability is monotone in the set of lines kept: the property
//! QuickXplain and deletion-based minimisation need.

use crate::spec::{Line, Origin, Pos, Section, Spec};

/// The system sections, in the order candidates are listed (goals first: the line a
/// reader looks for is usually the goal that cannot be reached).
const SYSTEM_SECTIONS: [Section; 4] = [
    Section::SysLiveness,
    Section::SysTrans,
    Section::SysTransHard,
    Section::SysInit,
];

/// One line that may belong to a core: where it sits in the spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Candidate {
    /// Its section.
    pub section: Section,
    /// Its index within the section's lines.
    pub index: usize,
    /// Where it was written, if it comes from a file.
    pub pos: Option<Pos>,
}

/// What kind of requirement a candidate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A `[SYS_INIT]` line.
    Init,
    /// A `[SYS_TRANS]` or `[SYS_TRANS_HARD]` line.
    Safety,
    /// A `[SYS_LIVENESS]` line (a goal).
    Goal,
}

impl Candidate {
    /// The kind of requirement.
    pub fn kind(&self) -> Kind {
        match self.section {
            Section::SysInit => Kind::Init,
            Section::SysLiveness => Kind::Goal,
            _ => Kind::Safety,
        }
    }

    /// The line in `spec`.
    pub fn line<'a>(&self, spec: &'a Spec) -> &'a Line {
        &spec.section(self.section)[self.index]
    }
}

/// The candidates of `spec`: its system lines written in a file (with
/// `include_generated`, also the system lines a program generated, e.g. the skill
/// encoding's preconditions). The range limits of integer variables are never
/// candidates: they are part of the variables' declarations.
pub fn candidates(spec: &Spec, include_generated: bool) -> Vec<Candidate> {
    let mut out = Vec::new();
    for section in SYSTEM_SECTIONS {
        for (index, line) in spec.section(section).iter().enumerate() {
            let pos = match line.origin {
                Origin::Source(p) => Some(p),
                Origin::Generated if include_generated => None,
                _ => continue,
            };
            out.push(Candidate {
                section,
                index,
                pos,
            });
        }
    }
    out
}

/// `spec` without the candidates that `keep` does not hold (`keep[i]` for
/// `candidates[i]`); every other line stays.
pub fn with_only(spec: &Spec, candidates: &[Candidate], keep: &[bool]) -> Spec {
    let mut out = spec.clone();
    for section in SYSTEM_SECTIONS {
        let dropped: Vec<usize> = candidates
            .iter()
            .zip(keep)
            .filter(|(c, &k)| c.section == section && !k)
            .map(|(c, _)| c.index)
            .collect();
        if dropped.is_empty() {
            continue;
        }
        let lines = out.section_mut(section);
        let mut i = 0;
        lines.retain(|_| {
            let drop = dropped.contains(&i);
            i += 1;
            !drop
        });
    }
    out
}
