//! `[double_integrator]` as written: information-only agents running double-integrator
//! consensus (`control::double_integrator`).

use serde::{Deserialize, Serialize};

use super::{Finite, OneOrList, Positive, S};

/// `[double_integrator]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDoubleIntegrator {
    pub gamma: Option<S<Positive>>,
    pub initial: Option<S<Vec<S<OneOrList<Finite>>>>>,
    pub initial_rates: Option<S<Vec<S<OneOrList<Finite>>>>>,
}
