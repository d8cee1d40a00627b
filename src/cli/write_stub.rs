//! TEMPORARY stand-ins for `spec::write::{to_slugsin, to_structuredslugs}`, which are
//! being written elsewhere. At merge: delete this file, the `mod write_stub;` line in
//! `cli/mod.rs`, and import `crate::spec::write::{to_slugsin, to_structuredslugs}` in
//! `cli/export.rs` instead.

use crate::spec::Spec;

/// Stand-in for `spec::write::to_slugsin`.
pub fn to_slugsin(spec: &Spec) -> String {
    let _ = spec;
    todo!("spec::write::to_slugsin")
}

/// Stand-in for `spec::write::to_structuredslugs`.
pub fn to_structuredslugs(spec: &Spec) -> String {
    let _ = spec;
    todo!("spec::write::to_structuredslugs")
}
