//! One information-only agent of chapter 3 as a [`Law`]: its ξᵢ and the consensus update it
//! runs — the sampled continuous law (3.3), with a common input (3.7), or the discrete law
//! (3.1).

use std::collections::VecDeque;
use std::fmt;
use std::sync::Arc;

use crate::consensus::{discrete_step, self_delayed_step, sync_error, weighted_mean};
use crate::law::{Heard, Law, Snapshot, Step, pairs};
use wire::Measures;

/// The common input u(t) of (3.7): writes u at time `t` (seconds) into `out`, one value per
/// component. Shared by every agent of a run.
pub type InputSignal = Arc<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// Which consensus law the agent runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConsensusScheme {
    /// (3.3) sampled by forward Euler at the agent's step h, with C scaled by γ; with an input,
    /// (3.7).
    Continuous {
        /// γ of Sec. 3.3.1.
        gamma: f64,
    },
    /// (3.1) with the agent's own weight α_ii.
    Discrete {
        /// α_ii > 0.
        self_weight: f64,
    },
}

/// One information-only agent (module doc).
///
/// ```
/// use control::consensus::{ConsensusAgent, ConsensusScheme};
/// use control::law::{Heard, Law, Step};
/// let mut agent = ConsensusAgent::new(vec![0.0], ConsensusScheme::Continuous { gamma: 1.0 }, None);
/// let heard = [Heard { sender: wire::AgentId::from_index(1), weight: 2.0, value: &[1.0] }];
/// agent.update(&Step { tick: 0, time: 0.0, h: 0.1, pattern: 0 }, &heard);
/// assert!((agent.state()[0] - 0.2).abs() < 1e-15); // 0 + 0.1 · 2 · (1 − 0)
/// ```
#[derive(Clone)]
pub struct ConsensusAgent {
    scheme: ConsensusScheme,
    xi: Vec<f64>,
    next: Vec<f64>,
    input: Option<InputSignal>,
    input_now: Vec<f64>,
    /// `max_j max_c |ξᵢ − ξⱼ|` over the values of the latest update (0 before the first).
    sync_error: f64,
    /// With [`ConsensusAgent::with_self_delay`]: the delay d in ticks and the agent's own
    /// history, `(tick of an update, ξᵢ before it)`, oldest first, kept back to k − d.
    self_delay: Option<(u64, OwnHistory)>,
}

/// An agent's own past values, `(tick of an update, ξᵢ before it)`, oldest first.
type OwnHistory = VecDeque<(u64, Vec<f64>)>;

impl fmt::Debug for ConsensusAgent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ConsensusAgent")
            .field("scheme", &self.scheme)
            .field("xi", &self.xi)
            .field("has_input", &self.input.is_some())
            .field("sync_error", &self.sync_error)
            .finish()
    }
}

impl ConsensusAgent {
    /// An agent starting from `xi` (ξᵢ(0), or the state it resumes from) running `scheme`,
    /// with the common input `input` of (3.7) if any (continuous scheme only).
    pub fn new(xi: Vec<f64>, scheme: ConsensusScheme, input: Option<InputSignal>) -> Self {
        Self {
            scheme,
            next: xi.clone(),
            input_now: vec![0.0; xi.len()],
            xi,
            input,
            sync_error: 0.0,
            self_delay: None,
        }
    }

    /// The same agent running the self-delayed law (continuous scheme): at tick k its own value
    /// in the differences is the one it published at stamp k − `delay_ticks`, as old as the
    /// neighbour values a uniform delay of `delay_ticks` brings,
    /// ξᵢ[k+1] = ξᵢ[k] + hγ Σⱼ σᵢⱼ (ξⱼ[k−d] − ξᵢ[k−d]) (+ h u) — Olfati-Saber and Murray
    /// (IEEE TAC 2004). Before its first update, and after a restart, the agent has no older
    /// value than its current one and uses that.
    ///
    /// ```
    /// use control::consensus::{ConsensusAgent, ConsensusScheme};
    /// use control::law::{Heard, Law, Step};
    /// let scheme = ConsensusScheme::Continuous { gamma: 1.0 };
    /// let mut agent = ConsensusAgent::new(vec![0.0], scheme, None).with_self_delay(1);
    /// let step = |tick| Step { tick, time: tick as f64 * 0.1, h: 0.1, pattern: 0 };
    /// let heard = |v: &'static [f64]| [Heard { sender: wire::AgentId::from_index(1), weight: 1.0, value: v }];
    /// agent.update(&step(0), &[]); // k < d: the link is skipped, ξ stays 0
    /// agent.update(&step(1), &heard(&[1.0])); // 0 + 0.1·(1 − ξ[0] = 0)
    /// agent.update(&step(2), &heard(&[1.0])); // 0.1 + 0.1·(1 − ξ[1] = 0): own value one tick old
    /// assert!((agent.state()[0] - 0.2).abs() < 1e-15);
    /// ```
    pub fn with_self_delay(mut self, delay_ticks: u64) -> Self {
        self.self_delay = Some((delay_ticks, VecDeque::new()));
        self
    }

    /// The synchronisation error of the latest update (0 before the first).
    pub fn sync_error(&self) -> f64 {
        self.sync_error
    }

    /// Replaces ξᵢ (a rejoining agent seeded from its neighbours).
    pub fn set_state(&mut self, xi: Vec<f64>) {
        self.next.clone_from(&xi);
        self.xi = xi;
    }

    /// Seeds ξᵢ with the weighted mean of `heard` ([`weighted_mean`]); keeps it if nothing was
    /// heard.
    pub fn seed_from(&mut self, heard: &[Heard<'_>]) {
        if let Some(seed) = weighted_mean(&pairs(heard)) {
            self.set_state(seed);
        }
    }
}

impl Law for ConsensusAgent {
    fn state(&self) -> &[f64] {
        &self.xi
    }

    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        let neighbours = pairs(heard);
        self.sync_error = sync_error(&self.xi, &neighbours);
        match self.scheme {
            ConsensusScheme::Continuous { gamma } => {
                let input = match &self.input {
                    Some(u) => {
                        u(step.time, &mut self.input_now);
                        Some(self.input_now.as_slice())
                    }
                    None => None,
                };
                let own_then = match &mut self.self_delay {
                    Some((delay, history)) => own_value_at(history, &self.xi, step.tick, *delay),
                    None => None,
                };
                let own_then = own_then.as_deref().unwrap_or(&self.xi);
                self_delayed_step(
                    &self.xi,
                    own_then,
                    &neighbours,
                    gamma,
                    step.h,
                    input,
                    &mut self.next,
                );
            }
            ConsensusScheme::Discrete { self_weight } => {
                discrete_step(&self.xi, &neighbours, self_weight, &mut self.next);
            }
        }
        std::mem::swap(&mut self.xi, &mut self.next);
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        Snapshot {
            xi: self.xi.clone(),
            vehicle: None,
            measures: Measures {
                sync_error: self.sync_error,
                ..Measures::default()
            },
        }
    }
}

/// Records `(tick, xi)` — the state before the update at `tick` — and returns the agent's
/// value as published at stamp `tick − delay`: the state before its first update at or after
/// that stamp (the state is held between updates). Forgets what no later update can need.
fn own_value_at(
    history: &mut VecDeque<(u64, Vec<f64>)>,
    xi: &[f64],
    tick: u64,
    delay: u64,
) -> Option<Vec<f64>> {
    history.push_back((tick, xi.to_vec()));
    let stamp = tick.saturating_sub(delay);
    // Later updates ask for later stamps: entries before this one are never needed again.
    while history.front().is_some_and(|(t, _)| *t < stamp) {
        history.pop_front();
    }
    // The entry just pushed is at `tick` ≥ `stamp`, so there is one.
    history.front().map(|(_, v)| v.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::AgentId;

    fn step(time: f64, h: f64) -> Step {
        Step {
            tick: 0,
            time,
            h,
            pattern: 0,
        }
    }

    #[test]
    fn the_input_is_read_at_the_time_of_the_step() {
        let input: InputSignal = Arc::new(|t, out: &mut [f64]| out[0] = t);
        let mut agent = ConsensusAgent::new(
            vec![1.0],
            ConsensusScheme::Continuous { gamma: 1.0 },
            Some(input),
        );
        agent.update(&step(3.0, 0.5), &[]);
        assert_eq!(agent.state(), [1.0 + 0.5 * 3.0]);
    }

    #[test]
    fn the_self_delayed_law_uses_its_own_value_as_published_d_ticks_before() {
        let scheme = ConsensusScheme::Continuous { gamma: 2.0 };
        let mut agent = ConsensusAgent::new(vec![0.0], scheme, None).with_self_delay(2);
        let mut plain = ConsensusAgent::new(vec![0.0], scheme, None);
        let heard = [Heard {
            sender: AgentId::from_index(1),
            weight: 1.0,
            value: &[1.0],
        }];
        // Published values by stamp (before each tick's update).
        let mut published = vec![agent.state()[0]];
        for k in 0..6u64 {
            let step = Step {
                tick: k,
                time: k as f64 * 0.1,
                h: 0.1,
                pattern: 0,
            };
            let now = agent.state()[0];
            // Links are skipped while k < d: the state is held.
            let (links, expected): (&[Heard<'_>], f64) = if k >= 2 {
                let then = published[k as usize - 2];
                (&heard, now + 0.1 * 2.0 * (1.0 - then))
            } else {
                (&[], now)
            };
            agent.update(&step, links);
            assert_eq!(agent.state()[0], expected, "tick {k}");
            published.push(agent.state()[0]);
            plain.update(&step, links);
        }
        // The neighbour-delayed law (own value now) gives another trajectory.
        assert_ne!(plain.state(), agent.state());
        // Delay 0 is the plain law, bit for bit.
        let mut zero = ConsensusAgent::new(vec![0.3], scheme, None).with_self_delay(0);
        let mut base = ConsensusAgent::new(vec![0.3], scheme, None);
        for k in 0..4 {
            let step = Step {
                tick: k,
                time: 0.0,
                h: 0.1,
                pattern: 0,
            };
            zero.update(&step, &heard);
            base.update(&step, &heard);
        }
        assert_eq!(zero.state(), base.state());
    }

    #[test]
    fn a_self_delayed_agent_updating_every_other_tick_reads_the_held_value() {
        let scheme = ConsensusScheme::Continuous { gamma: 1.0 };
        let mut agent = ConsensusAgent::new(vec![0.0], scheme, None).with_self_delay(3);
        let heard = [Heard {
            sender: AgentId::from_index(1),
            weight: 1.0,
            value: &[1.0],
        }];
        let step = |tick| Step {
            tick,
            time: 0.0,
            h: 0.5,
            pattern: 0,
        };
        // Updates at ticks 0, 2, 4, 6: ξ is held in between.
        agent.update(&step(0), &heard); // own at stamp 0 = 0: ξ = 0.5
        agent.update(&step(2), &heard); // stamp 0 → 0: ξ = 1.0
        agent.update(&step(4), &heard); // stamp 1 → published at 1 = 0.5: ξ = 1.25
        assert_eq!(agent.state(), [1.25]);
        agent.update(&step(6), &heard); // stamp 3 → published at 3 = 1.0: ξ = 1.25
        assert_eq!(agent.state(), [1.25]);
    }

    #[test]
    fn the_discrete_law_averages_and_reports_its_sync_error() {
        let mut agent = ConsensusAgent::new(
            vec![1.0],
            ConsensusScheme::Discrete { self_weight: 1.0 },
            None,
        );
        let heard = [Heard {
            sender: AgentId::from_index(0),
            weight: 1.0,
            value: &[3.0],
        }];
        agent.update(&step(0.0, 0.01), &heard);
        assert_eq!(agent.state(), [2.0]);
        assert_eq!(agent.snapshot(0).measures.sync_error, 2.0);
    }
}
