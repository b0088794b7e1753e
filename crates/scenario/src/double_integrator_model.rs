//! `[double_integrator]`: information-only agents running double-integrator consensus,
//! ξ̇ᵢ = ζᵢ, ζ̇ᵢ = −Σⱼ aᵢⱼ[(ξᵢ − ξⱼ) + γ(ζᵢ − ζⱼ)] (`control::double_integrator`), sampled at
//! each agent's own step.

/// The resolved `[double_integrator]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct DoubleIntegrator {
    /// The velocity gain γ > 0.
    pub gamma: f64,
    /// ξᵢ(0) per agent; every row has the same length p ≥ 1.
    pub initial: Vec<Vec<f64>>,
    /// ζᵢ(0) per agent, rows of the same length p (zeros by default).
    pub initial_rates: Vec<Vec<f64>>,
}

impl DoubleIntegrator {
    /// Dimension p of each position ξᵢ (an agent publishes `[ξᵢ, ζᵢ]`, 2p numbers).
    ///
    /// ```
    /// # let text = "name = \"d\"\n[run]\nduration = 1.0\n[double_integrator]\ninitial = [[0.0, 1.0], [1.0, 0.0]]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "d.toml").unwrap();
    /// let scenario::Agents::Consensus { law: scenario::ConsensusLaw::DoubleIntegrator(d), .. } = &s.agents else { panic!() };
    /// assert_eq!(d.components(), 2);
    /// assert_eq!(d.initial_rates, vec![vec![0.0, 0.0]; 2]);
    /// ```
    pub fn components(&self) -> usize {
        self.initial.first().map_or(0, Vec::len)
    }
}
