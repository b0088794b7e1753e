//! `[study.satisficing]`: the two-robot spiral formation of Sec. 4.3.3 — two unicycles under
//! robustly satisficing controls (4.31), the formation parameter `s` driven by (4.30)
//! (`control::unicycle::SpiralClosedLoop`); with `[study.satisficing.noise]` the trackers and
//! (4.30) see the poses an overhead camera measures (Sec. 4.3.3's hardware test).
//!
//! Constants the text states: separation 10 m, `s ∈ [0, 5]`, `F_U = 0.2`, `σ(V) = V²` in (4.30)
//! and in `l_i = σ_i(V_i)`, `F = 2 Σ V_i` (β = 2). Constants it does not state (`ω₀`, `L`, `v₀`,
//! `δ`, `κ`, `‖ν‖`, `R`, the initial errors and headings) have documented defaults.
//!
//! `flotilla simulate` runs the closed loop in one process ([`SatisficingStudy::simulate`]);
//! without noise `flotilla launch` runs one process per robot
//! (`control::unicycle::SatisficingAgent`), and the run folder is the study rebuilt from their
//! telemetry ([`rebuild`]).

pub mod rebuild;
mod report;
mod run;

pub use rebuild::{RebuildError, completion_tick, launched_run, rebuild};
pub use report::{FormationBlock, SatisficingSummary};
pub use run::{RobotMetrics, RobotRecord, SatisficingMetrics, SatisficingOutcome, SpiralRecord};

use control::disturbance::PoseNoise;
use control::law::Law;
use control::satisficing::{ClassK, ControlWeight, ParameterLaw, RobustSelection};
use control::unicycle::{
    DistanceChange, DistanceChanges, MAX_DISTANCE_CHANGES, SatisficingAgent, SatisficingTracker,
    SpiralClosedLoop, SpiralFormation,
};
use nalgebra::Vector2;
use rules::Resumed;
use scenario::{At, Finite, Fixed, Fraction, NumberOr, Numbers, Positive, ScenarioError, Source};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::Noise;
use crate::LawError;

/// The study's name as summaries write it.
pub const KIND: &str = "satisficing-spiral";

/// `sigma = 1.5` or `sigma = "square"`: a class-𝒦 function, a power p > 0 or a name.
pub type ClassKValue = NumberOr<Positive, String>;

/// Defaults of the constants the text does not state (documented in docs/SCENARIOS.md).
pub mod defaults {
    /// `ω₀` (rad per unit of s).
    pub const OMEGA0: f64 = 1.0;
    /// `v₀` (m/s).
    pub const V0: f64 = 0.5;
    /// `δ`.
    pub const DELTA: f64 = 0.01;
    /// `L` (m).
    pub const OFFSET: f64 = 0.2;
    /// `κ` in `b = b̲ + κ`: with the other defaults, s reaches s₂ after ≈ 263 s, the text's
    /// "about 261 seconds".
    pub const KAPPA: f64 = 0.13;
    /// `‖ν‖`.
    pub const NU_FRACTION: f64 = 0.5;
    /// Off-axis errors giving `F(t₀) = 0.1` (Fig. 4.11).
    pub const INITIAL_ERRORS: [[f64; 2]; 2] = [[0.2, 0.1], [-0.1, 0.2]];
    /// Headings at t₀: both robots roughly face +y, the virtual centre's direction of travel.
    pub const INITIAL_HEADINGS: [f64; 2] = [1.5, 1.6];
}

/// `[study.satisficing]`: every key has a default (the text's value where it states one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SatisficingStudy {
    /// The desired distance between the two robots in metres.
    #[serde(default = "separation")]
    pub separation: Positive,
    /// The rotation ω₀ of the formation per unit of s, in radians.
    #[serde(default = "omega0")]
    pub omega0: Finite,
    /// [s₁, s₂]: the range the formation parameter s moves through.
    #[serde(default = "s_range")]
    pub s_range: At<Numbers<2>>,
    /// The bound F_U on the formation measure F.
    #[serde(default = "f_upper")]
    pub f_upper: Positive,
    /// σ of the parameter law (4.30): a power p > 0 (V^p), "square" or "identity".
    #[serde(default = "square")]
    pub sigma: At<ClassKValue>,
    /// σ_i of the state cost l_i = σ_i(V_i): a power p > 0 (V^p), "square" or "identity".
    #[serde(default = "square")]
    pub cost: At<ClassKValue>,
    /// The weight β_i of each robot in F (4.29).
    #[serde(default = "beta")]
    pub beta: Positive,
    /// The nominal formation speed v₀ of (4.30) in m/s.
    #[serde(default = "v0")]
    pub v0: Positive,
    /// The small constant δ of (4.30).
    #[serde(default = "delta")]
    pub delta: Positive,
    /// The distance L of the controlled point ahead of the wheel axis, in metres.
    #[serde(default = "offset")]
    pub offset: Positive,
    /// κ in b_i = b̲_i + κ (4.31).
    #[serde(default = "kappa")]
    pub kappa: Positive,
    /// The length ‖ν_i‖ < 1 of the robust direction in (4.31).
    #[serde(default = "nu_fraction")]
    pub nu_fraction: Fraction,
    /// The diagonal [r₁, r₂] of R_i, each > 0.
    #[serde(default = "weight")]
    pub weight: Fixed<Positive, 2>,
    /// One [dx, dy] per robot (m): the errors z_i(t₀) − z_i^d(s₁) of the off-axis points.
    #[serde(default = "initial_errors")]
    pub initial_errors: Fixed<Numbers<2>, 2>,
    /// The headings φ₁, φ₂ at t₀ (rad).
    #[serde(default = "initial_headings")]
    pub initial_headings: Numbers<2>,
    /// The formation measure F(x(t₀), s(t₀)) the initial errors are scaled to (their
    /// directions kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_measure: Option<At<Positive>>,
    /// [from_s, until_s, to_m]: the desired distance commanded to vary along the maneuver
    /// (Sec. 4.3.3's hardware test, Fig. 4.16), in order, not overlapping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_changes: Option<At<Vec<At<Numbers<3>>>>>,
    /// Overhead-vision noise on the poses both trackers and (4.30) see. Without it sensing is
    /// perfect, and the spiral also runs as one process per robot (`flotilla launch`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<At<Noise>>,
}

fn separation() -> Positive {
    Positive::known(10.0)
}
fn omega0() -> Finite {
    Finite::known(defaults::OMEGA0)
}
fn s_range() -> At<Numbers<2>> {
    At::unwritten(Numbers::of([0.0, 5.0]))
}
fn f_upper() -> Positive {
    Positive::known(0.2)
}
fn square() -> At<ClassKValue> {
    At::unwritten(NumberOr::Other("square".into()))
}
fn beta() -> Positive {
    Positive::known(2.0)
}
fn v0() -> Positive {
    Positive::known(defaults::V0)
}
fn delta() -> Positive {
    Positive::known(defaults::DELTA)
}
fn offset() -> Positive {
    Positive::known(defaults::OFFSET)
}
fn kappa() -> Positive {
    Positive::known(defaults::KAPPA)
}
fn nu_fraction() -> Fraction {
    Fraction::known(defaults::NU_FRACTION)
}
fn weight() -> Fixed<Positive, 2> {
    Fixed::known([Positive::known(1.0); 2])
}
fn initial_errors() -> Fixed<Numbers<2>, 2> {
    Fixed::known(defaults::INITIAL_ERRORS.map(Numbers::of))
}
fn initial_headings() -> Numbers<2> {
    Numbers::of(defaults::INITIAL_HEADINGS)
}

/// The class-𝒦 function a checked value names.
fn class_k(v: &ClassKValue) -> ClassK {
    match v {
        NumberOr::Number(p) => ClassK::Power(p.get()),
        NumberOr::Other(n) if n == "identity" => ClassK::Identity,
        NumberOr::Other(_) => ClassK::Square,
    }
}

impl SatisficingStudy {
    /// The spiral: separation, rotation rate `ω₀` and the commanded distance changes.
    pub fn formation(&self) -> SpiralFormation {
        let changes = self
            .distance_changes
            .as_ref()
            .and_then(|list| {
                let rows: Vec<DistanceChange> = list
                    .iter()
                    .map(|r| {
                        let [from_s, until_s, to_m] = r.get();
                        DistanceChange {
                            from_s,
                            until_s,
                            to_m,
                        }
                    })
                    .collect();
                DistanceChanges::new(&rows)
            })
            .unwrap_or(DistanceChanges::NONE);
        SpiralFormation {
            separation_m: self.separation.get(),
            omega0_rad: self.omega0.get(),
            changes,
        }
    }

    /// The parameter law (4.30): `[s₁, s₂]`, `v₀`, `δ`, `F_U`, `σ`.
    pub fn law(&self) -> ParameterLaw {
        let [s1, s2] = self.s_range.get();
        ParameterLaw {
            s1,
            s2,
            v0: self.v0.get(),
            delta: self.delta.get(),
            f_upper: self.f_upper.get(),
            sigma: class_k(&self.sigma),
        }
    }

    /// `σ_i` of the state cost `l_i = σ_i(V_i)`.
    pub fn cost(&self) -> ClassK {
        class_k(&self.cost)
    }

    /// The diagonal `[r₁, r₂]` of `R_i`.
    pub fn weight(&self) -> [f64; 2] {
        self.weight.items().map(Positive::get)
    }

    /// `β_i` of (4.29), the same for both robots.
    pub fn beta(&self) -> f64 {
        self.beta.get()
    }

    /// Off-axis distance `L` (m).
    pub fn offset_m(&self) -> f64 {
        self.offset.get()
    }

    /// `b_i = b̲_i + κ`, `‖ν_i‖` of (4.31).
    pub fn selection(&self) -> RobustSelection {
        RobustSelection {
            kappa: self.kappa.get(),
            nu_fraction: self.nu_fraction.get(),
        }
    }

    /// The overhead camera's noise, if any.
    pub fn noise(&self) -> Option<PoseNoise> {
        self.noise.as_ref().map(|n| n.model())
    }

    /// `β Σ ½‖e_i‖²` of errors `e`.
    fn measure_of(&self, errors: &[[f64; 2]; 2]) -> f64 {
        errors
            .iter()
            .map(|e| self.beta() * 0.5 * (e[0] * e[0] + e[1] * e[1]))
            .sum()
    }

    /// Off-axis-point errors `z_i(t₀) − z_i^d(s₁)` of robots 1 and 2 (m): as written, scaled
    /// to `initial_measure` when it is given.
    pub fn initial_errors_m(&self) -> [[f64; 2]; 2] {
        let mut errors = self.initial_errors.items().map(|row| row.get());
        if let Some(target) = &self.initial_measure {
            let scale = (target.get() / self.measure_of(&errors)).sqrt();
            for e in errors.iter_mut().flatten() {
                *e *= scale;
            }
        }
        errors
    }

    /// `F(x(t₀), s(t₀)) = β Σ ½‖z_i − z_i^d‖²` of the initial errors.
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[study.satisficing]\n";
    /// let s = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let laws::AnyLaw::Study(law) = &s.law else { panic!("a study") };
    /// let study = law.study.satisficing.as_ref().unwrap();
    /// assert!((study.initial_measure() - 0.1).abs() < 1e-12); // the default errors give Fig. 4.11's F(t₀)
    /// ```
    pub fn initial_measure(&self) -> f64 {
        self.measure_of(&self.initial_errors_m())
    }

    /// The closed loop of the study at t₀: the robots' off-axis points at `z_i^d(s₁) + e_i`,
    /// `s = s₁` — what `flotilla simulate` runs, and what each robot process of a launch takes
    /// its own robot from (`control::unicycle::SatisficingAgent::of_closed_loop`).
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[study.satisficing]\n";
    /// let s = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let laws::AnyLaw::Study(law) = &s.law else { panic!("a study") };
    /// let study = law.study.satisficing.as_ref().unwrap();
    /// let sim = study.closed_loop();
    /// assert!((sim.measure() - study.initial_measure()).abs() < 1e-12);
    /// assert_eq!(sim.s, study.law().s1);
    /// ```
    pub fn closed_loop(&self) -> SpiralClosedLoop {
        let [r1, r2] = self.weight();
        // Invariant: the weights are Positive, so R = diag(r₁, r₂) is positive definite.
        let weight = ControlWeight::diagonal(Vector2::new(r1, r2))
            .unwrap_or_else(|e| unreachable!("validated weight rejected: {e}"));
        let tracker = SatisficingTracker {
            offset_m: self.offset_m(),
            beta: self.beta(),
            cost: self.cost(),
            selection: self.selection(),
            weight,
        };
        let formation = self.formation();
        let law = self.law();
        let errors = self.initial_errors_m().map(|e| Vector2::new(e[0], e[1]));
        let poses = SpiralClosedLoop::poses_with_errors(
            &formation,
            self.offset_m(),
            law.s1,
            errors,
            self.initial_headings.get(),
        );
        SpiralClosedLoop {
            formation,
            law,
            tracker,
            poses,
            s: law.s1,
            t_s: 0.0,
        }
    }

    /// Robot `agent` of a launched spiral, stepped by `dt` seconds.
    pub(crate) fn robot(
        &self,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
        dt: f64,
    ) -> Result<Box<dyn Law>, LawError> {
        if resumed.is_some() {
            return Err(LawError::Resume(
                "a [study] has no faults, so its robots are never restarted".into(),
            ));
        }
        let robots = SatisficingAgent::of_closed_loop(&self.closed_loop());
        let robot = robots
            .get(agent.index())
            .cloned()
            .ok_or(LawError::NoSuchAgent {
                agent,
                agents: robots.len(),
            })?;
        Ok(Box::new(robot.with_step(dt)))
    }

    /// The section checked: `[s₁, s₂]` not empty, the class-𝒦 names known, errors to scale,
    /// the distance changes in order.
    pub(crate) fn resolve(&self, src: &Source) -> Result<Self, ScenarioError> {
        let [a, b] = self.s_range.get();
        if a >= b {
            return Err(src.error(
                self.s_range.span(),
                format!("s_range = [{a}, {b}] is empty: expected [s₁, s₂] with s₁ < s₂"),
            ));
        }
        check_class_k(&self.sigma, "sigma", "σ of the parameter law (4.30)", src)?;
        check_class_k(
            &self.cost,
            "cost",
            "σ_i of the state cost l_i = σ_i(V_i)",
            src,
        )?;
        if let Some(v) = &self.initial_measure {
            let written = self.measure_of(&self.initial_errors.items().map(|row| row.get()));
            if written <= 0.0 {
                return Err(src.error(
                    v.span(),
                    "initial_measure scales initial_errors, but they are all zero: give the direction of each robot's error in initial_errors",
                ));
            }
        }
        if let Some(list) = &self.distance_changes {
            check_distance_changes(list, src)?;
        }
        Ok(self.clone())
    }
}

/// A class-𝒦 function: `"square"` (V²), `"identity"` (V) or a power `p > 0` (V^p).
fn check_class_k(
    v: &At<ClassKValue>,
    key: &str,
    what: &str,
    src: &Source,
) -> Result<(), ScenarioError> {
    match &**v {
        NumberOr::Other(n) if n != "square" && n != "identity" => Err(src.error(
            v.span(),
            format!("{key} = {n:?} is not a class-𝒦 function: expected \"square\" (V²), \"identity\" (V) or a power p > 0 (V^p), for {what}"),
        )),
        _ => Ok(()),
    }
}

/// `distance_changes = [[from_s, until_s, to_m], …]`: at most [`MAX_DISTANCE_CHANGES`], each
/// from < until and to > 0, in order and not overlapping (`DistanceChanges::new`'s rules).
fn check_distance_changes(
    list: &At<Vec<At<Numbers<3>>>>,
    src: &Source,
) -> Result<(), ScenarioError> {
    if list.len() > MAX_DISTANCE_CHANGES {
        return Err(src.error(
            list.span(),
            format!(
                "distance_changes has {} rows: at most {MAX_DISTANCE_CHANGES}",
                list.len()
            ),
        ));
    }
    let mut previous_until: Option<f64> = None;
    for (k, row) in list.iter().enumerate() {
        let [from_s, until_s, to_m] = row.get();
        let why = if from_s >= until_s {
            Some(format!(
                "starts at s = {from_s} but ends at s = {until_s}: expected [from_s, until_s, to_m] with from_s < until_s"
            ))
        } else if to_m <= 0.0 {
            Some(format!(
                "commands a distance of {to_m} m: expected to_m > 0"
            ))
        } else {
            previous_until.filter(|&until| from_s < until).map(|until| {
                format!(
                    "starts at s = {from_s}, before change {k} ends at s = {until}: list the changes in order, not overlapping"
                )
            })
        };
        if let Some(why) = why {
            return Err(src.error(row.span(), format!("distance change {} {why}", k + 1)));
        }
        previous_until = Some(until_s);
    }
    Ok(())
}

/// The telemetry columns of a robot: `s`, the pose and off-axis point, the desired point, the
/// controls, the errors.
pub(crate) fn columns() -> Vec<String> {
    let mut names = vec!["xi_1".to_string()];
    names.extend((1..=5).map(|c| format!("state_{c}")));
    names.extend((1..=2).map(|c| format!("desired_{c}")));
    names.extend((1..=4).map(|c| format!("control_{c}")));
    names.extend(["tracking_error", "goal_error", "sync_error"].map(String::from));
    names
}
