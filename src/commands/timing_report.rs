//! The `timing` and `reference` blocks of a summary on the terminal.

use record::{Summary, TimingSummary};
use wire::Quantiles;

use crate::exit::Failure;
use crate::out::say;

/// At most this many agents get a line of their own.
const AGENT_LINES: usize = 12;

fn ms(secs: f64) -> String {
    format!("{:.2}", secs * 1e3)
}

fn spread(q: &Quantiles) -> String {
    format!("{}/{}/{} ms", ms(q.p50_s), ms(q.p99_s), ms(q.max_s))
}

fn percent(share: f64) -> String {
    format!("{:.3} %", share * 100.0)
}

/// Prints the timing block, then — for a launched wall run — the deviation from the reference.
pub fn print(summary: &Summary) -> Result<(), Failure> {
    let t: &TimingSummary = &summary.timing;
    say!(
        "  timing ({} clock): {} ticks in {:.2} s wall, {:.1} ticks per second",
        t.clock,
        t.ticks,
        t.wall_seconds,
        t.ticks_per_second
    )?;
    if let (Some(late), Some(missed)) = (t.late_or_missed_share, t.missed_share) {
        say!(
            "    updates late or missed: {} (missed {})",
            percent(late),
            percent(missed)
        )?;
    }
    if let Some(behind) = t.behind.filter(record::Behind::is_behind) {
        say!("    behind: {}", behind.advice())?;
    }
    if let Some(s) = t.slowest_tick {
        say!(
            "    slowest tick: {} (agent {} worked {} ms in it)",
            s.tick,
            s.agent,
            ms(s.busy_s)
        )?;
    }
    // Like with like (docs/PROTOCOL.md §9.10): a stepped run's ticks wait for each other, so
    // its wall periods say nothing against the simulated ones; it shows the work per tick.
    let stepped = t.clock == "stepped";
    if let Some(first) = t.agents.first() {
        if stepped {
            say!("    agent   due  done  work per tick (wall, mean)")?;
        } else {
            say!(
                "    agent   due  done  late  missed  period p50/p99/max (nominal {} ms wall)",
                ms(first.nominal_period_s)
            )?;
        }
    }
    for a in t.agents.iter().take(AGENT_LINES) {
        if stepped {
            say!(
                "    {:>5} {:>5} {:>5}  {} ms",
                a.agent.get(),
                a.updates.due,
                a.updates.done,
                ms(a.busy_per_tick_s())
            )?;
        } else {
            say!(
                "    {:>5} {:>5} {:>5} {:>5} {:>7}  {}",
                a.agent.get(),
                a.updates.due,
                a.updates.done,
                a.updates.late,
                a.updates.missed,
                spread(&a.period_s)
            )?;
        }
    }
    if t.agents.len() > AGENT_LINES {
        say!(
            "    … {} more agents in summary.json",
            t.agents.len() - AGENT_LINES
        )?;
    }
    if let Some(worst) = t
        .links
        .iter()
        .filter(|_| !stepped)
        .max_by(|a, b| a.age_s.max_s.total_cmp(&b.age_s.max_s))
    {
        let median = t.links.iter().map(|l| l.age_s.p50_s).fold(0.0, f64::max);
        let injected = worst
            .injected_delay_wall_s
            .unwrap_or(worst.injected_delay_s);
        say!(
            "    message age at use (wall): largest p50 {} ms; oldest {} ms on link {}→{} (p99 {} ms), injected delay there {}–{} ms wall",
            ms(median),
            ms(worst.age_s.max_s),
            worst.from,
            worst.to,
            ms(worst.age_s.p99_s),
            ms(injected[0]),
            ms(injected[1])
        )?;
    }
    if let Some(r) = &summary.reference {
        let worst = r
            .agents
            .iter()
            .max_by(|a, b| a.largest.total_cmp(&b.largest));
        let unit = if r.compared == "position" { " m" } else { "" };
        match worst {
            Some(w) => say!(
                "  beside the reference: largest {} deviation {:.3e}{unit} (agent {} at {:.1} s) over {} rows",
                r.compared,
                r.largest,
                w.agent,
                w.at_time,
                r.compared_rows
            )?,
            None => say!("  beside the reference: no row recorded by both")?,
        }
    }
    Ok(())
}
