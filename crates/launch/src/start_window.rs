//! The rolling start window: agent processes are started a few at a time, each slot freed when
//! the agent's liveliness token is seen.

use wire::AgentId;

/// At most this many agent processes are started and not yet connected (their liveliness
/// token not yet seen) at any time: a thousand processes opening their sessions at once on two
/// cores would queue at the router and time out, so the launch starts them in a rolling window.
pub const STARTING_AT_ONCE: usize = 32;

/// The agents started and not yet connected, at most `capacity` of them.
///
/// ```
/// use launch::start_window::StartWindow;
/// use wire::AgentId;
///
/// let mut window = StartWindow::new(1);
/// let first = AgentId::new(1).unwrap();
/// window.started(first);
/// assert!(window.is_full());
/// assert!(window.room_after(|_| false).is_err());
/// assert_eq!(window.room_after(|agent| agent == first), Ok(()));
/// assert!(!window.is_full());
/// ```
#[derive(Debug, Clone)]
pub struct StartWindow {
    connecting: Vec<AgentId>,
    capacity: usize,
}

impl StartWindow {
    /// An empty window of `capacity` slots (at least one).
    pub fn new(capacity: usize) -> Self {
        Self {
            connecting: Vec::new(),
            capacity: capacity.max(1),
        }
    }

    /// No slot free: wait before starting another agent.
    pub fn is_full(&self) -> bool {
        self.connecting.len() >= self.capacity
    }

    /// `agent`'s process was started.
    pub fn started(&mut self, agent: AgentId) {
        self.connecting.push(agent);
    }

    /// Frees the slots of the agents `connected` says are connected: `Ok` once a slot is free,
    /// otherwise how many are still connecting (what a stalled launch reports).
    pub fn room_after(&mut self, connected: impl Fn(AgentId) -> bool) -> Result<(), String> {
        self.connecting.retain(|&agent| !connected(agent));
        if self.is_full() {
            Err(format!(
                "{} agents started and not yet connected",
                self.connecting.len()
            ))
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slot_frees_only_when_one_of_the_starting_agents_connects() {
        let ids: Vec<AgentId> = AgentId::all(3).collect();
        let mut window = StartWindow::new(2);
        window.started(ids[0]);
        assert!(!window.is_full());
        window.started(ids[1]);
        assert!(window.is_full());
        // An agent outside the window connecting frees nothing.
        let still = window
            .room_after(|a| a == ids[2])
            .expect_err("both connecting");
        assert_eq!(still, "2 agents started and not yet connected");
        assert_eq!(window.room_after(|a| a == ids[1]), Ok(()));
        window.started(ids[2]);
        assert!(window.is_full());
    }

    #[test]
    fn a_window_has_at_least_one_slot() {
        let mut window = StartWindow::new(0);
        assert!(!window.is_full());
        window.started(AgentId::all(1).next().expect("one agent"));
        assert!(window.is_full());
    }
}
