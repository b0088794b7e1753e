//! `flotilla bench`: Flotilla beside a bare-Zenoh baseline on this machine (docs/PERFORMANCE.md).
//!
//! Every figure is measured here, in one invocation: the stepped consensus ring against bare
//! Zenoh clients doing the same message pattern (same router, one process per agent, the same
//! payload size, publish then wait for every ring neighbour's value of the same round); the
//! CPU of a wall ring at 20 Hz against the baseline's; resident memory, proportional share,
//! private memory and threads per process; an agent's memory after a short and after a long
//! run; the default scenario's bytes per agent per simulated second against 38·B·L
//! (Sec. 4.2.2); kill-detection latency; start-up. It prints a table and writes `bench.json`
//! and `bench.png`. It reports; it never fails on a time.

mod procs;
mod runs;

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde_json::json;

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::out::say;
use procs::{FINE_SAMPLING, ROUTINE_SAMPLING};
use runs::{BaselineRing, Launched};

/// The options of `flotilla bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Ring sizes of the stepped comparison.
    #[arg(long, value_delimiter = ',', default_values_t = [2u32, 10, 50, 100])]
    pub agents: Vec<u32>,
    /// Rounds (ticks) per stepped ring.
    #[arg(long, default_value_t = 2000)]
    pub ticks: u64,
    /// Runs of each stepped ring, Flotilla's and the baseline's in turn; the table gives the
    /// median of each (a 2-core machine varies by about ten per cent from run to run).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Agents of the wall ring (20 Hz) whose CPU is compared.
    #[arg(long, default_value_t = 100)]
    pub wall_agents: u32,
    /// Wall seconds the wall ring runs.
    #[arg(long, default_value_t = 10.0)]
    pub wall_seconds: f64,
    /// Ticks of the long run whose agent memory is compared with a 1,000-tick run's.
    #[arg(long, default_value_t = 100_000)]
    pub long_ticks: u64,
    /// Skip the default scenario (its bytes per agent per second).
    #[arg(long)]
    pub skip_default: bool,
    /// Where to write bench.json, bench.png and the runs (default: runs/bench-<timestamp>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The options of the baseline's peer process (started by `flotilla bench`).
#[derive(Debug, clap::Args)]
pub struct BenchPeerArgs {
    /// The router endpoint.
    #[arg(long)]
    pub router: String,
    /// This peer, 1…N.
    #[arg(long)]
    pub id: u32,
    /// The ring's size N.
    #[arg(long)]
    pub agents: u32,
    /// Rounds to run.
    #[arg(long)]
    pub rounds: u64,
    /// Bytes per publication.
    #[arg(long)]
    pub payload_bytes: usize,
    /// Publish every this many milliseconds without waiting (wall); stepped without it.
    #[arg(long)]
    pub period_ms: Option<f64>,
}

/// Bits per number in Sec. 4.2.2's bandwidth estimate 38·B·L.
const BITS_PER_NUMBER: f64 = 64.0;
/// Updates per second in that estimate (L = 2 Hz: a 0.5 s period).
const UPDATES_PER_SECOND: f64 = 2.0;

/// Ticks of the short run whose agent memory the long run's (`--long-ticks`) is set against.
const MEMORY_SHORT_TICKS: u64 = 1000;

/// Runs one baseline peer and prints its report as one JSON line.
pub fn run_peer(args: &BenchPeerArgs) -> Result<Outcome, Failure> {
    let peer = transport::bare::BarePeer {
        id: args.id,
        agents: args.agents,
        rounds: args.rounds,
        payload_bytes: args.payload_bytes,
        pace: match args.period_ms {
            None => transport::bare::BarePace::Stepped,
            Some(ms) => transport::bare::BarePace::Wall {
                period: std::time::Duration::from_secs_f64(ms / 1e3),
            },
        },
    };
    let report = crate::connect::small_runtime()?
        .block_on(transport::bare::run_bare_peer(
            std::slice::from_ref(&args.router),
            &peer,
        ))
        .context("the bench peer failed")
        .or_runtime()?;
    say!(
        "{}",
        json!({"id": args.id, "ready_s": report.ready_s, "run_s": report.run_s, "rounds": report.rounds})
    )?;
    Ok(Outcome::Done)
}

/// A stepped (or wall) consensus ring of `agents` on law (3.3), `ticks` ticks of 0.01 s (wall:
/// 0.05 s, 20 Hz), recording only the first and last tick.
fn ring_scenario(name: &str, agents: u32, ticks: u64, wall: bool) -> String {
    let initial: Vec<String> = (1..=agents).map(|i| format!("{i}.0")).collect();
    let (mode, dt) = if wall {
        ("mode = \"wall\"\ntime_scale = 1.0", 0.05)
    } else {
        ("mode = \"stepped\"", 0.01)
    };
    format!(
        "name = \"{name}\"\n[run]\n{mode}\ndt = {dt}\nduration = {}\nseed = 1\n[topology]\nkind = \"bidirectional-ring\"\nagents = {agents}\n[consensus]\nscheme = \"continuous\"\ngamma = 1.0\ninitial = [{}]\n[record]\nevery = {ticks}\n",
        ticks as f64 * dt,
        initial.join(", ")
    )
}

/// The size of the `State` frame a ring agent publishes (one component), for the baseline.
fn state_frame_bytes(name: &str, agents: u32) -> usize {
    let run_id = format!("{name}-20261217T000000Z-0000");
    let header =
        wire::Header::new(run_id, wire::Sender::Agent(agents), 1000, 10.0).sent_at(1 << 24);
    wire::encode(&wire::Message::State {
        header,
        xi: vec![0.5],
    })
    .len()
}

/// One stepped ring size: the medians of its runs, every run's rate, and the processes of the
/// last run of each side.
struct Stepped {
    agents: u32,
    flotilla_per_s: f64,
    baseline_per_s: f64,
    flotilla_runs: Vec<f64>,
    baseline_runs: Vec<f64>,
    payload_bytes: usize,
    flotilla: Launched,
    base: runs::Baseline,
}

/// The median of `values` (the mean of the middle two for an even count; NaN when empty).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0,
    }
}

/// Progress on stderr: the bench takes minutes.
fn progress(what: &str) {
    eprintln!("bench: {what}");
}

/// Runs the bench.
pub fn run(args: &BenchArgs) -> Result<Outcome, Failure> {
    if args.agents.iter().any(|&n| n < 2) || args.wall_agents < 2 {
        return Err(anyhow::anyhow!("a ring needs at least 2 agents")).or_usage();
    }
    let dir = match &args.out {
        Some(dir) => dir.clone(),
        None => PathBuf::from("runs").join(format!(
            "bench-{}",
            jiff::Timestamp::now().strftime("%Y%m%dT%H%M%SZ")
        )),
    };
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .or_usage()?;
    let rows = measure(args, &dir).or_runtime()?;
    print_table(&rows)?;
    say!(
        "bench.json, bench.png and every run are in {}",
        dir.display()
    )?;
    Ok(Outcome::Done)
}

fn measure(args: &BenchArgs, dir: &Path) -> anyhow::Result<Vec<Row>> {
    let mut stepped = Vec::new();
    let mut rows = Vec::new();
    for &n in &args.agents {
        // The run id is in every frame: size the baseline's payload by a run's own name.
        let payload_bytes = state_frame_bytes(&format!("ring-{n}-1"), n);
        let mut flotilla_rates = Vec::new();
        let mut baseline_rates = Vec::new();
        let mut last = None;
        for run in 1..=args.repeat {
            let name = format!("ring-{n}-{run}");
            progress(&format!(
                "stepped ring of {n}, {} ticks, run {run} of {}: Flotilla",
                args.ticks, args.repeat
            ));
            let flotilla = runs::launch(
                dir,
                &name,
                Some(&ring_scenario(&name, n, args.ticks, false)),
                ROUTINE_SAMPLING,
            )?;
            flotilla_rates.push(
                flotilla
                    .number(&["timing", "ticks_per_second"])
                    .context("summary.json has no timing.ticks_per_second")?,
            );
            progress(&format!("stepped ring of {n}, run {run}: bare Zenoh"));
            let base_dir = dir.join(format!("baseline-{n}-{run}"));
            std::fs::create_dir_all(&base_dir)?;
            let base = runs::baseline(
                &base_dir,
                BaselineRing {
                    agents: n,
                    rounds: args.ticks,
                    payload_bytes,
                    period_ms: None,
                },
            )?;
            baseline_rates.push(base.rounds_per_s);
            last = Some((flotilla, base));
        }
        let Some((flotilla, base)) = last else {
            anyhow::bail!("no stepped run was made");
        };
        let per_s = median(&flotilla_rates);
        let base_per_s = median(&baseline_rates);
        rows.push(row(
            &format!("stepped ring, {} ticks, N = {n} [ticks/s]", args.ticks),
            per_s,
            base_per_s,
        ));
        rows.push(row(
            &format!("  N = {n}: start-up and teardown [s]"),
            flotilla.elapsed_s - flotilla.number(&["timing", "wall_seconds"]).unwrap_or(0.0),
            base.start_s,
        ));
        memory_rows(
            &mut rows,
            &format!("N = {n}"),
            &flotilla.agents,
            &base.peers,
            false,
        );
        stepped.push(Stepped {
            agents: n,
            flotilla_per_s: per_s,
            baseline_per_s: base_per_s,
            flotilla_runs: flotilla_rates,
            baseline_runs: baseline_rates,
            payload_bytes,
            flotilla,
            base,
        });
    }
    let n = args.wall_agents;
    let ticks = (args.wall_seconds * 20.0).round() as u64;
    progress(&format!(
        "wall ring of {n} at 20 Hz for {} s: Flotilla",
        args.wall_seconds
    ));
    let name = format!("wall-ring-{n}");
    let wall = runs::launch(
        dir,
        &name,
        Some(&ring_scenario(&name, n, ticks, true)),
        ROUTINE_SAMPLING,
    )?;
    progress(&format!("wall ring of {n} at 20 Hz: bare Zenoh"));
    let base_dir = dir.join(format!("baseline-wall-{n}"));
    std::fs::create_dir_all(&base_dir)?;
    let wall_base = runs::baseline(
        &base_dir,
        BaselineRing {
            agents: n,
            rounds: ticks,
            payload_bytes: state_frame_bytes(&name, n),
            period_ms: Some(50.0),
        },
    )?;
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get()) as f64;
    let wall_share = wall.cpu_s / (wall.elapsed_s * cores);
    let base_share = wall_base.cpu_s / (wall_base.elapsed_s * cores);
    rows.push(row(
        &format!("wall ring, {n} agents at 20 Hz: CPU share of {cores} cores, spawn to exit [%]"),
        100.0 * wall_share,
        100.0 * base_share,
    ));
    rows.push(row(
        "  late or missed updates [%]",
        100.0
            * wall
                .number(&["timing", "late_or_missed_share"])
                .unwrap_or(f64::NAN),
        f64::NAN,
    ));
    memory_rows(&mut rows, "wall ring", &wall.agents, &wall_base.peers, true);
    progress(&format!(
        "agent memory after {MEMORY_SHORT_TICKS} ticks and after {} (N = 2)",
        args.long_ticks
    ));
    // The short run may end within a tenth of a second: both are sampled finely, alike.
    let short = runs::launch(
        dir,
        "memory-short",
        Some(&ring_scenario("memory-short", 2, MEMORY_SHORT_TICKS, false)),
        FINE_SAMPLING,
    )?;
    let long = runs::launch(
        dir,
        "memory-long",
        Some(&ring_scenario("memory-long", 2, args.long_ticks, false)),
        FINE_SAMPLING,
    )?;
    rows.push(row(
        &format!("agent resident memory, peak: {MEMORY_SHORT_TICKS} ticks [MiB]"),
        short.agents.peak_rss_mib,
        f64::NAN,
    ));
    rows.push(row(
        &format!(
            "agent resident memory, peak: {} ticks [MiB]",
            args.long_ticks
        ),
        long.agents.peak_rss_mib,
        f64::NAN,
    ));
    rows.push(row(
        &format!("agent private memory, largest: {MEMORY_SHORT_TICKS} ticks [MiB]"),
        short.agents.private.max_mib,
        f64::NAN,
    ));
    rows.push(row(
        &format!(
            "agent private memory, largest: {} ticks [MiB]",
            args.long_ticks
        ),
        long.agents.private.max_mib,
        f64::NAN,
    ));
    progress("kill detection (stepped ring of 10, agent 3 killed at 0.5 s)");
    let kill_text = format!(
        "{}[[fault]]\nat = 0.5\nkind = \"kill\"\nagent = 3\n",
        ring_scenario("kill", 10, 100, false)
    );
    let kill = runs::launch(dir, "kill", Some(&kill_text), ROUTINE_SAMPLING)?;
    let detected = kill
        .summary
        .get("faults")
        .and_then(|f| f.get(0))
        .and_then(|f| f.get("detected_after_s"))
        .and_then(serde_json::Value::as_f64)
        .unwrap_or(f64::NAN);
    rows.push(row("kill detection latency [ms]", 1e3 * detected, f64::NAN));
    let bound = 38.0 * BITS_PER_NUMBER / 8.0 * UPDATES_PER_SECOND;
    let default = if args.skip_default {
        None
    } else {
        progress("the default scenario (nine spacecraft, stepped, 1200 s)");
        let run = runs::launch(dir, "default", None, ROUTINE_SAMPLING)?;
        let bytes = run
            .number(&["bytes_per_agent_per_second"])
            .unwrap_or(f64::NAN);
        rows.push(row(
            "default run: bytes per agent per simulated second (beside 38·B·L)",
            bytes,
            bound,
        ));
        Some((bytes, run))
    };
    write_outputs(
        dir,
        args,
        &rows,
        &stepped,
        (&wall, &wall_base, wall_share, base_share),
        (&short, &long),
        detected,
        default.as_ref().map(|(b, _)| *b),
        bound,
    )?;
    Ok(rows)
}

/// One line of the table: a measure, Flotilla's figure, the baseline's (NaN: none).
type Row = (String, f64, f64);

fn row(what: &str, flotilla: f64, baseline: f64) -> Row {
    (what.to_owned(), flotilla, baseline)
}

/// The memory rows of one ring, agents beside peers: the resident set, which counts every page
/// a process maps, shared or not, and what a process costs the machine (its proportional share
/// and its private memory); `spread` adds the median and the largest of those two.
fn memory_rows(
    rows: &mut Vec<Row>,
    ring: &str,
    agents: &procs::Footprint,
    peers: &procs::Footprint,
    spread: bool,
) {
    rows.push(row(
        &format!("  {ring}: peak resident memory (VmHWM) per process, median [MiB]"),
        agents.median_rss_mib,
        peers.median_rss_mib,
    ));
    for (what, of) in [
        (
            "proportional share (Pss)",
            (|f| f.pss) as fn(&procs::Footprint) -> procs::Spread,
        ),
        ("private memory", |f| f.private),
    ] {
        let (a, p) = (of(agents), of(peers));
        rows.push(row(
            &format!("  {ring}: {what} per process, mean [MiB]"),
            a.mean_mib,
            p.mean_mib,
        ));
        if spread {
            rows.push(row(
                &format!("  {ring}: {what} per process, median [MiB]"),
                a.median_mib,
                p.median_mib,
            ));
            rows.push(row(
                &format!("  {ring}: {what} per process, largest [MiB]"),
                a.max_mib,
                p.max_mib,
            ));
        }
    }
    rows.push(row(
        &format!("  {ring}: threads per process, most"),
        agents.max_threads as f64,
        peers.max_threads as f64,
    ));
}

fn print_table(rows: &[Row]) -> Result<(), Failure> {
    let width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    say!(
        "{:width$}  {:>12}  {:>12}  {:>7}",
        "measure",
        "Flotilla",
        "baseline",
        "ratio"
    )?;
    for (what, f, b) in rows {
        let number = |x: f64| {
            if x.is_nan() {
                "—".to_owned()
            } else if x.abs() >= 100.0 {
                format!("{x:.0}")
            } else {
                format!("{x:.2}")
            }
        };
        let ratio = if b.is_nan() || *b == 0.0 {
            "—".to_owned()
        } else {
            format!("{:.2}", f / b)
        };
        say!(
            "{what:width$}  {:>12}  {:>12}  {ratio:>7}",
            number(*f),
            number(*b)
        )?;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    dir: &Path,
    args: &BenchArgs,
    rows: &[Row],
    stepped: &[Stepped],
    wall: (&Launched, &runs::Baseline, f64, f64),
    memory: (&Launched, &Launched),
    detected_s: f64,
    default_bytes: Option<f64>,
    bound: f64,
) -> anyhow::Result<()> {
    let finite = |x: f64| if x.is_finite() { json!(x) } else { json!(null) };
    let machine = json!({
        "cores": std::thread::available_parallelism().map_or(1, |c| c.get()),
        "cpu": std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|c| c.lines().find_map(|l| l.strip_prefix("model name").map(|m| m.trim_start_matches([' ', '\t', ':']).to_owned()))),
        "memory_kib": std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| m.lines().next().and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())),
    });
    let report = json!({
        "machine": machine,
        "ticks": args.ticks,
        "repeat": args.repeat,
        "stepped": stepped.iter().map(|s| json!({
            "agents": s.agents, "payload_bytes": s.payload_bytes,
            "flotilla_ticks_per_s": finite(s.flotilla_per_s), "baseline_rounds_per_s": finite(s.baseline_per_s),
            "ratio": finite(s.flotilla_per_s / s.baseline_per_s),
            "flotilla_runs_ticks_per_s": s.flotilla_runs, "baseline_runs_rounds_per_s": s.baseline_runs,
            "flotilla_agent": s.flotilla.agents, "baseline_peer": s.base.peers,
        })).collect::<Vec<_>>(),
        "wall": {
            "agents": args.wall_agents, "seconds": args.wall_seconds,
            "flotilla_cpu_share": finite(wall.2), "baseline_cpu_share": finite(wall.3),
            "ratio": finite(wall.2 / wall.3),
            "late_or_missed_share": finite(wall.0.number(&["timing", "late_or_missed_share"]).unwrap_or(f64::NAN)),
            "flotilla_agent": wall.0.agents, "baseline_peer": wall.1.peers,
        },
        "memory": {
            "short_ticks": 1000, "short_agent": memory.0.agents,
            "long_ticks": args.long_ticks, "long_agent": memory.1.agents,
        },
        "kill_detection_s": finite(detected_s),
        "default_bytes_per_agent_per_second": default_bytes.map(finite),
        "bound_38_b_l": bound,
        "table": rows.iter().map(|(w, f, b)| json!({"measure": w, "flotilla": finite(*f), "baseline": finite(*b)})).collect::<Vec<_>>(),
    });
    let path = dir.join("bench.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    let points: Vec<record::BenchPoint> = stepped
        .iter()
        .map(|s| record::BenchPoint {
            agents: s.agents,
            flotilla_per_s: s.flotilla_per_s,
            baseline_per_s: s.baseline_per_s,
        })
        .collect();
    if let Err(e) = record::bench_plot(
        &dir.join("bench.png"),
        &points,
        "stepped ring: Flotilla beside bare Zenoh",
    ) {
        tracing::warn!("bench.png not written: {e}");
        eprintln!("bench: bench.png not written: {e}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_middle_two() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&[7.0]), 7.0);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn the_generated_rings_are_valid_scenarios_of_the_size_and_clock_asked() {
        for (wall, mode) in [
            (false, scenario::Mode::Stepped),
            (true, scenario::Mode::Wall),
        ] {
            let text = ring_scenario("r", 7, 300, wall);
            let s = laws::Scenario::from_toml_str(&text, "r.toml").expect("valid");
            assert_eq!(s.topology.agents(), 7);
            assert_eq!(s.run.mode, mode);
            assert_eq!(rules::Schedule::of(&s).ticks(), 300);
        }
    }

    #[test]
    fn the_baseline_payload_is_the_size_of_a_ring_agents_state_frame() {
        let bytes = state_frame_bytes("ring-10", 10);
        let frame = wire::encode(&wire::Message::State {
            header: wire::Header::new(
                "ring-10-20261217T081500Z-4be3",
                wire::Sender::Agent(10),
                1999,
                19.99,
            )
            .sent_at(19_990_000),
            xi: vec![5.5],
        });
        assert_eq!(bytes, frame.len());
    }
}
