//! Reading `.slugsin`.
use super::{Spec, SpecError};

/// Parses `.slugsin` text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Spec, SpecError> {
    let _ = (text, file);
    todo!()
}
