//! The `"study"` block of `summary.json`: the worked example's numbers, the text's own numbers
//! beside them, its claims as checked on the run, and which plot draws which figure.

use reference::studies::{
    CaseKind, CaseMetrics, SatisficingMetrics, StudyOutcome, SweepOutcome, TrackingOutcome,
};
use rundata::Claim;
use scenario::{Study, StudyKind};
use serde::Serialize;

/// The study block, tagged by `"kind"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum StudySummary {
    /// Sec. 4.3.3.
    SatisficingSpiral(SatisficingSummary),
    /// Sec. 5.2.4.
    UavTracking(TrackingSummary),
    /// Sec. 5.3.
    RobotTracking(TrackingSummary),
}

impl StudySummary {
    /// The claims.
    pub fn claims(&self) -> &[Claim] {
        match self {
            StudySummary::SatisficingSpiral(s) => &s.claims,
            StudySummary::UavTracking(t) | StudySummary::RobotTracking(t) => &t.claims,
        }
    }

    /// The figures drawn.
    pub fn figures(&self) -> &[Figure] {
        match self {
            StudySummary::SatisficingSpiral(s) => &s.figures,
            StudySummary::UavTracking(t) | StudySummary::RobotTracking(t) => &t.figures,
        }
    }

    pub(crate) fn figures_mut(&mut self) -> &mut Vec<Figure> {
        match self {
            StudySummary::SatisficingSpiral(s) => &mut s.figures,
            StudySummary::UavTracking(t) | StudySummary::RobotTracking(t) => &mut t.figures,
        }
    }
}

/// A number the text states, and this run's value of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextNumber {
    /// What it is.
    pub quantity: String,
    /// As the text states it.
    pub text: String,
    /// This run's value (null where it does not apply).
    pub run: Option<f64>,
}

/// Which plot draws which figure of the dissertation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// The figure's number, e.g. `"4.11"`.
    pub figure: String,
    /// The plot, relative to the run folder.
    pub file: String,
    /// What it shows.
    pub shows: String,
}

/// Sec. 4.3.3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SatisficingSummary {
    /// Where in the dissertation.
    pub section: &'static str,
    /// The numbers of the run (boxed: they are large).
    #[serde(flatten)]
    pub metrics: Box<SatisficingMetrics>,
    /// The text's numbers beside the run's.
    pub dissertation: Vec<TextNumber>,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
    /// The plots, by figure.
    pub figures: Vec<Figure>,
}

/// One case of a tracking study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    /// Its name.
    pub name: String,
    /// What it runs.
    pub label: String,
    /// Velocity-commanded or backstepping.
    pub kind: CaseKind,
    /// Whether it saw sensor noise.
    pub noise: bool,
    /// Its numbers.
    #[serde(flatten)]
    pub metrics: CaseMetrics,
}

/// Sec. 5.2.4 or 5.3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// Where in the dissertation.
    pub section: &'static str,
    /// The cases.
    pub cases: Vec<CaseSummary>,
    /// The sweeps of starting poses (UAV only).
    pub sweeps: Vec<SweepOutcome>,
    /// The text's numbers beside the run's.
    pub dissertation: Vec<TextNumber>,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
    /// The plots, by figure.
    pub figures: Vec<Figure>,
}

/// The study block of a run (figures are filled in when the plots are drawn).
pub fn study_summary(study: &Study, outcome: &StudyOutcome) -> StudySummary {
    match (&study.kind, outcome) {
        (StudyKind::Satisficing(s), StudyOutcome::Satisficing(o)) => {
            let m = &o.metrics;
            StudySummary::SatisficingSpiral(SatisficingSummary {
                section: "Sec. 4.3.3",
                metrics: Box::new(o.metrics),
                dissertation: vec![
                    text("F_U", "0.2", Some(s.law.f_upper)),
                    text(
                        "F(x(t₀), s(t₀))",
                        "0.1 (Fig. 4.11) or 0.43 (Fig. 4.13)",
                        Some(m.initial_measure),
                    ),
                    text(
                        "completion time of s to s₂ (s)",
                        "about 261 s (for s ∈ [0, 5])",
                        m.completion_time_s,
                    ),
                    text(
                        "largest F (below-F_U start: bounded by F_U)",
                        "F ≤ F_U, F ≈ F_U while moving",
                        Some(m.max_measure),
                    ),
                ],
                claims: o.claims.clone(),
                figures: Vec::new(),
            })
        }
        (StudyKind::Uav(u), StudyOutcome::Uav(o)) => {
            let l = &u.params.limits;
            let mut dissertation = vec![
                text("v_min, v_max (m/s)", "8.0, 13.0 (Table 5.1)", None),
                text("ω_max (rad/s)", "0.671 (Table 5.1)", Some(l.omega_max)),
            ];
            for c in &o.cases {
                dissertation.push(text(
                    &format!("{}: largest |ω^c| (rad/s)", c.name),
                    "inside 𝒰₁ for the saturation controller (Fig. 5.5)",
                    Some(c.metrics.max_abs_turn_rate_command),
                ));
            }
            StudySummary::UavTracking(tracking(o, "Sec. 5.2.4", dissertation))
        }
        (StudyKind::Robot(r), StudyOutcome::Robot(o)) => {
            let a = &r.params.actuators;
            let mut dissertation = vec![
                text("|F| limit (N)", "30 (Sec. 5.3.3)", Some(a.force_n)),
                text("|τ| limit (N·m)", "230 (Sec. 5.3.3)", Some(a.torque_n_m)),
            ];
            for c in &o.cases {
                dissertation.push(text(
                    &format!("{}: position error over the second half (m)", c.name),
                    "about 0.05 m steady-state error with vision noise (hardware, Fig. 5.13)",
                    Some(c.metrics.tail_max_position_error_m),
                ));
            }
            StudySummary::RobotTracking(tracking(o, "Sec. 5.3", dissertation))
        }
        // Invariant: `reference::studies::simulate_study` returns the outcome of the study's kind.
        _ => unreachable!("the study outcome does not match the study"),
    }
}

fn text(quantity: &str, text: &str, run: Option<f64>) -> TextNumber {
    TextNumber {
        quantity: quantity.to_string(),
        text: text.to_string(),
        run,
    }
}

fn tracking(
    o: &TrackingOutcome,
    section: &'static str,
    dissertation: Vec<TextNumber>,
) -> TrackingSummary {
    TrackingSummary {
        section,
        cases: o
            .cases
            .iter()
            .map(|c| CaseSummary {
                name: c.name.clone(),
                label: c.label.clone(),
                kind: c.kind,
                noise: c.noise,
                metrics: c.metrics,
            })
            .collect(),
        sweeps: o.sweeps.clone(),
        dissertation,
        claims: o.claims.clone(),
        figures: Vec::new(),
    }
}
