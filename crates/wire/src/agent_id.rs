//! [`AgentId`]: which agent, as one type everywhere inside Flotilla.
//!
//! Users, scenario files, messages and run folders number agents 1…N, as the dissertation does;
//! graphs and arrays index them 0…N−1. An `AgentId` holds the 1-based id and converts to the
//! 0-based index only where an array is indexed ([`AgentId::index`]), so no code adds or
//! subtracts 1 by hand. Its serde form is the 1-based number, and 0 is refused with a message
//! that says why.

use std::fmt;
use std::num::NonZeroU32;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One agent of a run, 1-based (see the module doc).
///
/// ```
/// use wire::AgentId;
/// let third = AgentId::from_index(2);
/// assert_eq!(third.get(), 3);
/// assert_eq!(third.index(), 2);
/// assert_eq!(third.to_string(), "3");
/// assert_eq!(AgentId::new(3), Some(third));
/// assert_eq!(AgentId::new(0), None);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AgentId(NonZeroU32);

impl AgentId {
    /// The agent with 1-based id `id`; `None` for 0, which is no agent.
    pub fn new(id: u32) -> Option<Self> {
        NonZeroU32::new(id).map(Self)
    }

    /// The agent at 0-based position `index` (graph node, array slot).
    ///
    /// Indices come from a run's N agents, so they fit a `u32`; a larger one saturates.
    pub fn from_index(index: usize) -> Self {
        let id = u32::try_from(index).map_or(u32::MAX, |i| i.saturating_add(1));
        // `id` ≥ 1 by construction.
        Self(NonZeroU32::new(id).unwrap_or(NonZeroU32::MIN))
    }

    /// The 1-based id, as users and messages see it.
    pub fn get(self) -> u32 {
        self.0.get()
    }

    /// The 0-based index, for graphs and arrays.
    pub fn index(self) -> usize {
        (self.0.get() - 1) as usize
    }

    /// The agents 1…`n`, in order.
    ///
    /// ```
    /// let ids: Vec<u32> = wire::AgentId::all(3).map(|a| a.get()).collect();
    /// assert_eq!(ids, [1, 2, 3]);
    /// ```
    pub fn all(n: usize) -> impl Iterator<Item = AgentId> {
        (0..n).map(AgentId::from_index)
    }
}

impl fmt::Display for AgentId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl Serialize for AgentId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u32(self.get())
    }
}

impl<'de> Deserialize<'de> for AgentId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let id = u32::deserialize(d)?;
        AgentId::new(id).ok_or_else(|| {
            serde::de::Error::custom("agent id 0 is not an agent: agent ids are 1…N")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_indices_are_one_apart_and_round_trip() {
        for index in [0usize, 1, 7, 999] {
            let id = AgentId::from_index(index);
            assert_eq!(id.index(), index);
            assert_eq!(id.get() as usize, index + 1);
            assert_eq!(AgentId::new(id.get()), Some(id));
        }
    }

    #[test]
    fn serde_writes_the_one_based_number_and_refuses_zero() {
        let json = serde_json::to_string(&[AgentId::from_index(0), AgentId::from_index(4)]);
        assert_eq!(json.ok().as_deref(), Some("[1,5]"));
        let back: Vec<AgentId> = serde_json::from_str("[1,5]").expect("valid ids");
        assert_eq!(back, [AgentId::from_index(0), AgentId::from_index(4)]);
        let zero = serde_json::from_str::<Vec<AgentId>>("[0]").expect_err("0 is no agent");
        assert!(
            zero.to_string().contains("agent id 0 is not an agent"),
            "{zero}"
        );
    }
}
