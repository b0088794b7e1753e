//! The plot of a `[virtual_structure]` run: Fig. 4.4, r̃_Fx(t) of every instantiation, one curve
//! per Γ_Gi.

use std::path::Path;

use rundata::Sample;
use scenario::VirtualStructure;

use crate::studies::plot_kit::{Line, Panel, color, time_panels};

/// Draws `response.png`; returns the note for the summary's plot list.
pub(crate) fn draw(dir: &Path, name: &str, law: &VirtualStructure, samples: &[Sample]) -> String {
    let lines: Vec<Line> = law
        .goal_damping
        .iter()
        .enumerate()
        .map(|(i, gamma)| {
            let mut points: Vec<(f64, f64)> = samples
                .iter()
                .filter(|s| s.agent.index() == i)
                .filter_map(|s| s.xi.first().map(|x| (s.time, *x)))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Line::solid(format!("Γ_G = {gamma}"), color(i), points)
        })
        .collect();
    let panel = Panel {
        y_label: "r̃_Fx".to_string(),
        lines,
        limits: vec![(0.0, "goal".to_string())],
        marks: Vec::new(),
    };
    let title = format!(
        "{name}: r̃_Fx(t) for different Γ_G, K_G = {}, K_S = D_S = 0 (Fig. 4.4)",
        law.goal_stiffness
    );
    match time_panels(&dir.join("response.png"), &title, &[panel]) {
        Ok(()) => "plots/response.png".to_string(),
        Err(e) => format!("plots/response.png failed: {e}"),
    }
}
