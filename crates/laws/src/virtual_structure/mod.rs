//! `[virtual_structure]`: information-only agents, each one instantiation of the coordination
//! vector on its own, without a spacecraft — Sec. 4.2.3's illustrative example (Fig. 4.4):
//! r̃̈_Fi + Γ_Gi r̃̇_Fi + K_G r̃_Fi = 0 for K_S = D_S = 0
//! (`control::virtual_structure::InstantiationAgent`), with the text's claims about Fig. 4.4.

mod claims;

pub use claims::SETTLED_FRACTION;

use control::law::Law;
use control::virtual_structure::{INSTANTIATION_STATE_LEN, InstantiationAgent, InstantiationGains};
use rules::{Resumed, Schedule};
use rundata::Figure;
use rundata::figure::{Line, Panel, color};
use scenario::{
    At, ClaimId, ClaimSubject, Finite, Measures, NonNegative, OneOrList, Positive, ScenarioError,
    Source,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::information::{self, Predictions};
use crate::{Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory};

/// The tables of an instantiation scenario: `[virtual_structure]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct VirtualStructureLaw {
    /// Information-only agents, each one instantiation of the coordination vector on its own
    /// (Sec. 4.2.3, Fig. 4.4).
    pub virtual_structure: At<VirtualStructure>,
}

/// `[virtual_structure]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VirtualStructure {
    /// K_G of (4.9), a number times I, the same for every agent.
    #[serde(default = "one")]
    pub goal_stiffness: Positive,
    /// Γ_Gi = D_G of (4.9) of one agent: one per agent, the gain Fig. 4.4 varies.
    pub goal_damping: At<Vec<Positive>>,
    /// K_S of (4.9), a number times I.
    #[serde(default)]
    pub sync_stiffness: NonNegative,
    /// D_S of (4.9), a number times I.
    #[serde(default)]
    pub sync_damping: NonNegative,
    /// r̃_Fx(0) of an agent: one number for all, or one per agent (default 1, the text's).
    #[serde(default = "unit_error")]
    pub initial_errors: At<OneOrList<Finite>>,
}

fn one() -> Positive {
    Positive::known(1.0)
}

fn unit_error() -> At<OneOrList<Finite>> {
    At::unwritten(OneOrList::One(Finite::known(1.0)))
}

impl VirtualStructure {
    /// Γ_Gi of each agent, in order.
    pub fn goal_damping(&self) -> impl Iterator<Item = f64> + '_ {
        self.goal_damping.iter().map(|g| g.get())
    }

    /// r̃_Fx(0) of agent `i` (0-based).
    pub fn initial_error(&self, i: usize) -> f64 {
        match &*self.initial_errors {
            OneOrList::One(x) => x.get(),
            OneOrList::List(list) => list.get(i).map_or(1.0, |x| x.get()),
        }
    }

    /// The gains of agent `i` (0-based).
    pub fn gains(&self, i: usize) -> InstantiationGains {
        InstantiationGains {
            goal_stiffness: self.goal_stiffness.get(),
            goal_damping: self.goal_damping.get(i).map_or(1.0, |g| g.get()),
            sync_stiffness: self.sync_stiffness.get(),
            sync_damping: self.sync_damping.get(),
        }
    }
}

impl Tables for VirtualStructureLaw {
    const TABLES: &'static [&'static str] = &["virtual_structure"];

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let v = &self.virtual_structure;
        let n = scenario.topology.agents();
        if v.goal_damping.len() != n {
            return Err(src.error(
                v.goal_damping.span(),
                format!(
                    "goal_damping has {} entries but the topology has {n} agents: give one Γ_Gi per agent",
                    v.goal_damping.len()
                ),
            ));
        }
        if let OneOrList::List(list) = &*v.initial_errors
            && list.len() != n
        {
            return Err(src.error(
                v.initial_errors.span(),
                format!(
                    "initial_errors has {} entries but the topology has {n} agents: give one r̃_Fx(0) per agent, or one number for all",
                    list.len()
                ),
            ));
        }
        Ok(self.clone())
    }
}

impl LawSpec for VirtualStructureLaw {
    fn name(&self) -> &'static str {
        "coordination-vector instantiations (4.8)–(4.11)"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.virtual_structure.goal_damping.len())
    }

    fn measures(&self) -> Measures {
        Measures::Information
    }

    fn check_claim(&self, id: ClaimId) -> Result<(), String> {
        let v = &self.virtual_structure;
        if id.subject() != ClaimSubject::Instantiations {
            return Err(id.needs_its_subject());
        }
        if v.sync_stiffness.get() != 0.0 || v.sync_damping.get() != 0.0 {
            return Err(format!(
                "claim {:?} ({}) is about r̃̈ + Γ_Gi r̃̇ + K_G r̃ = 0, the example with K_S = D_S = 0: set sync_stiffness and sync_damping to 0",
                id.key(),
                id.passage()
            ));
        }
        if v.goal_damping.len() < 3 {
            return Err(format!(
                "claim {:?} ({}) compares responses for different Γ_Gi: give at least three agents, this scenario has {}",
                id.key(),
                id.passage(),
                v.goal_damping.len()
            ));
        }
        Ok(())
    }

    fn processes(&self) -> Processes {
        Processes::Agents {
            state_len: INSTANTIATION_STATE_LEN,
        }
    }

    fn build(
        &self,
        _: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let i = agent.index();
        let v = &self.virtual_structure;
        let gains = v.gains(i);
        match resumed {
            None => Ok(Box::new(InstantiationAgent::new(
                [v.initial_error(i), 0.0, 0.0],
                gains,
            ))),
            Some(r) => InstantiationAgent::from_state(r.xi, gains)
                .map(|a| Box::new(a) as Box<dyn Law>)
                .ok_or_else(|| {
                    LawError::Resume(format!(
                        "[r_F, v_F] has 6 components, the resume state has {}",
                        r.xi.len()
                    ))
                }),
        }
    }

    fn compared(&self) -> Compared {
        Compared::Xi
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let v = &self.virtual_structure;
        let mut report = LawReport::default();
        information::report(run, &Predictions::default(), &mut report);
        report.figures.push(response(&run.scenario.name, v, run));
        let checks: Vec<_> = run.scenario.claims.checks().to_vec();
        report.listed_claims(claims::evaluate(v, &checks, run.samples));
        report
    }

    fn theory<'a>(&'a self, _: &'a Scenario) -> Theory<'a> {
        Theory::None(
            "each agent is one instantiation of the coordination vector, (4.8)–(4.11); chapter 3's consensus analysis does not describe it (its claims, Fig. 4.4, are checked on the run)".into(),
        )
    }
}

/// Fig. 4.4: r̃_Fx(t) of every instantiation, one curve per Γ_Gi.
fn response(name: &str, law: &VirtualStructure, run: &RunView<'_>) -> Figure {
    let lines: Vec<Line> = law
        .goal_damping()
        .enumerate()
        .map(|(i, gamma)| {
            let mut points: Vec<(f64, f64)> = run
                .samples
                .iter()
                .filter(|s| s.agent.index() == i)
                .filter_map(|s| s.xi.first().map(|x| (s.time, *x)))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Line::solid(format!("Γ_G = {gamma}"), color(i), points)
        })
        .collect();
    Figure::TimePanels {
        file: "response.png".into(),
        title: format!(
            "{name}: r̃_Fx(t) for different Γ_G, K_G = {}, K_S = D_S = 0 (Fig. 4.4)",
            law.goal_stiffness.get()
        ),
        panels: vec![Panel {
            y_label: "r̃_Fx".into(),
            lines,
            limits: vec![(0.0, "goal".into())],
            ..Panel::default()
        }],
    }
}
