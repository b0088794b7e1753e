//! `[virtual_structure]`: information-only agents, each one instantiation of the coordination
//! vector on its own, without a spacecraft — Sec. 4.2.3's illustrative example (Fig. 4.4):
//! r̃̈_Fi + Γ_Gi r̃̇_Fi + K_G r̃_Fi = 0 for K_S = D_S = 0 (`control::virtual_structure::InstantiationAgent`).

use control::virtual_structure::InstantiationGains;

/// The resolved `[virtual_structure]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualStructure {
    /// K_G (> 0), the same for every agent.
    pub goal_stiffness: f64,
    /// Γ_Gi = D_G of each agent (> 0): the gain Fig. 4.4 varies.
    pub goal_damping: Vec<f64>,
    /// K_S (≥ 0).
    pub sync_stiffness: f64,
    /// D_S (≥ 0).
    pub sync_damping: f64,
    /// r̃_Fxi(0) of each agent (r̃_Fy = r̃_Fz = 0, every rate 0).
    pub initial_errors: Vec<f64>,
}

impl VirtualStructure {
    /// The gains of agent `i` (0-based).
    ///
    /// ```
    /// # let text = "name = \"v\"\n[run]\nduration = 1.0\n[virtual_structure]\ngoal_damping = [0.5, 4.0]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "v.toml").unwrap();
    /// let scenario::Agents::Consensus { law: scenario::ConsensusLaw::VirtualStructure(v), .. } = &s.agents else { panic!() };
    /// assert_eq!(v.gains(1).goal_damping, 4.0);
    /// assert_eq!(v.initial_errors, [1.0, 1.0]); // the text's r̃_Fx(0) = 1
    /// ```
    pub fn gains(&self, i: usize) -> InstantiationGains {
        InstantiationGains {
            goal_stiffness: self.goal_stiffness,
            goal_damping: self.goal_damping[i],
            sync_stiffness: self.sync_stiffness,
            sync_damping: self.sync_damping,
        }
    }
}
