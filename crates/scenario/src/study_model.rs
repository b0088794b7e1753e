//! The resolved `[study]` section: one of the dissertation's single-process worked examples,
//! every default filled in and every value validated.
//!
//! | study | dissertation | what runs |
//! |---|---|---|
//! | [`SatisficingStudy`] | Sec. 4.3.3, Figs. 4.10–4.14 | two unicycles in a spiral formation, satisficing controls (4.31) and the parameter law (4.30) |
//! | [`UavStudy`] | Sec. 5.2.4, Table 5.1, Figs. 5.3–5.7 | one UAV per case on a common reference: the saturation controller (5.34)/(5.35) and a baseline |
//! | [`RobotStudy`] | Sec. 5.3, Table 5.2, Figs. 5.12–5.21 | one robot per case: velocity laws (5.56)–(5.59), nonsmooth backstepping (5.61)/(5.62) |
//!
//! Each case (or robot) of a study is one agent of the scenario, 0-based here, 1-based in files.

use control::disturbance::{InputUncertainty, PoseNoise};
use control::robot::{RobotParams, WheelLoop};
use control::satisficing::{ClassK, ControlWeight, ParameterLaw, RobustSelection};
use control::trajectory::{Pose, Trajectory, WaypointPlan};
use control::uav::{KanayamaGains, TrackingError, UavParams};
use control::unicycle::{SatisficingTracker, SpiralClosedLoop, SpiralFormation};
use nalgebra::Vector2;

/// `[study]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Whether the claims the study checks (the dissertation's statements about its figures)
    /// count as `[expect]` checks, so that a failed claim makes `flotilla simulate` exit 1.
    pub expect_claims: bool,
    /// With `expect_claims`: the ids of the study's claims the file states the run does not
    /// bear out (each then checks that it is not held); every other claim is expected to hold.
    pub not_held: Vec<String>,
    /// Which example, with its constants.
    pub kind: StudyKind,
}

/// The example a study runs.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyKind {
    /// `[study.satisficing]`, Sec. 4.3.3.
    Satisficing(SatisficingStudy),
    /// `[study.uav]`, Sec. 5.2.4.
    Uav(UavStudy),
    /// `[study.robot]`, Sec. 5.3.
    Robot(RobotStudy),
}

impl Study {
    /// The study's name as summaries write it: `"satisficing-spiral"`, `"uav-tracking"` or
    /// `"robot-tracking"`.
    pub fn name(&self) -> &'static str {
        match self.kind {
            StudyKind::Satisficing(_) => "satisficing-spiral",
            StudyKind::Uav(_) => "uav-tracking",
            StudyKind::Robot(_) => "robot-tracking",
        }
    }

    /// The verdict the file states for the study's claim `id`: none without `expect_claims`.
    ///
    /// ```
    /// # let text = "name = \"r\"\n[run]\nduration = 1.0\n[study]\nnot_held = [\"a\"]\n[study.satisficing]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "r.toml").unwrap();
    /// let study = s.agents.study().unwrap();
    /// assert_eq!((study.expected("a"), study.expected("b")), (Some(false), Some(true)));
    /// ```
    pub fn expected(&self, id: &str) -> Option<bool> {
        self.expect_claims
            .then(|| !self.not_held.iter().any(|n| n == id))
    }

    /// Number of simulated vehicles: the two robots of the spiral, or one per case.
    pub fn vehicles(&self) -> usize {
        match &self.kind {
            StudyKind::Satisficing(_) => SpiralFormation::ROBOTS,
            StudyKind::Uav(u) => u.cases.len(),
            StudyKind::Robot(r) => r.cases.len(),
        }
    }
}

/// The two-robot spiral formation of Sec. 4.3.3.
///
/// Constants the text states: separation 10 m, `s ∈ [0, 5]`, `F_U = 0.2`, `σ(V) = V²` in (4.30)
/// and in `l_i = σ_i(V_i)`, `F = 2 Σ V_i` (β = 2). Constants it does not state (`ω₀`, `L`, `v₀`,
/// `δ`, `κ`, `‖ν‖`, `R`, the initial errors and headings) have documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SatisficingStudy {
    /// Separation and rotation rate `ω₀` of the spiral.
    pub formation: SpiralFormation,
    /// The parameter law (4.30): `[s₁, s₂]`, `v₀`, `δ`, `F_U`, `σ`.
    pub law: ParameterLaw,
    /// Off-axis distance `L` (m).
    pub offset_m: f64,
    /// `β_i` of (4.29), the same for both robots.
    pub beta: f64,
    /// `σ_i` of the state cost `l_i = σ_i(V_i)`.
    pub cost: ClassK,
    /// `b_i = b̲_i + κ`, `‖ν_i‖ = c` of (4.31).
    pub selection: RobustSelection,
    /// The diagonal of `R_i = diag(r₁, r₂)`.
    pub weight: [f64; 2],
    /// Off-axis-point errors `z_i(t₀) − z_i^d(s₁)` of robots 1 and 2 (m).
    pub initial_errors_m: [[f64; 2]; 2],
    /// Headings `φ_i(t₀)` of robots 1 and 2 (rad).
    pub initial_headings_rad: [f64; 2],
    /// Overhead-vision noise on the poses both trackers and (4.30) see (none: perfect sensing).
    pub noise: Option<PoseNoise>,
}

impl SatisficingStudy {
    /// `F(x(t₀), s(t₀)) = β Σ ½‖z_i − z_i^d‖²` of the initial errors.
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[study.satisficing]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let scenario::StudyKind::Satisficing(study) = &s.agents.study().unwrap().kind else { unreachable!() };
    /// assert!((study.initial_measure() - 0.1).abs() < 1e-12); // the default errors give Fig. 4.11's F(t₀)
    /// ```
    pub fn initial_measure(&self) -> f64 {
        self.initial_errors_m
            .iter()
            .map(|e| self.beta * 0.5 * (e[0] * e[0] + e[1] * e[1]))
            .sum()
    }

    /// The closed loop of the study at t₀: the robots' off-axis points at `z_i^d(s₁) + e_i`,
    /// `s = s₁` — what `flotilla simulate` runs, and what each robot process of a launch takes
    /// its own robot from (`control::unicycle::SatisficingAgent::of_closed_loop`).
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[study.satisficing]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let scenario::StudyKind::Satisficing(study) = &s.agents.study().unwrap().kind else { unreachable!() };
    /// let sim = study.closed_loop();
    /// assert!((sim.measure() - study.initial_measure()).abs() < 1e-12);
    /// assert_eq!(sim.s, study.law.s1);
    /// ```
    pub fn closed_loop(&self) -> SpiralClosedLoop {
        let [r1, r2] = self.weight;
        // Invariant: validation made r₁, r₂ > 0, so R = diag(r₁, r₂) is positive definite.
        let weight = ControlWeight::diagonal(Vector2::new(r1, r2))
            .unwrap_or_else(|e| unreachable!("validated weight rejected: {e}"));
        let tracker = SatisficingTracker {
            offset_m: self.offset_m,
            beta: self.beta,
            cost: self.cost,
            selection: self.selection,
            weight,
        };
        let errors = self.initial_errors_m.map(|e| Vector2::new(e[0], e[1]));
        let poses = SpiralClosedLoop::poses_with_errors(
            &self.formation,
            self.offset_m,
            self.law.s1,
            errors,
            self.initial_headings_rad,
        );
        SpiralClosedLoop {
            formation: self.formation,
            law: self.law,
            tracker,
            poses,
            s: self.law.s1,
            t_s: 0.0,
        }
    }
}

/// A reference trajectory (5.5)/(5.46) as the file gives it, and the trajectory built from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePath {
    /// How the file describes it.
    pub spec: PathSpec,
    /// Threat locations `[x, y]` (m), drawn on the trajectory plots only (the diamonds of
    /// Fig. 5.3).
    pub threats: Vec<[f64; 2]>,
    /// The reference, inside the study's envelope (5.5)/(5.47) (checked when resolving).
    pub trajectory: Trajectory,
}

/// The two ways to write a reference.
#[derive(Debug, Clone, PartialEq)]
pub enum PathSpec {
    /// Straight legs joined by circular fillets (`control::trajectory::Trajectory::from_waypoints`).
    Waypoints(WaypointPlan),
    /// Pieces of constant `(v, ω)` from a start pose.
    Pieces {
        /// Pose at t = 0.
        start: Pose,
        /// `[v (m/s), ω (rad/s), duration (s)]` per piece.
        pieces: Vec<[f64; 3]>,
    },
}

/// The vehicle's pose at t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialPose {
    /// An inertial pose `[x, y, heading]`.
    Pose(Pose),
    /// The error coordinates (5.6) `[x_e, y_e, ψ_e]` with respect to the reference at t = 0.
    Error(TrackingError),
}

impl InitialPose {
    /// The inertial pose, given the reference pose at t = 0: for an error, the pose whose error
    /// coordinates (5.6) with respect to `reference` are that error.
    ///
    /// ```
    /// use control::trajectory::Pose;
    /// use control::uav::TrackingError;
    /// use scenario::InitialPose;
    /// let reference = Pose::new(10.0, 5.0, 0.3);
    /// let e = TrackingError { x_e: 2.0, y_e: -1.0, heading_e: 0.4 };
    /// let pose = InitialPose::Error(e).pose(&reference);
    /// let back = TrackingError::new(&pose, &reference);
    /// assert!((back.x_e - 2.0).abs() < 1e-12 && (back.y_e + 1.0).abs() < 1e-12 && (back.heading_e - 0.4).abs() < 1e-12);
    /// ```
    pub fn pose(&self, reference: &Pose) -> Pose {
        match *self {
            InitialPose::Pose(p) => p,
            InitialPose::Error(e) => {
                let heading = reference.heading - e.heading_e;
                let (s, c) = heading.sin_cos();
                Pose::new(
                    reference.x - (c * e.x_e - s * e.y_e),
                    reference.y - (s * e.x_e + c * e.y_e),
                    heading,
                )
            }
        }
    }
}

/// The UAV of Sec. 5.2.4: Table 5.1, a reference, one UAV per case.
#[derive(Debug, Clone, PartialEq)]
pub struct UavStudy {
    /// Table 5.1: limits, margins, CLF constants, gains, autopilot constants.
    pub params: UavParams,
    /// The kinematic model (5.3) or the first-order autopilots (5.1).
    pub plant: UavPlant,
    /// Controller period (s), a whole number of ticks; the plant steps at `run.dt`.
    pub control_period_secs: f64,
    /// Position error (m) under which a case counts as settled.
    pub settle_tolerance_m: f64,
    /// The common reference.
    pub reference: ReferencePath,
    /// Pose at t = 0 (the same for every case).
    pub initial: InitialPose,
    /// Airspeed at t = 0 (m/s), for the autopilot plant.
    pub initial_speed: f64,
    /// Sensor noise, for the cases with `noise = true`.
    pub noise: Option<PoseNoise>,
    /// Input uncertainty `Δu` (Lemma 5.2.5), for the cases with `uncertainty = true`.
    pub uncertainty: Option<InputUncertainty>,
    /// The cases, one UAV each.
    pub cases: Vec<UavCase>,
    /// Seeded sets of starting poses on which the cases are compared.
    pub sweeps: Vec<Sweep>,
}

/// Which plant the UAV study flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UavPlant {
    /// (5.3): the vehicle flies the command exactly.
    Kinematic,
    /// (5.1) without the altitude channel: first-order heading and speed holds.
    Autopilot,
}

/// One UAV case.
#[derive(Debug, Clone, PartialEq)]
pub struct UavCase {
    /// Its name (letters, digits, `-`, `_`), unique in the study.
    pub name: String,
    /// The tracker.
    pub controller: UavController,
    /// Whether the tracker sees the noisy pose of `[study.uav.noise]`.
    pub noise: bool,
    /// Whether the applied command carries the uncertainty of `[study.uav.uncertainty]`.
    pub uncertainty: bool,
}

/// A UAV tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UavController {
    /// The saturation controller of Lemma 5.2.3, (5.34)/(5.35).
    Saturation,
    /// Kanayama's law clipped to 𝒰₁ (the baseline; the text compares with a saturated SDRE
    /// design).
    ClippedKanayama(KanayamaTuning),
}

/// How the baseline's gains are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KanayamaTuning {
    /// `KanayamaGains::critically_damped(ω_n, v)`.
    CriticallyDamped {
        /// `ω_n` (rad/s).
        natural_frequency_rad_s: f64,
        /// The speed `v` the gains are designed for (m/s).
        nominal_speed: f64,
    },
    /// `[K_x, K_y, K_ψ]` as written.
    Gains(KanayamaGains),
}

impl KanayamaTuning {
    /// The gains.
    pub fn gains(&self) -> KanayamaGains {
        match *self {
            KanayamaTuning::CriticallyDamped {
                natural_frequency_rad_s,
                nominal_speed,
            } => KanayamaGains::critically_damped(natural_frequency_rad_s, nominal_speed),
            KanayamaTuning::Gains(g) => g,
        }
    }
}

/// `count` starting poses drawn uniformly (seeded by `run.seed`) from the box
/// `±position_m` in x and y and `±heading_rad` in heading around the reference's start.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Its name, unique in the study.
    pub name: String,
    /// Number of starts (≥ 1).
    pub count: usize,
    /// Half-width of the position box (m).
    pub position_m: f64,
    /// Half-width of the heading interval (rad).
    pub heading_rad: f64,
    /// Whether the comparison on this sweep is a claim (saturation controller better than each
    /// baseline), or only reported.
    pub claim: bool,
}

/// The mobile robot of Sec. 5.3: Table 5.2, a reference, one robot per case.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotStudy {
    /// Table 5.2, the margins (5.47), `|F| ≤ F_max`, `|τ| ≤ τ_max`, `K`.
    pub params: RobotParams,
    /// Controller period (s), a whole number of ticks.
    pub control_period_secs: f64,
    /// Position error (m) under which a case counts as settled.
    pub settle_tolerance_m: f64,
    /// The common reference.
    pub reference: ReferencePath,
    /// Pose at t = 0.
    pub initial: InitialPose,
    /// `v(0)` (m/s) of the dynamic robot (backstepping cases).
    pub initial_speed: f64,
    /// `ω(0)` (rad/s) of the dynamic robot.
    pub initial_turn_rate: f64,
    /// Vision noise, for the cases with `noise = true`.
    pub noise: Option<PoseNoise>,
    /// The PID wheel-velocity loop of Fig. 5.11, for the cases with `plant = "wheels"`
    /// (none when no case has it).
    pub wheels: Option<WheelLoop>,
    /// The cases, one robot each.
    pub cases: Vec<RobotCase>,
}

/// One robot case.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotCase {
    /// Its name, unique in the study.
    pub name: String,
    /// The velocity law.
    pub law: RobotLaw,
    /// Velocity-commanded (5.43), or dynamic (5.44) under nonsmooth backstepping.
    pub plant: RobotPlant,
    /// Whether the controller sees the noisy pose of `[study.robot.noise]`.
    pub noise: bool,
}

/// The robot's velocity laws (Sec. 5.3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotLaw {
    /// (5.58)/(5.59).
    Saturation,
    /// (5.56)/(5.57).
    Discontinuous,
}

/// What the velocity law drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotPlant {
    /// The kinematic robot (5.43), velocities commanded directly.
    Kinematic,
    /// The kinematic robot (5.43) driven through the testbed's PID wheel-velocity loop of
    /// Fig. 5.11 (`control::robot::WheelLoop`): the text's hardware runs, emulated.
    Wheels,
    /// The dynamic robot (5.43)/(5.44) under nonsmooth backstepping (5.61)/(5.62).
    Backstepping,
}
