//! Independent verification of strategies and counter-strategies.
