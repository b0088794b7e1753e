//! `plots/timing.png`: the `timing` block drawn, like against like (docs/PROTOCOL.md §9.10).
//! A wall run: per agent, the achieved period (p50, p99, max) against the nominal one; per
//! directed link, the age of its values at use (p50, p99, max) against the delay the scenario
//! injects, all in wall seconds (simulated / time_scale). A stepped run, whose ticks wait for
//! each other and so have no nominal wall period: per agent, the work per tick (wall seconds),
//! with the run's ticks per second in the title.

use std::path::Path;

use plotters::prelude::*;
use wire::Quantiles;

use crate::fonts::FAMILY;
use crate::timing::TimingSummary;

/// A quantile drawn as one series of marks: its legend name, how to read it, its colour.
type Mark = (&'static str, fn(&Quantiles) -> f64, RGBColor);

type PlotResult = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// One row of a panel: a label, its quantiles, and the nominal band beside them.
struct Row {
    label: String,
    q: Quantiles,
    nominal: [f64; 2],
}

/// Draws `timing.png` when the run has agent timing (launched runs).
pub fn timing(path: &Path, summary: &TimingSummary, title: &str) -> PlotResult {
    if summary.clock == "stepped" {
        return stepped(path, summary, title);
    }
    let periods: Vec<Row> = summary
        .agents
        .iter()
        .filter(|a| a.period_s.count > 0)
        .map(|a| Row {
            label: format!("{}", a.agent),
            q: a.period_s,
            nominal: [a.nominal_period_s; 2],
        })
        .collect();
    let ages: Vec<Row> = summary
        .links
        .iter()
        .filter(|l| l.age_s.count > 0)
        .map(|l| Row {
            label: format!("{}→{}", l.from, l.to),
            q: l.age_s,
            nominal: l.injected_delay_wall_s.unwrap_or([0.0, 0.0]),
        })
        .collect();
    let root = BitMapBackend::new(path, (1100, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FAMILY, 22)).map_err(err)?;
    let (top, bottom) = root.split_vertically(360);
    panel(
        &top,
        &periods,
        "agent",
        "period between updates [wall s]",
        "nominal",
    )?;
    panel(
        &bottom,
        &ages,
        "link",
        "message age at use [wall s]",
        "injected delay",
    )?;
    root.present().map_err(err)
}

/// A stepped run: the work per tick of each agent, bars (module doc).
fn stepped(path: &Path, summary: &TimingSummary, title: &str) -> PlotResult {
    let work: Vec<(String, f64)> = summary
        .agents
        .iter()
        .map(|a| (format!("{}", a.agent), a.busy_per_tick_s()))
        .collect();
    let root = BitMapBackend::new(path, (1100, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let title = format!(
        "{title} — stepped: {:.0} ticks per second",
        summary.ticks_per_second
    );
    let root = root.titled(&title, (FAMILY, 22)).map_err(err)?;
    let n = work.len().max(1);
    let top = work.iter().map(|(_, w)| *w).fold(0.0, f64::max).max(1e-9) * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..top)
        .map_err(err)?;
    let step = n.div_ceil(40);
    chart
        .configure_mesh()
        .x_desc("agent")
        .y_desc("work per tick, mean [wall s]")
        .x_labels(n.min(40))
        .x_label_formatter(&|x| {
            let i = x.round();
            if i < 0.0 || (i as usize) >= work.len() || !(i as usize).is_multiple_of(step) {
                String::new()
            } else {
                work[i as usize].0.clone()
            }
        })
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .label_style((FAMILY, 13))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(work.iter().enumerate().map(|(i, (_, w))| {
            Rectangle::new(
                [(i as f64 - 0.4, 0.0), (i as f64 + 0.4, *w)],
                BLUE.mix(0.6).filled(),
            )
        }))
        .map_err(err)?;
    root.present().map_err(err)
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    rows: &[Row],
    x_desc: &str,
    y_desc: &str,
    nominal_label: &str,
) -> PlotResult {
    let n = rows.len().max(1);
    let top = rows
        .iter()
        .map(|r| r.q.max_s.max(r.nominal[1]))
        .fold(0.0, f64::max)
        .max(1e-6)
        * 1.1;
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..top)
        .map_err(err)?;
    // At most 40 labels on the axis; every row still gets its marks.
    let step = n.div_ceil(40);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(n.min(40))
        .x_label_formatter(&|x| {
            let i = x.round();
            if i < 0.0 || (i as usize) >= rows.len() || !(i as usize).is_multiple_of(step) {
                String::new()
            } else {
                rows[i as usize].label.clone()
            }
        })
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style((FAMILY, 13))
        .draw()
        .map_err(err)?;
    let at = |i: usize| i as f64;
    chart
        .draw_series(rows.iter().enumerate().map(|(i, r)| {
            Rectangle::new(
                [
                    (at(i) - 0.4, r.nominal[0]),
                    (at(i) + 0.4, r.nominal[1].max(r.nominal[0] + top * 0.003)),
                ],
                GREEN.mix(0.5).filled(),
            )
        }))
        .map_err(err)?
        .label(nominal_label)
        .legend(|(x, y)| Rectangle::new([(x, y - 4), (x + 18, y + 4)], GREEN.mix(0.5).filled()));
    let marks: [Mark; 3] = [
        ("p50", |q| q.p50_s, BLUE),
        ("p99", |q| q.p99_s, MAGENTA),
        ("max", |q| q.max_s, RED),
    ];
    for (name, value, color) in marks {
        chart
            .draw_series(
                rows.iter()
                    .enumerate()
                    .map(|(i, r)| Circle::new((at(i), value(&r.q)), 4, color.filled())),
            )
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .draw()
        .map_err(err)
}
