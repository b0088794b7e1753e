//! The readable text form of the reports (`flotilla topology` without `--json`).

use std::fmt;

use crate::rate::{Certainty, SpectrumMethod};
use crate::report::{
    DelayReport, DoubleIntegratorReport, GraphReport, Scheme, SwitchingReport, TopologyReport,
};

/// `[a, b, c]` with six significant digits.
fn list(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.6}")).collect();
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

impl fmt::Display for GraphReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let links: Vec<String> = self
            .links
            .iter()
            .map(|l| format!("{}→{} ({})", l.from, l.to, l.weight))
            .collect();
        writeln!(
            f,
            "{} agents, {} links: {}",
            self.agents,
            self.links.len(),
            links.join(", ")
        )?;
        match self.scheme {
            Scheme::Continuous { gamma } => writeln!(f, "scheme: continuous (3.3), γ = {gamma}")?,
            Scheme::Discrete { self_weight } => {
                writeln!(f, "scheme: discrete (3.1), α_ii = {self_weight}")?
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
        if let Some(p) = &self.predicted {
            writeln!(f, "predicted equilibrium νᵀξ(0) = {}", list(p))?;
        }
        if let (Some(rate), Some(l)) = (self.convergence_rate, self.slowest_eigenvalue) {
            let at_least = match self.convergence_rate_certainty {
                Some(Certainty::LowerBound) => "≥ ",
                _ => "",
            };
            match self.scheme {
                Scheme::Continuous { .. } => writeln!(
                    f,
                    "convergence rate: {at_least}{rate:.6} /s (slowest eigenvalue of γC found: {})",
                    complex(l)
                )?,
                Scheme::Discrete { .. } => writeln!(
                    f,
                    "convergence rate: {at_least}{rate:.6} /s (SLEM of D: {}{:.6}, eigenvalue {})",
                    if at_least.is_empty() { "" } else { "≤ " },
                    self.slem.unwrap_or(f64::NAN),
                    complex(l)
                )?,
            }
            if !at_least.is_empty() {
                writeln!(
                    f,
                    "  (a bound: the eigenvalues found nearest zero could not be certified to \
                     include the slowest one)"
                )?;
            }
        }
        if let Some(s) = &self.sampled {
            let at_most = match s.factor_certainty {
                Certainty::UpperBound => "≤ ",
                _ => "",
            };
            writeln!(
                f,
                "sampled law (forward Euler, h = {} s): factor {at_most}{:.6} per tick, rate {}{:.6} /s",
                s.step_secs,
                s.factor_per_tick,
                if at_most.is_empty() { "" } else { "≥ " },
                s.rate_per_sec
            )?;
        }
        match (self.spectrum_method, self.eigenvalues_complete) {
            (_, true) => {}
            (SpectrumMethod::Sparse, false) => writeln!(
                f,
                "spectrum: sparse, the {} eigenvalues nearest {} by shift-invert Arnoldi",
                self.eigenvalues.len(),
                match self.scheme {
                    Scheme::Continuous { .. } => "zero of γC",
                    Scheme::Discrete { .. } => "1 of D",
                }
            )?,
            (SpectrumMethod::Dense, false) => {}
        }
        if let (Some(d0), Some(tol), Some(t)) = (
            self.initial_disagreement,
            self.tolerance,
            self.time_to_tolerance_secs,
        ) {
            writeln!(
                f,
                "time to disagreement {tol:e} from {d0:.6}: ≈ {t:.3} s (asymptotic estimate)"
            )?;
        }
        if let Some(d) = &self.double_integrator {
            write_double_integrator(f, d)?;
        }
        if let Some(d) = &self.delay {
            write_delay(f, d)?;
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
        if let Some(p) = &law.predicted {
            write!(f, "; equilibrium {}", list(p))?;
        }
        writeln!(f)?;
    }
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
            write!(f, "; continuous law τ* = {tau:.6} s")?;
        }
        writeln!(f)?;
    }
    Ok(())
}

fn write_double_integrator(f: &mut fmt::Formatter<'_>, d: &DoubleIntegratorReport) -> fmt::Result {
    let Some(threshold) = d.continuous_threshold else {
        return writeln!(
            f,
            "double integrator: no spanning tree, no γ reaches consensus"
        );
    };
    write!(f, "double integrator: consensus iff γ > {threshold:.6} (γ*")?;
    if let Some(l) = d.threshold_eigenvalue {
        write!(f, ", set by the Laplacian eigenvalue {}", complex(l))?;
    }
    writeln!(f, ")")?;
    match d.sampled_range {
        Some([low, high]) => writeln!(
            f,
            "  sampled at h = {} s: consensus iff {low:.6} < γ < {high:.6}",
            d.step_secs
        )?,
        None => writeln!(
            f,
            "  sampled at h = {} s: no γ reaches consensus",
            d.step_secs
        )?,
    }
    if let Some(gamma) = d.gamma {
        let verdict = |converges: Option<bool>| match converges {
            Some(true) => "reaches consensus",
            _ => "diverges",
        };
        writeln!(
            f,
            "  at γ = {gamma}: continuous law {} (rate {:.6} /s); sampled law {} (factor {:.6} per tick, rate {:.6} /s)",
            verdict(d.continuous_converges),
            d.continuous_rate.unwrap_or(f64::NAN),
            verdict(d.sampled_converges),
            d.sampled_factor_per_tick.unwrap_or(f64::NAN),
            d.sampled_rate_per_sec.unwrap_or(f64::NAN),
        )?;
    }
    Ok(())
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
            match w.frequently_enough {
                true => writeln!(f, "  spanning tree frequently enough: yes")?,
                false => writeln!(f, "  spanning tree frequently enough: no")?,
            }
        }
        Ok(())
    }
}

impl fmt::Display for TopologyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fixed(r) => r.fmt(f),
            Self::Switching(r) => r.fmt(f),
        }
    }
}
