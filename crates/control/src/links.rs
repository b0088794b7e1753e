//! Receiver-side link impairments: dropout, delay and noise on each directed link.
//!
//! Sec. 3.1 names the imperfections consensus must survive: imperfect sensors, communication
//! dropout and noisy, unreliable links. Here each is a *pure decision*: a function of the run's
//! seed, the directed link and a tick or stamp. The reference simulator and the distributed
//! agents call the same functions, so a stepped distributed run drops, delays and perturbs
//! exactly the messages the reference does.
//!
//! The stepped-mode reception rule that combines them is `rules::Receiver` (docs/PROTOCOL.md
//! §9.1): at tick k the receiver of link j → i wants j's state at stamp s = k − d, d =
//! [`LinkModel::delay_ticks`] at tick k, and uses the message j published last at or before s;
//! the link is absent for that update if that message is lost ([`LinkModel::is_dropped`]), the
//! dissertation's switching-topology view of dropout (G_ij[k] = 0). Noise
//! ([`LinkModel::add_noise`]) is drawn per (link, receiving tick, component).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// A directed link `from → to` (0-based agents).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct LinkId {
    /// Sender.
    pub from: usize,
    /// Receiver.
    pub to: usize,
}

/// The transport delay on a link before jitter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Delay {
    /// Always `secs` seconds.
    Fixed {
        /// Delay in seconds, ≥ 0.
        secs: f64,
    },
    /// Uniform in `[min_secs, max_secs]`, drawn afresh for each tick (stepped) or message (wall).
    Uniform {
        /// Smallest delay, seconds.
        min_secs: f64,
        /// Largest delay, seconds.
        max_secs: f64,
    },
}

/// The impairments of one directed link.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkModel {
    /// Probability in [0, 1] that a message is lost.
    pub dropout: f64,
    /// Transport delay.
    pub delay: Delay,
    /// Extra delay uniform in `[0, jitter_secs]`, added to `delay`.
    pub jitter_secs: f64,
    /// Standard deviation of zero-mean Gaussian noise added to each received component.
    pub noise_std: f64,
}

/// Separate random streams for the separate decisions.
#[derive(Clone, Copy)]
enum Stream {
    Drop = 1,
    Delay = 2,
    Noise = 3,
    Lateness = 4,
}

impl LinkModel {
    /// A perfect link: nothing lost, no delay, no noise.
    pub const PERFECT: LinkModel = LinkModel {
        dropout: 0.0,
        delay: Delay::Fixed { secs: 0.0 },
        jitter_secs: 0.0,
        noise_std: 0.0,
    };

    /// Whether the link has no impairment at all.
    pub fn is_perfect(&self) -> bool {
        *self == Self::PERFECT
    }

    /// Whether message `stamp` on `link` is lost: a Bernoulli(dropout) draw that depends only on
    /// (seed, link, stamp).
    ///
    /// ```
    /// use control::links::{LinkId, LinkModel};
    /// let lossy = LinkModel { dropout: 0.3, ..LinkModel::PERFECT };
    /// let link = LinkId { from: 0, to: 1 };
    /// let lost = (0..10_000).filter(|&s| lossy.is_dropped(7, link, s)).count();
    /// assert!((2_700..3_300).contains(&lost));
    /// assert_eq!(lossy.is_dropped(7, link, 12), lossy.is_dropped(7, link, 12));
    /// ```
    pub fn is_dropped(&self, seed: u64, link: LinkId, stamp: u64) -> bool {
        if self.dropout <= 0.0 {
            return false;
        }
        if self.dropout >= 1.0 {
            return true;
        }
        draw(seed, Stream::Drop, link, stamp).random::<f64>() < self.dropout
    }

    /// The delay in seconds for `index` on `link`: the receiving tick in stepped mode, the
    /// message stamp in wall mode (its holding time).
    pub fn delay_secs(&self, seed: u64, link: LinkId, index: u64) -> f64 {
        let random_part = !matches!(self.delay, Delay::Fixed { .. }) || self.jitter_secs > 0.0;
        if !random_part {
            return match self.delay {
                Delay::Fixed { secs } => secs,
                Delay::Uniform { min_secs, .. } => min_secs,
            };
        }
        let mut rng = draw(seed, Stream::Delay, link, index);
        let base = match self.delay {
            Delay::Fixed { secs } => secs,
            Delay::Uniform { min_secs, max_secs } => {
                min_secs + (max_secs - min_secs) * rng.random::<f64>()
            }
        };
        base + self.jitter_secs * rng.random::<f64>()
    }

    /// The delay in whole ticks of `dt` seconds at receiving tick `tick` (rounded to nearest).
    ///
    /// ```
    /// use control::links::{Delay, LinkId, LinkModel};
    /// let slow = LinkModel { delay: Delay::Fixed { secs: 0.05 }, ..LinkModel::PERFECT };
    /// assert_eq!(slow.delay_ticks(1, LinkId { from: 0, to: 1 }, 9, 0.01), 5);
    /// ```
    pub fn delay_ticks(&self, seed: u64, link: LinkId, tick: u64, dt: f64) -> u64 {
        (self.delay_secs(seed, link, tick) / dt).round().max(0.0) as u64
    }

    /// The largest delay this link can produce, in ticks of `dt`.
    pub fn max_delay_ticks(&self, dt: f64) -> u64 {
        let base = match self.delay {
            Delay::Fixed { secs } => secs,
            Delay::Uniform { max_secs, .. } => max_secs,
        };
        ((base + self.jitter_secs) / dt).round().max(0.0) as u64
    }

    /// Adds the link's Gaussian noise to received `values` at receiving tick `tick` (imperfect
    /// sensors). One draw per component, a pure function of (seed, link, tick, component).
    ///
    /// ```
    /// use control::links::{LinkId, LinkModel};
    /// let noisy = LinkModel { noise_std: 0.1, ..LinkModel::PERFECT };
    /// let (mut a, mut b) = ([1.0, 2.0], [1.0, 2.0]);
    /// noisy.add_noise(3, LinkId { from: 0, to: 1 }, 4, &mut a);
    /// noisy.add_noise(3, LinkId { from: 0, to: 1 }, 4, &mut b);
    /// assert_eq!(a, b);
    /// assert_ne!(a, [1.0, 2.0]);
    /// ```
    pub fn add_noise(&self, seed: u64, link: LinkId, tick: u64, values: &mut [f64]) {
        if self.noise_std <= 0.0 {
            return;
        }
        let mut rng = draw(seed, Stream::Noise, link, tick);
        for v in values {
            let z: f64 = rng.sample(StandardNormal);
            *v += self.noise_std * z;
        }
    }
}

/// Two independent uniform draws in [0, 1) for the update of agent `agent` (0-based) at tick
/// `tick`: whether and how long `[timing] lateness` holds it back in a wall run
/// (`rules::InjectedLateness`). A stream of their own, so that injecting lateness changes no
/// link's decisions.
pub fn lateness_draws(seed: u64, agent: usize, tick: u64) -> [f64; 2] {
    let link = LinkId {
        from: agent,
        to: agent,
    };
    let mut rng = draw(seed, Stream::Lateness, link, tick);
    [rng.random(), rng.random()]
}

/// A generator seeded by (seed, stream, link, index) through SplitMix64 mixing, so that every
/// decision is independent of every other and of the order in which they are asked for.
fn draw(seed: u64, stream: Stream, link: LinkId, index: u64) -> ChaCha8Rng {
    let mut h = splitmix64(seed ^ 0x464c_4f54_494c_4c41); // "FLOTILLA"
    for part in [stream as u64, link.from as u64, link.to as u64, index] {
        h = splitmix64(h ^ part);
    }
    ChaCha8Rng::seed_from_u64(h)
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINK: LinkId = LinkId { from: 1, to: 4 };

    #[test]
    fn decisions_differ_between_links_and_streams() {
        let m = LinkModel {
            dropout: 0.5,
            ..LinkModel::PERFECT
        };
        let other = LinkId { from: 4, to: 1 };
        let same = (0..1000).filter(|&s| m.is_dropped(9, LINK, s) == m.is_dropped(9, other, s));
        let agreement = same.count();
        assert!(
            (400..600).contains(&agreement),
            "links not independent: {agreement}/1000"
        );
    }

    #[test]
    fn uniform_delay_with_jitter_stays_in_range_and_covers_it() {
        let m = LinkModel {
            delay: Delay::Uniform {
                min_secs: 0.05,
                max_secs: 0.2,
            },
            jitter_secs: 0.05,
            ..LinkModel::PERFECT
        };
        let ds: Vec<u64> = (0..5000).map(|k| m.delay_ticks(2, LINK, k, 0.01)).collect();
        assert_eq!(ds.iter().min(), Some(&5));
        assert_eq!(ds.iter().max(), Some(&m.max_delay_ticks(0.01)));
        assert_eq!(m.max_delay_ticks(0.01), 25);
    }

    #[test]
    fn certain_dropout_loses_every_message_and_a_fixed_delay_is_whole_ticks() {
        let m = LinkModel {
            dropout: 1.0,
            delay: Delay::Fixed { secs: 0.3 },
            ..LinkModel::PERFECT
        };
        assert!((0..100).all(|s| m.is_dropped(0, LINK, s)));
        assert!((0..100).all(|k| m.delay_ticks(0, LINK, k, 0.1) == 3));
        assert!(!(0..100).any(|s| LinkModel::PERFECT.is_dropped(0, LINK, s)));
    }

    #[test]
    fn noise_has_the_requested_spread() {
        let m = LinkModel {
            noise_std: 0.5,
            ..LinkModel::PERFECT
        };
        let samples: Vec<f64> = (0..20_000)
            .map(|k| {
                let mut v = [0.0];
                m.add_noise(11, LINK, k, &mut v);
                v[0]
            })
            .collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        assert!(mean.abs() < 0.02, "mean {mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.02, "std {}", var.sqrt());
    }
}
