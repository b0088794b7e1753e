//! Measurement noise and input uncertainty (Lemmas 5.2.4/5.2.5), reproducibly seeded.
//!
//! Sec. 5.2.3 treats sensor noise on `(x, y, ψ)` as an uncertainty `Δu = [Δu₀, Δu₁]` on the
//! transformed inputs, and shows that `V` stays an ISS-Lyapunov function when
//! `‖d‖ < λμ/‖b₁‖` (Lemma 5.2.4, `b₁ = [1, k₁, k₁]`) or `‖Δu‖ < λμ/‖b₂‖` (Lemma 5.2.5,
//! `b₂ = [m + 1, k₁ + ½]`), `μ = sup χ_w`, `0 < λ < 1`.
//!
//! Every draw here is a pure function of a `ChaCha8Rng` passed in, or of a [`NoiseKey`]
//! `(seed, stream, step)` — so the agent runtime and the reference simulator, which step in
//! different orders, draw the same numbers for the same vehicle and step.

use crate::trajectory::Pose;
use crate::uav::{ClfGains, ReferenceMargins, TransformedInputs, VelocityCommand, VelocityLimits};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The address of one draw: run seed, stream (e.g. vehicle id × purpose) and step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct NoiseKey {
    /// The run's seed.
    pub seed: u64,
    /// Which sequence (vehicle, sensor, …).
    pub stream: u64,
    /// Which step of it.
    pub step: u64,
}

/// Domain tag that keeps these draws apart from any other use of the same seed.
const DOMAIN: u64 = 0x666c_6f74_696c_6c61; // "flotilla"

/// A generator for exactly one key: the ChaCha key is `(seed, stream, step, domain)`, so
/// different keys give independent streams and the same key the same numbers.
///
/// ```
/// use control::disturbance::{rng_at, NoiseKey};
/// use rand::RngExt;
/// let k = NoiseKey { seed: 1, stream: 3, step: 42 };
/// let a: f64 = rng_at(k).random();
/// let b: f64 = rng_at(k).random();
/// assert_eq!(a, b);
/// ```
pub fn rng_at(key: NoiseKey) -> ChaCha8Rng {
    let mut bytes = [0u8; 32];
    for (chunk, word) in bytes
        .chunks_exact_mut(8)
        .zip([key.seed, key.stream, key.step, DOMAIN])
    {
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    ChaCha8Rng::from_seed(bytes)
}

/// Zero-mean white Gaussian noise on a measured pose (the "vision noise" of Sec. 5.3.3, the
/// corrupted sensors of Fig. 5.6).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PoseNoise {
    /// Standard deviation of each of x and y (m).
    pub position_std_m: f64,
    /// Standard deviation of the heading (rad).
    pub heading_std_rad: f64,
}

impl PoseNoise {
    /// `pose` plus one draw of noise from `rng` (three standard normals, in x, y, heading order).
    pub fn corrupt(&self, pose: &Pose, rng: &mut ChaCha8Rng) -> Pose {
        let mut n = || -> f64 { StandardNormal.sample(rng) };
        let (dx, dy, dh) = (n(), n(), n());
        Pose::new(
            pose.x + self.position_std_m * dx,
            pose.y + self.position_std_m * dy,
            pose.heading + self.heading_std_rad * dh,
        )
    }

    /// `pose` plus the noise drawn for `key` — the same for the same key, whatever else was
    /// drawn before.
    ///
    /// ```
    /// use control::disturbance::{NoiseKey, PoseNoise};
    /// use control::trajectory::Pose;
    /// let noise = PoseNoise { position_std_m: 0.01, heading_std_rad: 0.02 };
    /// let key = NoiseKey { seed: 7, stream: 1, step: 10 };
    /// assert_eq!(noise.corrupt_at(&Pose::default(), key), noise.corrupt_at(&Pose::default(), key));
    /// ```
    pub fn corrupt_at(&self, pose: &Pose, key: NoiseKey) -> Pose {
        self.corrupt(pose, &mut rng_at(key))
    }
}

/// A bounded uncertainty `Δu = [Δu₀, Δu₁]` on the transformed inputs of (5.11), drawn
/// uniformly from the box `|Δu₀| ≤ bound_u0`, `|Δu₁| ≤ bound_u1`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct InputUncertainty {
    /// Bound on `|Δu₀|` (rad/s).
    pub bound_u0: f64,
    /// Bound on `|Δu₁|` (m/s).
    pub bound_u1: f64,
}

impl InputUncertainty {
    /// The box whose diagonal has the length `norm_bound` of Lemma 5.2.5, with the given
    /// aspect `bound_u0 : bound_u1`.
    pub fn with_norm(norm_bound: f64, aspect_u0: f64, aspect_u1: f64) -> Self {
        let scale = norm_bound / aspect_u0.hypot(aspect_u1);
        Self {
            bound_u0: aspect_u0 * scale,
            bound_u1: aspect_u1 * scale,
        }
    }

    /// One draw of `Δu` from `rng`.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> TransformedInputs {
        let mut draw = |b: f64| {
            if b > 0.0 {
                rng.random_range(-b..=b)
            } else {
                0.0
            }
        };
        TransformedInputs {
            u0: draw(self.bound_u0),
            u1: draw(self.bound_u1),
        }
    }

    /// The draw for `key`.
    pub fn sample_at(&self, key: NoiseKey) -> TransformedInputs {
        self.sample(&mut rng_at(key))
    }
}

/// The command actually applied when the transformed inputs are off by `delta`:
/// `u = [u₀ + Δu₀, u₁ + Δu₁]` means `ω = ω^c − Δu₀`, `v = v^c + Δu₁`.
pub fn perturb_command(command: VelocityCommand, delta: TransformedInputs) -> VelocityCommand {
    VelocityCommand {
        v: command.v + delta.u1,
        omega: command.omega - delta.u0,
    }
}

/// `lim_{r→∞} inf_{‖x‖ ≥ r} W(x)` for `W` of (5.14): the largest value that
/// `μ = sup χ_w` of Lemma 5.2.4 can take. As `x̄₀ → ∞` with `(x₁, x₂)` bounded `W → γ₀ + …`;
/// as `(x₁, x₂) → ∞` along angle `a` with `x̄₀` bounded
/// `W → γ₁k₁v̲ cos a sin(cos a/m) + γ₂(k₁ − ½) sin²a [v̲ cos(cos a/m) − v_min]`, `v̲ = v_min + ε_v`;
/// the result is the smaller of `γ₀` and the minimum over `a` (grid of 3600 angles).
pub fn w_asymptotic_infimum(
    gains: &ClfGains,
    limits: &VelocityLimits,
    margins: &ReferenceMargins,
) -> f64 {
    let v_low = limits.v_min + margins.eps_v_low;
    let angular = (0..3600)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 3600.0;
            let (s, c) = a.sin_cos();
            gains.gamma1 * gains.k1 * v_low * c * (c / gains.m).sin()
                + gains.gamma2
                    * (gains.k1 - 0.5)
                    * s
                    * s
                    * (v_low * (c / gains.m).cos() - limits.v_min)
        })
        .fold(f64::INFINITY, f64::min);
    gains.gamma0.min(angular)
}

/// The bound `λμ/‖b₁‖`, `b₁ = [1, k₁, k₁]`, on the perturbation `‖d‖` of Lemma 5.2.4.
pub fn lemma_5_2_4_bound(mu: f64, lambda: f64, k1: f64) -> f64 {
    lambda * mu / (1.0 + 2.0 * k1 * k1).sqrt()
}

/// The bound `λμ/‖b₂‖`, `b₂ = [m + 1, k₁ + ½]`, on the input uncertainty `‖Δu‖` of Lemma 5.2.5.
///
/// ```
/// let b = control::disturbance::lemma_5_2_5_bound(1.0, 0.5, 3.0, 2.0);
/// assert!((b - 0.5 / (16.0f64 + 6.25).sqrt()).abs() < 1e-15);
/// ```
pub fn lemma_5_2_5_bound(mu: f64, lambda: f64, m: f64, k1: f64) -> f64 {
    lambda * mu / (m + 1.0).hypot(k1 + 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::{ClfState, UavParams, w_function};

    #[test]
    fn draws_depend_only_on_the_key() {
        let noise = PoseNoise {
            position_std_m: 1.0,
            heading_std_rad: 1.0,
        };
        let p = Pose::default();
        let k = |step| NoiseKey {
            seed: 5,
            stream: 2,
            step,
        };
        // Same key, same draw, in any order; different step/stream/seed, different draw.
        let forward: Vec<Pose> = (0..50).map(|s| noise.corrupt_at(&p, k(s))).collect();
        let backward: Vec<Pose> = (0..50).rev().map(|s| noise.corrupt_at(&p, k(s))).collect();
        assert!(forward.iter().eq(backward.iter().rev()));
        assert_ne!(noise.corrupt_at(&p, k(0)), noise.corrupt_at(&p, k(1)));
        assert_ne!(
            noise.corrupt_at(&p, k(0)),
            noise.corrupt_at(&p, NoiseKey { stream: 3, ..k(0) })
        );
        assert_ne!(
            noise.corrupt_at(&p, k(0)),
            noise.corrupt_at(&p, NoiseKey { seed: 6, ..k(0) })
        );
    }

    #[test]
    fn pose_noise_has_the_asked_for_statistics() {
        let noise = PoseNoise {
            position_std_m: 0.05,
            heading_std_rad: 0.1,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let n = 20000;
        let draws: Vec<Pose> = (0..n)
            .map(|_| noise.corrupt(&Pose::default(), &mut rng))
            .collect();
        let mean = |f: &dyn Fn(&Pose) -> f64| draws.iter().map(f).sum::<f64>() / n as f64;
        let (mx, mh) = (mean(&|p| p.x), mean(&|p| p.heading));
        let (sx, sh) = (
            mean(&|p| p.x * p.x).sqrt(),
            mean(&|p| p.heading * p.heading).sqrt(),
        );
        // 4-sigma bands for the sample mean and standard deviation.
        assert!(
            mx.abs() < 4.0 * 0.05 / (n as f64).sqrt() && mh.abs() < 4.0 * 0.1 / (n as f64).sqrt()
        );
        assert!(
            (sx / 0.05 - 1.0).abs() < 0.03 && (sh / 0.1 - 1.0).abs() < 0.03,
            "{sx} {sh}"
        );
    }

    #[test]
    fn input_uncertainty_stays_in_its_box_and_perturbs_as_the_text_says() {
        let u = InputUncertainty::with_norm(0.5, 1.0, 2.0);
        assert!((u.bound_u0.hypot(u.bound_u1) - 0.5).abs() < 1e-12);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..1000 {
            let d = u.sample(&mut rng);
            assert!(d.u0.abs() <= u.bound_u0 && d.u1.abs() <= u.bound_u1);
        }
        let c = perturb_command(
            VelocityCommand {
                v: 10.0,
                omega: 0.2,
            },
            TransformedInputs { u0: 0.1, u1: -0.5 },
        );
        assert!((c.v - 9.5).abs() < 1e-12 && (c.omega - 0.1).abs() < 1e-12);
    }

    #[test]
    fn asymptotic_infimum_bounds_w_at_large_errors() {
        // With m large enough for Lemma 5.2.2, μ > 0 and W ≥ μ(1 − ε) far from the origin.
        let mut p = UavParams::table_5_1();
        p.clf.m = 4.0;
        let mu = w_asymptotic_infimum(&p.clf, &p.limits, &p.margins);
        assert!(mu > 0.0 && mu <= p.clf.gamma0);
        for i in 0..500 {
            let a = i as f64 * 0.37;
            let b = i as f64 * 1.13;
            let r = 1e7;
            let chi = ClfState {
                xbar0: r * a.cos() * b.sin(),
                x1: r * a.sin() * b.sin(),
                x2: r * b.cos(),
            };
            assert!(w_function(&chi, &p.clf, &p.limits, &p.margins) >= mu * (1.0 - 1e-3));
        }
        // Table 5.1's m = 1 fails the sufficient condition of Lemma 5.2.2, yet the sin term
        // dominates and W stays bounded away from 0 at infinity.
        let t = UavParams::table_5_1();
        assert!(w_asymptotic_infimum(&t.clf, &t.limits, &t.margins) > 0.0);
        assert!((lemma_5_2_4_bound(1.0, 0.5, 2.0) - 0.5 / 3.0).abs() < 1e-15);
    }
}
