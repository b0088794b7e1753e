//! `[double_integrator]` written back.

use crate::double_integrator_model::DoubleIntegrator;
use crate::raw::{Finite, OneOrList, Positive, RawDoubleIntegrator};
use crate::write::{finite_list, given, list};

/// The section with every default filled in.
pub(crate) fn write(d: &DoubleIntegrator) -> RawDoubleIntegrator {
    let entry = |row: &Vec<f64>| match row.as_slice() {
        [x] => OneOrList::One(Finite::resolved(*x)),
        _ => OneOrList::List(finite_list(row).into_inner()),
    };
    RawDoubleIntegrator {
        gamma: given(Positive::resolved(d.gamma)),
        initial: Some(list(d.initial.iter().map(entry))),
        initial_rates: Some(list(d.initial_rates.iter().map(entry))),
    }
}
