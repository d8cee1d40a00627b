//! Errors of learning a skill model.

use crate::skills::ModelError;

/// Why learning failed.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The transitions as a whole are unusable (no rows, no variables).
    #[error("bad input: {0}")]
    Input(String),
    /// One row is malformed.
    #[error("row {row}: {message}")]
    Row {
        /// Index of the row in [`super::Transitions::rows`].
        row: usize,
        /// What is wrong with it.
        message: String,
    },
    /// A library call (SVM, ICA) failed on data it was given.
    #[error("{stage}: {message}")]
    Numerical {
        /// The stage that called it.
        stage: &'static str,
        /// The library's message.
        message: String,
    },
    /// The learned model did not validate (a learner bug, reported instead of written).
    #[error("learned model is invalid: {0}")]
    Model(#[from] ModelError),
}
