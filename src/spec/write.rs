//! Writing specs.
