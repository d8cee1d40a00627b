//! Helpers shared by the integration tests (each test file includes what it uses).

#![allow(dead_code)]

pub mod conformance;
pub mod fuzz;
pub mod mutate;
