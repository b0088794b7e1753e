//! The readable text form of the reports (`flotilla topology` without `--json`).

use std::fmt;

use crate::rate::{Certainty, SpectrumMethod};
use crate::report::{
    Assumptions, DelayReport, DoubleIntegratorGraphReport, GraphReport, LinkReport, RunPrediction,
    SwitchingReport, TopologyReport,
};
use crate::scheme::Scheme;

/// `[a, b, c]` with six significant digits.
fn list(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.6}")).collect();
    format!("[{}]", parts.join(", "))
}

/// `[a, b, c]` in scientific notation, for small differences.
fn list_e(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.3e}")).collect();
    format!("[{}]", parts.join(", "))
}

fn agents_list(ids: &[usize]) -> String {
    let parts: Vec<String> = ids.iter().map(usize::to_string).collect();
    parts.join(", ")
}

fn complex(l: [f64; 2]) -> String {
    if l[1] == 0.0 {
        format!("{:.6}", l[0])
    } else {
        format!("{:.6} {:+.6}i", l[0], l[1])
    }
}

/// The prediction for the law the agents run, indented under "the agents run: …".
fn write_prediction(
    f: &mut fmt::Formatter<'_>,
    p: &RunPrediction,
    initial_disagreement: Option<f64>,
    tolerance: Option<f64>,
) -> fmt::Result {
    match (&p.equilibrium, p.converges, p.equilibrium_at_secs) {
        (Some(x), true, None) => {
            writeln!(f, "  equilibrium {} = {}", p.equilibrium_basis, list(x))?
        }
        (Some(x), true, Some(t)) => writeln!(
            f,
            "  every agent at t = {t} s: {} = {}",
            p.equilibrium_basis,
            list(x)
        )?,
        (_, false, _) => writeln!(f, "  does not converge: no final value to predict")?,
        (None, true, _) => {}
    }
    if let (Some(factor), Some(rate)) = (p.factor, p.rate_per_sec) {
        let bound = p.factor_certainty == Certainty::UpperBound;
        writeln!(
            f,
            "  rate {}{rate:.6} /s (disagreement factor {}{factor:.6} per {} s)",
            if bound { "≥ " } else { "" },
            if bound { "≤ " } else { "" },
            p.factor_period_secs
        )?;
    }
    if let (Some(d0), Some(tol), Some(t)) =
        (initial_disagreement, tolerance, p.time_to_tolerance_secs)
    {
        writeln!(
            f,
            "  time to disagreement {tol:e} from {d0:.6}: ≈ {t:.3} s (asymptotic estimate)"
        )?;
    }
    write_assumptions(f, &p.assumptions, "  ")
}

fn write_assumptions(f: &mut fmt::Formatter<'_>, a: &Assumptions, indent: &str) -> fmt::Result {
    writeln!(f, "{indent}rests on: {}; delays: {}", a.schedule, a.delays)?;
    if !a.ignored.is_empty() {
        writeln!(f, "{indent}ignores: {}", a.ignored.join("; "))?;
    }
    Ok(())
}

fn write_links(f: &mut fmt::Formatter<'_>, agents: usize, links: &[LinkReport]) -> fmt::Result {
    let parts: Vec<String> = links
        .iter()
        .map(|l| format!("{}→{} ({})", l.from, l.to, l.weight))
        .collect();
    writeln!(
        f,
        "{agents} agents, {} links: {}",
        links.len(),
        parts.join(", ")
    )
}

impl fmt::Display for GraphReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_links(f, self.agents, &self.links)?;
        match self.scheme {
            Scheme::Continuous { gamma } => writeln!(f, "scheme: continuous (3.3), γ = {gamma}")?,
            Scheme::Discrete { self_weight } => {
                writeln!(f, "scheme: discrete (3.1), α_ii = {self_weight}")?
            }
            Scheme::DoubleIntegrator { gamma } => {
                writeln!(f, "scheme: double integrator, γ = {gamma}")?
            }
        }
        if !self.has_spanning_tree {
            writeln!(
                f,
                "spanning tree: no — consensus is not reached (Thm 3.3.2/3.3.5)"
            )?;
            return Ok(());
        }
        writeln!(
            f,
            "spanning tree: yes; roots (agents reaching all others): {}",
            agents_list(&self.roots)
        )?;
        if let Some(nu) = &self.nu {
            writeln!(f, "ν = {}", list(nu))?;
        }
        writeln!(f, "the agents run: {}", self.runs)?;
        match (&self.prediction, &self.no_prediction) {
            (Some(p), _) => write_prediction(f, p, self.initial_disagreement, self.tolerance)?,
            (None, Some(why)) => writeln!(f, "  no prediction: {why}")?,
            (None, None) => {}
        }
        if let Some(a) = &self.asynchronous {
            writeln!(
                f,
                "  hyperperiod {} s (the least common multiple of the periods), periodic from {} s",
                a.hyperperiod_secs, a.periodic_from_secs
            )?;
            if let Some(c) = &a.consensus_weights {
                writeln!(f, "  limit weights c = Qᵀπ: {}", list(c))?;
            }
        }
        if let Some(i) = &self.input {
            writeln!(
                f,
                "  common input (3.7): ζ(0) = νᵀξ(0) = {} (Thm 3.3.3); by t = {} s forward Euler \
                 adds h Σ_k u(t_k) = {}, first order in h: the exact ∫u = {}, difference {}",
                list(&i.zeta_0),
                i.end_secs,
                list(&i.sampled_integral),
                list(&i.exact_integral),
                list_e(&i.difference)
            )?;
            writeln!(
                f,
                "  (the continuous law's ζ(t) = ζ(0) + ∫u would be at {})",
                list(&i.predicted_continuous)
            )?;
        }
        if let Some(d) = &self.delay {
            write_delay(f, d)?;
            if let Some(s) = &self.sampled {
                writeln!(
                    f,
                    "without the delay (forward Euler, h = {} s): factor {:.6} per tick, rate {:.6} /s",
                    s.step_secs, s.factor_per_tick, s.rate_per_sec
                )?;
            }
        }
        let other = matches!(self.scheme, Scheme::Continuous { .. })
            || self.asynchronous.is_some()
            || self.delay.is_some();
        if let (true, Some(rate), Some(l)) = (other, self.convergence_rate, self.slowest_eigenvalue)
        {
            let at_least = match self.convergence_rate_certainty {
                Some(Certainty::LowerBound) => "≥ ",
                _ => "",
            };
            match self.scheme {
                Scheme::Discrete { .. } => writeln!(
                    f,
                    "not what the agents run — {}, synchronous: rate {at_least}{rate:.6} /s (SLEM of D: {}{:.6}, eigenvalue {})",
                    self.assumptions.model,
                    if at_least.is_empty() { "" } else { "≤ " },
                    self.slem.unwrap_or(f64::NAN),
                    complex(l)
                )?,
                _ => writeln!(
                    f,
                    "not what the agents run — {}: rate {at_least}{rate:.6} /s (slowest eigenvalue of γC found: {})",
                    self.assumptions.model,
                    complex(l)
                )?,
            }
        }
        if self.convergence_rate_certainty == Some(Certainty::LowerBound) {
            writeln!(
                f,
                "  (a bound: the eigenvalues found nearest zero could not be certified to \
                 include the slowest one)"
            )?;
        }
        match (self.spectrum_method, self.eigenvalues_complete) {
            (_, true) => {}
            (SpectrumMethod::Sparse, false) => writeln!(
                f,
                "spectrum: sparse, the {} eigenvalues nearest {} by shift-invert Arnoldi",
                self.eigenvalues.len(),
                match self.scheme {
                    Scheme::Discrete { .. } => "1 of D",
                    _ => "zero of γC",
                }
            )?,
            (SpectrumMethod::Dense, false) => {}
        }
        Ok(())
    }
}

fn write_delay(f: &mut fmt::Formatter<'_>, d: &DelayReport) -> fmt::Result {
    writeln!(
        f,
        "link delay of {} ticks ({} s), hγ = {}:",
        d.delay_ticks, d.delay_secs, d.gain_per_tick
    )?;
    for (name, law) in [
        ("neighbours delayed", &d.neighbours_delayed),
        ("self delayed", &d.self_delayed),
    ] {
        write!(
            f,
            "  {name}: {}",
            if law.converges {
                "converges"
            } else {
                "does not converge"
            }
        )?;
        if let (Some(factor), Some(rate)) = (law.factor_per_tick, law.rate_per_sec) {
            write!(f, ", factor {factor:.6} per tick, rate {rate:.6} /s")?;
        }
        if let Some(p) = law.predicted.as_ref().filter(|_| law.converges) {
            write!(f, "; equilibrium {}", list(p))?;
        }
        if law.run_by_agents {
            write!(f, " — the law the agents run")?;
        }
        writeln!(f)?;
    }
    writeln!(
        f,
        "  both: links skipped while k < d, so ξ[k] = ξ(0) for k ≤ d; the neighbour-delayed \
         limit depends on this start"
    )?;
    if let Some(margin) = d.self_delayed_gain_margin {
        write!(
            f,
            "  self-delayed margins: converges iff hγ < {margin:.6} at this delay"
        )?;
        match d.self_delayed_largest_delay_ticks {
            Some(ticks) => write!(f, "; at this hγ up to {ticks} ticks")?,
            None => write!(f, "; at this hγ not even without delay")?,
        }
        if let Some(tau) = d.self_delayed_continuous_margin_secs {
            write!(
                f,
                "; continuous law τ* = {tau:.6} s ({})",
                d.self_delayed_continuous_margin_basis
            )?;
        }
        writeln!(f)?;
    }
    Ok(())
}

impl fmt::Display for DoubleIntegratorGraphReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_links(f, self.agents, &self.links)?;
        let gamma = match self.scheme {
            Scheme::DoubleIntegrator { gamma } => gamma,
            _ => f64::NAN,
        };
        writeln!(f, "scheme: double integrator, γ = {gamma}")?;
        match self.has_spanning_tree {
            true => writeln!(
                f,
                "spanning tree: yes; roots (agents reaching all others): {}",
                agents_list(&self.roots)
            )?,
            false => writeln!(f, "spanning tree: no — no γ reaches consensus")?,
        }
        writeln!(f, "the agents run: {}", self.runs)?;
        let (Some(p), Some(d)) = (&self.prediction, &self.analysis) else {
            if let Some(why) = &self.no_prediction {
                writeln!(f, "  no prediction: {why}")?;
            }
            return Ok(());
        };
        match (p.converges, d.sampled_range) {
            (true, Some([low, high])) => writeln!(
                f,
                "  converges: γ = {gamma} is inside the sampled range {low:.6} < γ < {high:.6} at h = {} s",
                d.step_secs
            )?,
            (false, Some([low, high])) => writeln!(
                f,
                "  does not converge: γ = {gamma} is outside the sampled range {low:.6} < γ < {high:.6} at h = {} s",
                d.step_secs
            )?,
            (_, None) => writeln!(
                f,
                "  does not converge: no γ reaches consensus at h = {} s",
                d.step_secs
            )?,
        }
        if let (Some(factor), Some(rate)) = (p.factor, p.rate_per_sec) {
            writeln!(
                f,
                "  rate {rate:.6} /s (disagreement factor {factor:.6} per {} s)",
                p.factor_period_secs
            )?;
        }
        write_assumptions(f, &p.assumptions, "  ")?;
        if let Some(threshold) = d.continuous_threshold {
            write!(
                f,
                "the continuous law: consensus iff γ > γ* = {threshold:.6}"
            )?;
            if let Some(l) = d.threshold_eigenvalue {
                write!(f, " (set by the Laplacian eigenvalue {})", complex(l))?;
            }
            write!(
                f,
                "; at γ = {gamma} {}",
                match d.continuous_converges {
                    true => "it reaches consensus",
                    false => "it diverges",
                }
            )?;
            if let Some(rate) = d.continuous_rate {
                write!(f, ", rate {rate:.6} /s")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

impl fmt::Display for SwitchingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} agents, {} graphs", self.agents, self.graphs.len())?;
        for (k, g) in self.graphs.iter().enumerate() {
            match g.has_spanning_tree {
                true => writeln!(
                    f,
                    "  graph {}: spanning tree, roots {}",
                    k + 1,
                    agents_list(&g.roots)
                )?,
                false => writeln!(f, "  graph {}: no spanning tree", k + 1)?,
            }
        }
        match self.has_spanning_tree {
            true => writeln!(
                f,
                "union: spanning tree, roots {}",
                agents_list(&self.roots)
            )?,
            false => writeln!(
                f,
                "union: no spanning tree — consensus cannot be reached (Thm 3.4.1/3.4.2)"
            )?,
        }
        if let Some(leader) = self.leader {
            writeln!(
                f,
                "leader: agent {leader} (no incoming link in any graph); every agent converges to its ξ(0)"
            )?;
        }
        if let Some(p) = &self.predicted {
            writeln!(f, "predicted equilibrium = {}", list(p))?;
            if let Some(a) = &self.assumptions {
                write_assumptions(f, a, "  ")?;
            }
        }
        if let Some(w) = &self.windows {
            write!(
                f,
                "schedule: {} windows whose union has a spanning tree",
                w.window_count
            )?;
            if let (Some(len), Some(at)) = (w.longest_window_secs, w.longest_window_start_secs) {
                write!(f, ", longest {len:.3} s (from {at:.3} s)")?;
            }
            writeln!(f)?;
            if let Some(at) = w.tail_start_secs {
                writeln!(
                    f,
                    "  the last {:.3} s (from {at:.3} s) do not complete a spanning tree",
                    w.tail_secs
                )?;
            }
            writeln!(
                f,
                "  spanning tree frequently enough (heuristic: a complete window, and a tail no \
                 longer than the longest window — not the theorems' condition, which no finite \
                 run can show): {}",
                if w.frequently_enough { "yes" } else { "no" }
            )?;
        }
        Ok(())
    }
}

impl fmt::Display for TopologyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fixed(r) => r.fmt(f),
            Self::Switching(r) => r.fmt(f),
            Self::DoubleIntegrator(r) => r.fmt(f),
        }
    }
}
