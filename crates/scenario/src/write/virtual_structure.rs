//! `[virtual_structure]` written back.

use crate::raw::{NonNegative, OneOrList, Positive, RawVirtualStructure};
use crate::virtual_structure_model::VirtualStructure;
use crate::write::{finite_list, given, list};

/// The section with every default filled in.
pub(crate) fn write(v: &VirtualStructure) -> RawVirtualStructure {
    RawVirtualStructure {
        goal_stiffness: given(Positive::resolved(v.goal_stiffness)),
        goal_damping: Some(list(v.goal_damping.iter().map(|g| Positive::resolved(*g)))),
        sync_stiffness: given(NonNegative::resolved(v.sync_stiffness)),
        sync_damping: given(NonNegative::resolved(v.sync_damping)),
        initial_errors: given(OneOrList::List(finite_list(&v.initial_errors).into_inner())),
    }
}
