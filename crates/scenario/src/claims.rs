//! `[claims]`: which of the dissertation's statements about a passage a scenario checks on its
//! run, and the verdict the scenario says the run gives (`held` or `not_held`).
//!
//! The catalogue is [`ClaimId`]; what each claim measures, and how, is the module of the law
//! whose runs it is about (`laws`). A claim listed under the verdict the run does not give makes the run's
//! `claim:<id>` check fail (exit 1): a scenario states honestly where the run agrees with the
//! text and where it does not, and a change of either is noticed.

use std::ops::Range;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::at::At;
use crate::error::{ScenarioError, Source};

/// One case of Sec. 4.2.4, from the saturation and formation-feedback settings of a formation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FormationCase {
    /// Case 1: no actuator saturation, no formation feedback.
    One,
    /// Case 2: saturation, no feedback.
    Two,
    /// Case 3: saturation and feedback.
    Three,
    /// Case 4: feedback, no saturation.
    Four,
}

impl FormationCase {
    /// The case of a formation with (`saturated`, `feedback`).
    pub fn of(saturated: bool, feedback: bool) -> Self {
        match (saturated, feedback) {
            (false, false) => FormationCase::One,
            (true, false) => FormationCase::Two,
            (true, true) => FormationCase::Three,
            (false, true) => FormationCase::Four,
        }
    }

    /// The case's number in the text, 1…4.
    pub fn number(self) -> usize {
        match self {
            FormationCase::One => 1,
            FormationCase::Two => 2,
            FormationCase::Three => 3,
            FormationCase::Four => 4,
        }
    }

    /// Whether the case has actuator saturation.
    pub fn saturated(self) -> bool {
        matches!(self, FormationCase::Two | FormationCase::Three)
    }

    /// Whether the case has formation feedback.
    pub fn feedback(self) -> bool {
        matches!(self, FormationCase::Three | FormationCase::Four)
    }
}

/// A claim the text makes about one of its passages, checkable on a run.
///
/// The Sec. 4.2.4 claims compare the four cases; a scenario is one of them, and the others are
/// derived from it (its limits removed, its formation feedback set to zero) and simulated
/// beside it — so a claim that needs case 3 needs a scenario with both, and one that needs case
/// 2 (or 4) a scenario with saturation (or feedback).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimId {
    /// Fig. 4.6: every instantiation of the coordination vector synchronises.
    Fig46Synchronised,
    /// Fig. 4.6: cases 1 and 2 have identical coordination errors.
    Fig46Cases1And2Identical,
    /// Fig. 4.6: case 3's largest coordination error exceeds case 1's.
    Fig46Case3LargerMaximum,
    /// Fig. 4.7: the tracking errors decrease to zero.
    Fig47ErrorsDecay,
    /// Fig. 4.7: saturation makes case 2's absolute errors much larger than case 1's.
    Fig47Case2MuchLarger,
    /// Fig. 4.7: with feedback, case 3's absolute errors are similar to case 1's.
    Fig47Case3SimilarToCase1,
    /// Sec. 4.2.4: a larger K_F gives a longer convergence time (K_F from 0 up, the scenario's
    /// saturation kept).
    LargerFeedbackSlower,
    /// Sec. 4.2.4: a larger K_F gives smaller absolute tracking errors (the same sweep).
    LargerFeedbackSmallerErrors,
    /// Fig. 4.8: case 2's relative position errors exceed the other two cases'.
    Fig48Case2RelativePositionLargest,
    /// Fig. 4.8: case 3's relative position errors are below case 2's.
    Fig48Case3RelativePositionBelowCase2,
    /// Fig. 4.8: case 3's relative attitude errors are below both other cases'.
    Fig48Case3RelativeAttitudeSmallest,
    /// Fig. 4.9: control forces and torques approach zero.
    Fig49ControlsDecay,
    /// Fig. 4.9: τ_z of #1 saturates early in case 2, less with feedback in case 3.
    Fig49TauZSaturationMitigated,
    /// Sec. 4.2.4: case 4 differs little from case 1.
    Case4LittleDifferentFromCase1,
    /// Fig. 4.4: with Γ_Gi sufficiently large, a larger Γ_Gi takes longer to reach the goal.
    Fig44LargerGammaSlower,
    /// Fig. 4.4: a larger Γ_Gi gives a less oscillatory response.
    Fig44LargerGammaLessOscillatory,
    /// Fig. 4.4: as Γ_Gi → ∞ the instantiation stops evolving.
    Fig44LargeGammaStops,
}

/// What a claim is about: what its scenario must run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimSubject {
    /// Spacecraft in formation (`[vehicle]`), Sec. 4.2.4.
    Formation,
    /// Instantiations of the coordination vector on their own (`[virtual_structure]`),
    /// Sec. 4.2.3's illustrative example.
    Instantiations,
}

impl ClaimId {
    /// Every claim, in the order summaries list them.
    pub const ALL: [ClaimId; 17] = [
        ClaimId::Fig46Synchronised,
        ClaimId::Fig46Cases1And2Identical,
        ClaimId::Fig46Case3LargerMaximum,
        ClaimId::Fig47ErrorsDecay,
        ClaimId::Fig47Case2MuchLarger,
        ClaimId::Fig47Case3SimilarToCase1,
        ClaimId::LargerFeedbackSlower,
        ClaimId::LargerFeedbackSmallerErrors,
        ClaimId::Fig48Case2RelativePositionLargest,
        ClaimId::Fig48Case3RelativePositionBelowCase2,
        ClaimId::Fig48Case3RelativeAttitudeSmallest,
        ClaimId::Fig49ControlsDecay,
        ClaimId::Fig49TauZSaturationMitigated,
        ClaimId::Case4LittleDifferentFromCase1,
        ClaimId::Fig44LargerGammaSlower,
        ClaimId::Fig44LargerGammaLessOscillatory,
        ClaimId::Fig44LargeGammaStops,
    ];

    /// The key the file writes.
    ///
    /// ```
    /// use scenario::ClaimId;
    /// let id = ClaimId::Fig48Case3RelativeAttitudeSmallest;
    /// assert_eq!(id.key(), "fig-4.8-case-3-relative-attitude-smallest");
    /// assert_eq!(ClaimId::parse(id.key()), Some(id));
    /// ```
    pub fn key(self) -> &'static str {
        match self {
            ClaimId::Fig46Synchronised => "fig-4.6-synchronised",
            ClaimId::Fig46Cases1And2Identical => "fig-4.6-cases-1-and-2-identical",
            ClaimId::Fig46Case3LargerMaximum => "fig-4.6-case-3-larger-maximum",
            ClaimId::Fig47ErrorsDecay => "fig-4.7-errors-decay",
            ClaimId::Fig47Case2MuchLarger => "fig-4.7-case-2-much-larger",
            ClaimId::Fig47Case3SimilarToCase1 => "fig-4.7-case-3-similar-to-case-1",
            ClaimId::LargerFeedbackSlower => "sec-4.2.4-larger-formation-feedback-slower",
            ClaimId::LargerFeedbackSmallerErrors => {
                "sec-4.2.4-larger-formation-feedback-smaller-errors"
            }
            ClaimId::Fig48Case2RelativePositionLargest => {
                "fig-4.8-case-2-relative-position-largest"
            }
            ClaimId::Fig48Case3RelativePositionBelowCase2 => {
                "fig-4.8-case-3-relative-position-below-case-2"
            }
            ClaimId::Fig48Case3RelativeAttitudeSmallest => {
                "fig-4.8-case-3-relative-attitude-smallest"
            }
            ClaimId::Fig49ControlsDecay => "fig-4.9-controls-decay",
            ClaimId::Fig49TauZSaturationMitigated => "fig-4.9-tau-z-saturation-mitigated",
            ClaimId::Case4LittleDifferentFromCase1 => {
                "sec-4.2.4-case-4-little-different-from-case-1"
            }
            ClaimId::Fig44LargerGammaSlower => "fig-4.4-larger-gamma-slower",
            ClaimId::Fig44LargerGammaLessOscillatory => "fig-4.4-larger-gamma-less-oscillatory",
            ClaimId::Fig44LargeGammaStops => "fig-4.4-large-gamma-stops",
        }
    }

    /// The claim of `key`, if there is one.
    pub fn parse(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.key() == key)
    }

    /// Where the text makes it.
    pub fn passage(self) -> &'static str {
        match self {
            ClaimId::Fig46Synchronised
            | ClaimId::Fig46Cases1And2Identical
            | ClaimId::Fig46Case3LargerMaximum => "Sec. 4.2.4, Fig. 4.6",
            ClaimId::Fig47ErrorsDecay
            | ClaimId::Fig47Case2MuchLarger
            | ClaimId::Fig47Case3SimilarToCase1 => "Sec. 4.2.4, Fig. 4.7",
            ClaimId::LargerFeedbackSlower | ClaimId::LargerFeedbackSmallerErrors => {
                "Sec. 4.2.4, the paragraph on Fig. 4.7"
            }
            ClaimId::Fig48Case2RelativePositionLargest
            | ClaimId::Fig48Case3RelativePositionBelowCase2
            | ClaimId::Fig48Case3RelativeAttitudeSmallest => "Sec. 4.2.4, Fig. 4.8",
            ClaimId::Fig49ControlsDecay | ClaimId::Fig49TauZSaturationMitigated => {
                "Sec. 4.2.4, Fig. 4.9"
            }
            ClaimId::Case4LittleDifferentFromCase1 => "Sec. 4.2.4, the list of cases",
            ClaimId::Fig44LargerGammaSlower
            | ClaimId::Fig44LargerGammaLessOscillatory
            | ClaimId::Fig44LargeGammaStops => "Sec. 4.2.3, Fig. 4.4",
        }
    }

    /// What the claim is about.
    pub fn subject(self) -> ClaimSubject {
        match self {
            ClaimId::Fig44LargerGammaSlower
            | ClaimId::Fig44LargerGammaLessOscillatory
            | ClaimId::Fig44LargeGammaStops => ClaimSubject::Instantiations,
            _ => ClaimSubject::Formation,
        }
    }

    /// The cases of Sec. 4.2.4 the claim compares (empty: the run alone).
    pub fn cases(self) -> &'static [FormationCase] {
        use FormationCase::{Four, One, Three, Two};
        match self {
            ClaimId::Fig46Synchronised
            | ClaimId::Fig47ErrorsDecay
            | ClaimId::Fig49ControlsDecay
            | ClaimId::Fig44LargerGammaSlower
            | ClaimId::Fig44LargerGammaLessOscillatory
            | ClaimId::Fig44LargeGammaStops => &[],
            ClaimId::Fig46Cases1And2Identical | ClaimId::Fig47Case2MuchLarger => &[One, Two],
            ClaimId::Fig46Case3LargerMaximum | ClaimId::Fig47Case3SimilarToCase1 => &[One, Three],
            // A sweep of K_F from 0 at the scenario's own saturation: it needs a K_F to scale,
            // the K_F of case 4 (or 3).
            ClaimId::LargerFeedbackSlower | ClaimId::LargerFeedbackSmallerErrors => &[Four],
            ClaimId::Fig48Case2RelativePositionLargest
            | ClaimId::Fig48Case3RelativeAttitudeSmallest => &[One, Two, Three],
            ClaimId::Fig48Case3RelativePositionBelowCase2
            | ClaimId::Fig49TauZSaturationMitigated => &[Two, Three],
            ClaimId::Case4LittleDifferentFromCase1 => &[One, Four],
        }
    }

    /// Whether the claim names spacecraft #1–#9 (Figs. 4.7–4.9).
    pub fn needs_nine(self) -> bool {
        self.subject() == ClaimSubject::Formation
            && !matches!(
                self,
                ClaimId::Fig46Synchronised
                    | ClaimId::Fig46Cases1And2Identical
                    | ClaimId::Fig46Case3LargerMaximum
            )
    }
}

/// One entry of `[claims]`: a claim and the verdict the scenario says the run gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClaimCheck {
    /// The claim.
    pub id: ClaimId,
    /// `true` for `held`, `false` for `not_held`.
    pub held: bool,
}

impl ClaimId {
    /// Why the claim cannot be checked on a scenario whose agents are not its subject.
    pub fn needs_its_subject(self) -> String {
        let (about, needs) = match self.subject() {
            ClaimSubject::Formation => ("spacecraft in formation", "[vehicle]"),
            ClaimSubject::Instantiations => (
                "instantiations of the coordination vector on their own",
                "[virtual_structure]",
            ),
        };
        format!(
            "claim {:?} ({}) is about {about}: it needs {needs}",
            self.key(),
            self.passage()
        )
    }
}

/// `[claims]`: the dissertation's claims the run checks, listed under the verdict the scenario
/// says the run gives.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Claims {
    /// The claims the run upholds (keys such as "fig-4.6-synchronised").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held: Option<At<Vec<At<String>>>>,
    /// The claims the run does not uphold, stated honestly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_held: Option<At<Vec<At<String>>>>,
    #[serde(skip)]
    checks: Vec<ClaimCheck>,
}

impl Claims {
    /// Every claim listed, in the order the file lists them, with its expected verdict.
    pub fn checks(&self) -> &[ClaimCheck] {
        &self.checks
    }

    /// Checks every key: known, listed once, and checkable by the law (`refused` is the law's
    /// reason to take no claims at all, `checkable` its verdict on one); `span` is where
    /// `[claims]` is written.
    pub(crate) fn resolve(
        mut self,
        span: Option<Range<usize>>,
        refused: Option<String>,
        checkable: impl Fn(ClaimId) -> Result<(), String>,
        src: &Source,
    ) -> Result<Self, ScenarioError> {
        let Some(span) = span else {
            return Ok(self);
        };
        if let Some(why) = refused {
            return Err(src.error(span, why));
        }
        let mut checks: Vec<ClaimCheck> = Vec::new();
        for (list, held) in [(&self.held, true), (&self.not_held, false)] {
            for key in list.iter().flat_map(|l| l.iter()) {
                let id = ClaimId::parse(key).ok_or_else(|| {
                    let known: Vec<&str> = ClaimId::ALL.iter().map(|c| c.key()).collect();
                    src.error(
                        key.span(),
                        format!(
                            "unknown claim {:?}: expected one of {}",
                            &**key,
                            known.join(", ")
                        ),
                    )
                })?;
                if checks.iter().any(|c| c.id == id) {
                    return Err(src.error(
                        key.span(),
                        format!(
                            "claim {:?} is listed twice: list each claim once, under `held` or `not_held`",
                            id.key()
                        ),
                    ));
                }
                checkable(id).map_err(|why| src.error(key.span(), why))?;
                checks.push(ClaimCheck { id, held });
            }
        }
        self.checks = checks;
        Ok(self)
    }
}
