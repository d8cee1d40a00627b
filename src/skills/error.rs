//! Errors of reading, validating and encoding a skill model.

use std::fmt;

/// What is wrong with a skill model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelErrorKind {
    /// The file could not be read.
    #[error("cannot read: {0}")]
    Io(String),
    /// The file is not UTF-8; the byte offset of the first bad byte.
    #[error("file is not valid UTF-8 (first bad byte at offset {0})")]
    NotUtf8(usize),
    /// Not valid JSON (bad syntax or truncated).
    #[error("invalid JSON: {0}")]
    Syntax(String),
    /// A required field is absent.
    #[error("missing field `{0}`")]
    MissingField(String),
    /// A field has the wrong JSON type, or an unknown field or variant appears.
    #[error("wrong type or shape: {0}")]
    WrongType(String),
    /// A number is NaN or infinite (written as `NaN`/`Infinity`, or too large for f64).
    #[error("number is not finite")]
    NonFinite,
    /// A symbol names a factor that the model does not declare.
    #[error("unknown factor `{0}`")]
    UnknownFactor(String),
    /// A skill (precondition or outcome) names a symbol that the model does not declare.
    #[error("unknown symbol `{0}`")]
    UnknownSymbol(String),
    /// A factor names a state variable that the model does not declare.
    #[error("unknown state variable `{0}`")]
    UnknownStateVariable(String),
    /// A name is declared twice (state variables, factors, symbols and skills share the
    /// spec's name space where they become variables).
    #[error("duplicate name `{0}`")]
    Duplicate(String),
    /// A name that cannot be a `.structuredslugs` variable.
    #[error("bad name `{0}`: {1}")]
    BadName(String, String),
    /// A vector or matrix has the wrong length.
    #[error("wrong dimension: expected {expected}, found {found}")]
    Dimension {
        /// The length the factor demands.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A covariance matrix that is not symmetric positive definite.
    #[error("covariance is not symmetric positive definite")]
    NotPositiveDefinite,
    /// Any other value out of its range (e.g. a frequency outside [0, 1]).
    #[error("{0}")]
    OutOfRange(String),
    /// A task predicate's example lies in no symbol's grounding set.
    #[error("predicate not grounded: {0}")]
    Ungrounded(String),
    /// A combination or outcome that contradicts itself (two symbols of one factor in one
    /// precondition combination, or a symbol in two of an outcome's True/False/stay sets).
    #[error("{0}")]
    Conflict(String),
}

/// A malformed skill model: what, where in the JSON (a path such as
/// `symbols[2].factor`, when known) and at which line and column (when serde_json gives
/// one).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// The file, if the model was read from one.
    pub file: Option<String>,
    /// JSON path of the offending value (empty when unknown).
    pub path: String,
    /// 1-based line and column, when known.
    pub pos: Option<(usize, usize)>,
    /// What is wrong.
    pub kind: ModelErrorKind,
}

impl ModelError {
    /// An error at a JSON path, without position.
    pub fn at(path: impl Into<String>, kind: ModelErrorKind) -> ModelError {
        ModelError {
            file: None,
            path: path.into(),
            pos: None,
            kind,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}:")?;
        }
        if let Some((l, c)) = self.pos {
            write!(f, "{l}:{c}:")?;
        }
        if !self.path.is_empty() {
            write!(f, " {}:", self.path)?;
        }
        write!(f, " {}", self.kind)
    }
}

impl std::error::Error for ModelError {}

/// Why a skill model and a task could not be encoded.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    /// The model is malformed.
    #[error("{0}")]
    Model(#[from] ModelError),
    /// The task file could not be read or parsed.
    #[error("{0}")]
    Spec(#[from] crate::spec::SpecError),
    /// The task declares a symbol as an output or a skill as an input.
    #[error("the task declares `{name}` as {declared}, but the skill model makes it {expected}")]
    WrongPlayer {
        /// The variable.
        name: String,
        /// Where the task declares it (`[INPUT]` or `[OUTPUT]`).
        declared: &'static str,
        /// Where it belongs.
        expected: &'static str,
    },
    /// Two variables with the same name.
    #[error("duplicate variable `{0}` in the encoded spec")]
    Duplicate(String),
}
