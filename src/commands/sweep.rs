//! `flotilla sweep SCENARIO --set KEY=V1,V2,… [--set …] [--seeds N] [--mode simulate|launch]
//! [--jobs J] [--out DIR]`: runs the grid of a scenario's keys as ordinary run folders under
//! `DIR/runs/` and tabulates them (docs/EXPERIMENTS.md).
//!
//! Every point is validated before anything runs. Points whose run folder already holds a
//! `summary.json` of the same run (its name carries the point's identity) are skipped, so the
//! same command into the same folder resumes. `simulate` points run `--jobs` at once, `launch`
//! points one after another (each behind the launcher's resource check). The rows are read
//! from the points' `summary.json` files, whether they ran now or before.

use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ::sweep::{Axis, Grid, Mode, Point, Row};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use laws::Scenario;

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;
use crate::out::say;

/// The options of `flotilla sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The base scenario file.
    pub scenario: PathBuf,
    /// A dotted scenario key and the values it takes, each a TOML value (0.2, true, "ring" or
    /// a bare word, [0.2,0.5], {min=0.1,max=0.3}); several --set make the product grid.
    #[arg(long = "set", value_name = "KEY=V1,V2,…")]
    pub set: Vec<String>,
    /// Run every point with the seeds 1…N (run.seed).
    #[arg(long, value_name = "N")]
    pub seeds: Option<u64>,
    /// How each point runs.
    #[arg(long, value_enum, default_value_t = ModeArg::Simulate)]
    pub mode: ModeArg,
    /// How many simulate points run at once (default: the cores); launch points run one after
    /// another.
    #[arg(long, value_name = "J")]
    pub jobs: Option<NonZeroUsize>,
    /// The sweep's folder (default: runs/<name>-sweep): points.csv, sweep.json, plots/, and
    /// runs/ with one run folder per point.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `--mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// `flotilla simulate`: the reference, points in parallel.
    Simulate,
    /// `flotilla launch`: one process per agent, points one after another.
    Launch,
}

impl From<ModeArg> for Mode {
    fn from(mode: ModeArg) -> Self {
        match mode {
            ModeArg::Simulate => Mode::Simulate,
            ModeArg::Launch => Mode::Launch,
        }
    }
}

/// One point of the grid, ready to run.
struct Planned {
    point: Point,
    scenario: Scenario,
    /// `runs/<name>`, relative to the sweep's folder.
    run: String,
}

/// How a point that ran now ended, when it left no summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Ended {
    exit: i64,
}

/// Runs the sweep; exit 0 when every point ran to its end (a point whose `[expect]` failed is
/// a row with exit 1), 2 for a bad grid or scenario, 3 when a point could not run to its end.
pub fn run(args: &SweepArgs) -> Result<Outcome, Failure> {
    let mode = Mode::from(args.mode);
    let text = load::scenario_text(&args.scenario)?;
    let file = args.scenario.display().to_string();
    let base_scenario = Scenario::from_toml_str(&text, &file).or_usage()?;
    if laws::python::needs_host(&base_scenario) {
        return Err(Failure::Usage(anyhow!(
            "{file}: sweep does not run a law in Python yet; run each point with `flotilla simulate`"
        )));
    }
    let base: toml::Table = toml::from_str(&text)
        .with_context(|| format!("cannot read {file} as a TOML table"))
        .or_usage()?;
    let axes: Vec<Axis> = args
        .set
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<_, _>>()
        .or_usage()?;
    let grid = Grid::new(axes, args.seeds).or_usage()?;
    let planned = plan(&grid, &base, mode)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-sweep", base_scenario.name)));
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs)
        .with_context(|| format!("cannot create the sweep's folder {}", runs.display()))
        .or_usage()?;
    let mut pending = Vec::new();
    for (i, p) in planned.iter().enumerate() {
        let folder = dir.join(&p.run);
        match finished(&folder) {
            true => {}
            false => {
                if folder.exists() {
                    // A run that never ended (its process was killed): run it again.
                    std::fs::remove_dir_all(&folder)
                        .with_context(|| {
                            format!(
                                "cannot remove the unfinished run folder {}",
                                folder.display()
                            )
                        })
                        .or_runtime()?;
                }
                pending.push(i);
            }
        }
    }
    let skipped = planned.len() - pending.len();
    say!(
        "sweep of {file}: {} points ({} {}{}), mode {}, into {}",
        planned.len(),
        grid.axes.len(),
        if grid.axes.len() == 1 { "key" } else { "keys" },
        grid.seeds
            .map_or(String::new(), |n| format!(" × seeds 1…{n}")),
        mode.name(),
        dir.display()
    )?;
    if skipped > 0 {
        say!(
            "  skipped {skipped} finished points (their run folders in {} hold a summary.json)",
            runs.display()
        )?;
    }
    if pending.is_empty() {
        say!("  nothing to run")?;
    }
    let started = Instant::now();
    let (ended, interrupted) = match mode {
        Mode::Simulate => {
            let jobs = args
                .jobs
                .or_else(|| std::thread::available_parallelism().ok())
                .map_or(1, NonZeroUsize::get);
            (simulate_all(&planned, &pending, &dir, jobs)?, None)
        }
        Mode::Launch => launch_all(&args.scenario, &planned, &pending, &dir)?,
    };
    if !pending.is_empty() {
        say!(
            "  ran {} points in {:.1} s",
            pending.len(),
            started.elapsed().as_secs_f64()
        )?;
    }
    let rows = rows(&planned, &dir, &ended);
    write_tables(args, mode, &grid, &rows, &dir)?;
    if let Some(error) = interrupted {
        return Err(Failure::Runtime(error));
    }
    let unfinished = rows
        .iter()
        .filter(|r| matches!(r.get("exit"), Some(::sweep::Cell::Integer(2 | 3))))
        .count();
    if unfinished > 0 {
        return Err(Failure::Runtime(anyhow!(
            "{unfinished} of {} points did not run to their end (exit 2 or 3 in {}); their run folders and the messages above say why",
            rows.len(),
            dir.join("points.csv").display()
        )));
    }
    Ok(Outcome::Done)
}

/// Every point of `grid`, validated: each `--set` value alone on the base scenario first (so a
/// bad value is named by itself), then every combination; two points that are the same run
/// are refused.
fn plan(grid: &Grid, base: &toml::Table, mode: Mode) -> Result<Vec<Planned>, Failure> {
    for axis in &grid.axes {
        for value in &axis.values {
            let alone = Point {
                settings: vec![(axis.key.clone(), value.clone())],
                seed: None,
            };
            alone.scenario(base).or_usage()?;
        }
    }
    let mut planned: Vec<Planned> = Vec::with_capacity(grid.len());
    for point in grid.points() {
        let scenario = point.scenario(base).or_usage()?;
        if mode == Mode::Launch
            && let laws::Processes::OneProcess { why } = scenario.law.spec().processes()
        {
            return Err(Failure::Usage(anyhow!(
                "--mode launch: {why}; sweep it with --mode simulate"
            )));
        }
        let identity = ::sweep::point::identity(mode, &scenario);
        let run = format!("runs/{}", point.folder_name(&identity));
        if let Some(same) = planned.iter().find(|p| p.run == run) {
            return Err(Failure::Usage(anyhow!(
                "the points `{}` and `{}` are the same run (the same resolved scenario); list each value once",
                same.point.label(),
                point.label()
            )));
        }
        planned.push(Planned {
            point,
            scenario,
            run,
        });
    }
    Ok(planned)
}

/// Whether the run folder `folder` holds the summary of a run that ended by itself (a run
/// interrupted by a signal is run again).
fn finished(folder: &Path) -> bool {
    read_summary(folder).is_some_and(|s| s["interrupted_by"].is_null())
}

/// The folder's `summary.json`, if it has a readable one.
fn read_summary(folder: &Path) -> Option<serde_json::Value> {
    let bytes = load::regular_file(&folder.join("summary.json"), None).ok()?;
    serde_json::from_slice(&bytes).ok()
}

/// The progress bar over the points to run: drawn on a terminal, hidden otherwise (each
/// finished point is also said on a line of its own).
fn bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} points  {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// Says how a point ended, above the bar.
fn said(bar: &ProgressBar, planned: &Planned, exit: i64, secs: f64) {
    let line = format!(
        "  point {}: exit {exit} ({secs:.1} s) {}",
        planned.point.label(),
        planned.run
    );
    // A closed stdout only loses this line; the tables are still written.
    bar.suspend(|| {
        let _ = say!("{line}");
    });
}

/// Says why a point failed, above the bar.
fn failed(bar: &ProgressBar, planned: &Planned, failure: &Failure) {
    if let Some(message) = failure.message() {
        bar.suspend(|| eprintln!("error: point {}: {message}", planned.point.label()));
    }
}

/// The exit code a failure gives a point's row.
fn exit_of(failure: &Failure) -> i64 {
    match failure {
        Failure::Usage(_) => 2,
        Failure::Runtime(_) | Failure::Closed => 3,
    }
}

/// Runs the `pending` points with `flotilla simulate`, `jobs` at once.
fn simulate_all(
    planned: &[Planned],
    pending: &[usize],
    dir: &Path,
    jobs: usize,
) -> Result<Vec<Option<Ended>>, Failure> {
    let ended: Mutex<Vec<Option<Ended>>> = Mutex::new(vec![None; planned.len()]);
    let next = AtomicUsize::new(0);
    let bar = bar(pending.len());
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(pending.len()) {
            scope.spawn(|| {
                while let Some(&i) = pending.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let p = &planned[i];
                    bar.set_message(p.point.label());
                    let started = Instant::now();
                    let outcome = super::simulate::write_run(&p.scenario, &dir.join(&p.run), false);
                    let secs = started.elapsed().as_secs_f64();
                    let exit = match outcome {
                        // A law that stopped the run is a runtime failure, as `simulate` says.
                        Ok(written) if written.stopped.is_some() => 3,
                        Ok(written) => i64::from(!written.summary.expect.passed),
                        Err(failure) => {
                            failed(&bar, p, &failure);
                            let exit = exit_of(&failure);
                            if let Ok(mut ended) = ended.lock() {
                                ended[i] = Some(Ended { exit });
                            }
                            exit
                        }
                    };
                    said(&bar, p, exit, secs);
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    ended
        .into_inner()
        .map_err(|_| Failure::Runtime(anyhow!("a simulate worker panicked")))
}

/// Runs the `pending` points with `flotilla launch`, one after another; stops at a signal
/// (the error it returns).
fn launch_all(
    scenario_path: &Path,
    planned: &[Planned],
    pending: &[usize],
    dir: &Path,
) -> Result<(Vec<Option<Ended>>, Option<anyhow::Error>), Failure> {
    let mut ended = vec![None; planned.len()];
    if pending.is_empty() {
        return Ok((ended, None));
    }
    let executable = std::env::current_exe()
        .context("cannot find the path of this flotilla executable to start the children")
        .or_runtime()?;
    let runtime = crate::connect::runtime()?;
    let bar = bar(pending.len());
    for &i in pending {
        let p = &planned[i];
        bar.set_message(p.point.label());
        let started = Instant::now();
        let mut options = launch::LaunchOptions::new(
            scenario_path,
            p.scenario.clone(),
            dir.join(&p.run),
            &executable,
        );
        options.progress = launch::ProgressMode::Quiet;
        let outcome = runtime.block_on(launch::launch(options));
        let secs = started.elapsed().as_secs_f64();
        match outcome {
            Ok(report) => said(&bar, p, i64::from(!report.summary.expect.passed), secs),
            Err(error @ launch::LaunchError::Interrupted { .. }) => {
                bar.finish_and_clear();
                return Ok((
                    ended,
                    Some(anyhow::Error::new(error).context(format!(
                        "the sweep stopped at point {}; run the same command again to resume",
                        p.point.label()
                    ))),
                ));
            }
            Err(error) => {
                let failure = if error.is_usage() {
                    Failure::Usage(error.into())
                } else {
                    Failure::Runtime(error.into())
                };
                failed(&bar, p, &failure);
                let exit = exit_of(&failure);
                ended[i] = Some(Ended { exit });
                said(&bar, p, exit, secs);
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok((ended, None))
}

/// The rows of every point, from their run folders' summaries (or, for a point that left
/// none, how it ended now).
fn rows(planned: &[Planned], dir: &Path, ended: &[Option<Ended>]) -> Vec<Row> {
    planned
        .iter()
        .zip(ended)
        .map(|(p, ended)| {
            let summary = read_summary(&dir.join(&p.run));
            // A point that left no readable summary and did not fail now: its folder was
            // tampered with; it counts as not run to its end.
            let exit = ended.map_or(3, |e| e.exit);
            let seed = p.point.seed.unwrap_or(p.scenario.run.seed);
            Row::new(&p.point, seed, summary.as_ref(), exit, &p.run)
        })
        .collect()
}

/// Writes `points.csv`, `sweep.json` and `plots/`.
fn write_tables(
    args: &SweepArgs,
    mode: Mode,
    grid: &Grid,
    rows: &[Row],
    dir: &Path,
) -> Result<(), Failure> {
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text)
            .with_context(|| format!("cannot write {}", path.display()))
            .or_runtime()
    };
    let csv = ::sweep::table::csv(rows)
        .context("cannot make points.csv")
        .or_runtime()?;
    write("points.csv", &csv)?;
    let about = ::sweep::table::About {
        command: std::env::args().collect(),
        flotilla_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: option_env!("FLOTILLA_GIT_COMMIT").map(str::to_string),
        scenario: args.scenario.display().to_string(),
        mode: mode.name(),
        keys: grid.axes.iter().map(|a| a.key.to_string()).collect(),
        seeds: grid.seeds,
    };
    let json = serde_json::to_string_pretty(&::sweep::table::json(&about, rows))
        .context("cannot make sweep.json")
        .or_runtime()?;
    write("sweep.json", &(json + "\n"))?;
    let plots = dir.join("plots");
    if plots.exists() {
        std::fs::remove_dir_all(&plots)
            .with_context(|| format!("cannot replace {}", plots.display()))
            .or_runtime()?;
    }
    std::fs::create_dir_all(&plots)
        .with_context(|| format!("cannot create {}", plots.display()))
        .or_runtime()?;
    let figures = ::sweep::plots::figures(&grid.axes, rows);
    let mut drawn = 0;
    for figure in &figures {
        match record::draw_figure(&plots.join(figure.file()), figure) {
            Ok(()) => drawn += 1,
            Err(why) => eprintln!("warning: plots/{} not drawn: {why}", figure.file()),
        }
    }
    say!(
        "  {} rows: {}; {}; {drawn} plots in {}",
        rows.len(),
        dir.join("points.csv").display(),
        dir.join("sweep.json").display(),
        plots.display()
    )?;
    Ok(())
}
