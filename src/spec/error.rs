//! Errors of reading specs: each names the file, the position and what was wrong.

use super::Pos;
use std::fmt;
use std::path::Path;

/// What went wrong while reading a spec.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SpecErrorKind {
    /// The file could not be read.
    #[error("cannot read file: {0}")]
    Io(String),
    /// The file is larger than the readers accept.
    #[error("file is larger than {0} bytes; specs this large are not supported")]
    TooLarge(u64),
    /// The formulas need more nodes than [`super::MAX_FORMULA_NODES`].
    #[error("the formulas need more than {0} nodes; specs this large are not supported (integer comparisons with many different constants are the usual cause)")]
    TooManyNodes(usize),
    /// A formula line with more than [`super::MAX_LINE_TOKENS`] tokens.
    #[error("the line has more than {0} tokens; lines this long are not supported")]
    LineTooLong(usize),
    /// The bytes are not UTF-8.
    #[error("file is not valid UTF-8 (first bad byte at offset {0})")]
    NotUtf8(usize),
    /// A `[SECTION]` header that is not known.
    #[error("unknown section {0}; expected one of [INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_TRANS_HARD] [SYS_TRANS_HARD] [ENV_LIVENESS] [SYS_LIVENESS]")]
    UnknownSection(String),
    /// A file with no section header at all (empty, or only blank and comment lines).
    #[error("no section found: the file is empty or holds only comments (a spec starts with a header such as [INPUT])")]
    NoSections,
    /// Text before the first section header that is not a comment.
    #[error("expected a section header such as [INPUT] before '{0}'")]
    OutsideSection(String),
    /// A variable declared twice.
    #[error("variable '{0}' is declared twice")]
    DuplicateVariable(String),
    /// A name that is not a valid variable name.
    #[error("invalid variable name '{0}': {1}")]
    BadName(String, String),
    /// An integer range that is empty, reversed, malformed or too wide.
    #[error("bad integer range for '{0}': {1}")]
    BadRange(String, String),
    /// A variable used but not declared.
    #[error("undeclared variable '{0}'")]
    UndeclaredVariable(String),
    /// A primed variable where none are allowed.
    #[error("primed variable '{0}' is not allowed in {1}")]
    PrimeNotAllowed(String, String),
    /// A token that does not fit the grammar.
    #[error("unexpected {found}; expected {expected}")]
    Unexpected {
        /// What was found.
        found: String,
        /// What would have been accepted.
        expected: String,
    },
    /// Integer arithmetic that is not supported or out of range.
    #[error("{0}")]
    Arithmetic(String),
    /// A formula nested deeper than the parser allows.
    #[error("formula nested deeper than {0} levels")]
    TooDeep(usize),
    /// A temporal operator (`G`, `F`, `U`, `W`, `[]`, `<>`; `X` is `next` as in Slugs).
    #[error("temporal operator '{0}' is not supported: only GR(1) sections are supported (write safety in [ENV_TRANS]/[SYS_TRANS] and liveness in [ENV_LIVENESS]/[SYS_LIVENESS])")]
    TemporalOperator(String),
    /// A variable that Slugs does not allow in this section (e.g. an output in
    /// `[ENV_INIT]`, a primed output in `[ENV_TRANS]`).
    #[error("{0} is not allowed in {1}")]
    NotAllowed(String, String),
    /// A `?N` memo reference to a slot that does not exist.
    #[error("memo reference ?{0} refers to no earlier '$' entry")]
    BadMemoReference(usize),
}

/// An error while reading a spec, with the file name and, where there is one, the position.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecError {
    /// The file name as given by the user (or `<string>`).
    pub file: String,
    /// Line and column, where known.
    pub pos: Option<Pos>,
    /// What was wrong.
    pub kind: SpecErrorKind,
}

impl SpecError {
    /// An error at a position of a file.
    pub fn at(file: &str, pos: Pos, kind: SpecErrorKind) -> SpecError {
        SpecError {
            file: file.to_string(),
            pos: Some(pos),
            kind,
        }
    }

    /// An error reading the file itself.
    pub fn io(path: &Path, e: &std::io::Error) -> SpecError {
        SpecError {
            file: path.display().to_string(),
            pos: None,
            kind: SpecErrorKind::Io(e.to_string()),
        }
    }

    /// An error for bytes that are not UTF-8; the position is that of the first bad byte.
    pub fn not_utf8(path: &Path, e: &std::string::FromUtf8Error) -> SpecError {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let before = &bytes[..offset];
        // Line breaks as the readers count them: `\n`, `\r\n` or a lone `\r`.
        let breaks = |i: usize| {
            before[i] == b'\n' || (before[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n'))
        };
        let line = (0..offset).filter(|&i| breaks(i)).count() as u32 + 1;
        let line_start = (0..offset).rev().find(|&i| breaks(i)).map_or(0, |p| p + 1);
        // Columns count characters, as everywhere else.
        let col = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count() as u32
            + 1;
        SpecError {
            file: path.display().to_string(),
            pos: Some(Pos { line, col }),
            kind: SpecErrorKind::NotUtf8(offset),
        }
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let msg = clip(&self.kind.to_string());
        match self.pos {
            Some(p) => write!(f, "{}:{}:{}: {msg}", self.file, p.line, p.col),
            None => write!(f, "{}: {msg}", self.file),
        }
    }
}

/// Messages longer than this many characters are shortened in the middle.
const MAX_MESSAGE: usize = 400;

/// Shortens a message that quotes a huge token (a 50 MB name must not become a 50 MB
/// error line): the start and the end are kept, the middle is replaced by a note.
fn clip(msg: &str) -> String {
    let n = msg.chars().count();
    if n <= MAX_MESSAGE {
        return msg.to_string();
    }
    let (head, tail) = (MAX_MESSAGE / 2, MAX_MESSAGE / 4);
    let start: String = msg.chars().take(head).collect();
    let end: String = msg.chars().skip(n - tail).collect();
    format!(
        "{start}... ({} characters left out) ...{end}",
        n - head - tail
    )
}

impl std::error::Error for SpecError {}
