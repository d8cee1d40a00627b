//! Named boolean variables of a game and their bit positions in a packed state.

use hashbrown::HashMap;
use serde::{Deserialize, Serialize};

/// Which player controls a variable: the environment (inputs) or the system (outputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Player {
    /// Environment: `[INPUT]` variables.
    Env,
    /// System: `[OUTPUT]` variables.
    Sys,
}

/// Index of a boolean variable; also its bit position in a packed state
/// (environment variables come first, then system variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct VarId(pub u32);

impl VarId {
    /// The variable's index as a `usize`, for indexing arrays and bitsets.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One named boolean variable.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Variable {
    /// The name as written in the spec (integer bits carry Slugs' `name@i.min.max` names).
    pub name: String,
    /// Who sets it.
    pub player: Player,
}

/// The variables of a spec, environment variables first. Built once by [`Vocabulary::new`];
/// ids are stable afterwards.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Vocabulary {
    vars: Vec<Variable>,
    by_name: HashMap<String, VarId>,
    n_env: usize,
}

impl Vocabulary {
    /// Builds a vocabulary from environment and system names, in that order.
    /// Returns the first duplicated name as the error.
    pub fn new<I, J>(env: I, sys: J) -> Result<Self, String>
    where
        I: IntoIterator<Item = String>,
        J: IntoIterator<Item = String>,
    {
        let mut v = Vocabulary::default();
        for name in env {
            v.push(name, Player::Env)?;
        }
        v.n_env = v.vars.len();
        for name in sys {
            v.push(name, Player::Sys)?;
        }
        Ok(v)
    }

    fn push(&mut self, name: String, player: Player) -> Result<(), String> {
        let id = VarId(self.vars.len() as u32);
        if self.by_name.insert(name.clone(), id).is_some() {
            return Err(name);
        }
        self.vars.push(Variable { name, player });
        Ok(())
    }

    /// Number of variables (bits of a state).
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// True when there are no variables at all.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// Number of environment variables; they occupy bits `0..n_env()`.
    pub fn n_env(&self) -> usize {
        self.n_env
    }

    /// Number of system variables; they occupy bits `n_env()..len()`.
    pub fn n_sys(&self) -> usize {
        self.vars.len() - self.n_env
    }

    /// Looks a variable up by name.
    pub fn get(&self, name: &str) -> Option<VarId> {
        self.by_name.get(name).copied()
    }

    /// The variable with this id.
    pub fn var(&self, id: VarId) -> &Variable {
        &self.vars[id.index()]
    }

    /// The name of this variable.
    pub fn name(&self, id: VarId) -> &str {
        &self.vars[id.index()].name
    }

    /// Who controls this variable.
    pub fn player(&self, id: VarId) -> Player {
        self.vars[id.index()].player
    }

    /// All variables in bit order.
    pub fn iter(&self) -> impl Iterator<Item = (VarId, &Variable)> {
        self.vars
            .iter()
            .enumerate()
            .map(|(i, v)| (VarId(i as u32), v))
    }

    /// Ids of the environment variables.
    pub fn env_vars(&self) -> impl Iterator<Item = VarId> {
        (0..self.n_env as u32).map(VarId)
    }

    /// Ids of the system variables.
    pub fn sys_vars(&self) -> impl Iterator<Item = VarId> {
        (self.n_env as u32..self.vars.len() as u32).map(VarId)
    }

    /// Number of u64 words a packed state of this vocabulary takes (at least one).
    pub fn words(&self) -> usize {
        self.vars.len().div_ceil(64).max(1)
    }
}
