//! `[virtual_structure]` as written: information-only agents, each one instantiation of the
//! coordination vector on its own (`control::virtual_structure::InstantiationAgent`).

use serde::{Deserialize, Serialize};

use super::{Finite, NonNegative, OneOrList, Positive, S};

/// `[virtual_structure]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVirtualStructure {
    pub goal_stiffness: Option<S<Positive>>,
    pub goal_damping: Option<S<Vec<S<Positive>>>>,
    pub sync_stiffness: Option<S<NonNegative>>,
    pub sync_damping: Option<S<NonNegative>>,
    pub initial_errors: Option<S<OneOrList<Finite>>>,
}
