//! The readable text form of the reports (`flotilla topology` without `--json`).

use std::fmt;

use crate::report::{GraphReport, Scheme, SwitchingReport, TopologyReport};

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
            match self.scheme {
                Scheme::Continuous { .. } => writeln!(
                    f,
                    "convergence rate: {rate:.6} /s (slowest eigenvalue of γC: {})",
                    complex(l)
                )?,
                Scheme::Discrete { .. } => writeln!(
                    f,
                    "convergence rate: {rate:.6} /s (SLEM of D: {:.6}, eigenvalue {})",
                    self.slem.unwrap_or(f64::NAN),
                    complex(l)
                )?,
            }
        }
        if let Some(s) = &self.sampled {
            writeln!(
                f,
                "sampled law (forward Euler, h = {} s): factor {:.6} per tick, rate {:.6} /s",
                s.step_secs, s.factor_per_tick, s.rate_per_sec
            )?;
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
