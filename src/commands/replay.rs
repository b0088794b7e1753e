//! `flotilla replay RUN_FOLDER`: the proof that a run folder says what happened. It reads
//! `run.mcap` alone (the resolved scenario, every telemetry record and event, the run record),
//! recomputes `summary.json`, `telemetry.csv`, `events.jsonl` and the plots into a scratch
//! folder with the code `launch` and `simulate` write them with, and compares each with the
//! folder's: exit 0 when all are equal, 1 when one differs (each difference named), 2 for a
//! folder that is not a finished run.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use laws::Scenario;
use record::{Replayed, RunData, RunFolder};

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;
use crate::out::say;

/// The most differences printed per file.
const SHOWN: usize = 20;

pub fn run(folder: &Path) -> Result<Outcome, Failure> {
    let mcap = folder.join("run.mcap");
    let bytes = load::regular_file(&mcap, None)
        .with_context(|| {
            format!(
                "{} is not a run folder: cannot read its run.mcap",
                folder.display()
            )
        })
        .or_usage()?;
    let replayed = Replayed::read(&bytes)
        .with_context(|| format!("cannot replay {}", mcap.display()))
        .or_usage()?;
    let scenario = Scenario::from_toml_str(&replayed.scenario_toml, &mcap.display().to_string())
        .context("the scenario recorded in run.mcap does not parse")
        .or_usage()?;
    if let Some(why) = scenario.law.spec().unreplayable() {
        return Err(Failure::Usage(anyhow!("{}: {why}", folder.display())));
    }
    let reference = if replayed.record.compared_with_reference {
        let mut collect = rundata::Collect::default();
        reference::simulate(&scenario, &mut collect)
            .context("the reference run the summary compares with")
            .or_runtime()?;
        Some(collect.samples)
    } else {
        None
    };
    let run = RunData {
        scenario: &scenario,
        samples: &replayed.samples,
        events: &replayed.events,
        detections: &replayed.record.detections,
        counters: replayed.record.counters,
        wall_seconds: replayed.record.wall_seconds,
        timings: replayed.timings(),
        reference: reference.as_deref(),
        end: replayed.end(),
        alone: None,
        simulate: &reference::collect,
    };
    // A fresh private folder (mode 0700, an unpredictable name), removed however this ends.
    let holder = tempfile::Builder::new()
        .prefix("flotilla-replay-")
        .tempdir()
        .context("cannot make a scratch folder for the recomputed run")
        .or_runtime()?;
    let scratch = holder.path().join("run");
    RunFolder::create(&scratch)
        .and_then(|f| f.write(&run))
        .context("cannot write the recomputed run folder")
        .or_runtime()?;
    let mut equal = true;
    equal &= compare_summary(folder, &scratch)?;
    for file in ["telemetry.csv", "events.jsonl"] {
        equal &= compare_bytes(&folder.join(file), &scratch.join(file), file)?;
    }
    equal &= compare_plots(folder, &scratch)?;
    if equal {
        say!(
            "replay of {}: summary.json, telemetry.csv, events.jsonl and every plot equal what run.mcap recomputes ({} telemetry records, {} events)",
            folder.display(),
            replayed.samples.len(),
            replayed.events.len()
        )?;
    } else {
        say!(
            "replay of {}: the folder does not say what run.mcap recorded",
            folder.display()
        )?;
    }
    Ok(Outcome::from_checks(equal))
}

fn compare_summary(folder: &Path, scratch: &Path) -> Result<bool, Failure> {
    let read = |dir: &Path| -> Result<serde_json::Value, Failure> {
        let path = dir.join("summary.json");
        let text = load::regular_file(&path, None)
            .and_then(|bytes| Ok(String::from_utf8(bytes)?))
            .with_context(|| {
                format!(
                    "{} is not a finished run: no {}",
                    folder.display(),
                    path.display()
                )
            })
            .or_usage()?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not JSON", path.display()))
            .or_usage()
    };
    let differences = record::replay::json_differences(&read(folder)?, &read(scratch)?);
    for (path, recorded, recomputed) in differences.iter().take(SHOWN) {
        say!("  summary.json {path}: recorded {recorded}, recomputed {recomputed}")?;
    }
    if differences.len() > SHOWN {
        say!(
            "  … and {} more differences in summary.json",
            differences.len() - SHOWN
        )?;
    }
    Ok(differences.is_empty())
}

fn compare_bytes(recorded: &Path, recomputed: &Path, name: &str) -> Result<bool, Failure> {
    let recomputed = std::fs::read(recomputed)
        .with_context(|| format!("cannot read the recomputed {name}"))
        .or_runtime()?;
    match load::regular_file(recorded, None) {
        Ok(bytes) if bytes == recomputed => Ok(true),
        Ok(bytes) => {
            let line = bytes
                .split(|b| *b == b'\n')
                .zip(recomputed.split(|b| *b == b'\n'))
                .position(|(a, b)| a != b)
                .map_or_else(
                    || "in length".to_owned(),
                    |l| format!("from line {}", l + 1),
                );
            say!("  {name} differs {line}")?;
            Ok(false)
        }
        Err(e) if load::is_not_found(&e) => {
            say!("  {name} is missing")?;
            Ok(false)
        }
        Err(e) => Err(e)
            .with_context(|| format!("cannot read the recorded {}", recorded.display()))
            .or_usage(),
    }
}

fn compare_plots(folder: &Path, scratch: &Path) -> Result<bool, Failure> {
    let mut equal = true;
    let plots = scratch.join("plots");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&plots)
        .context("cannot list the recomputed plots")
        .or_runtime()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    names.sort();
    for path in names {
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let shown = format!("plots/{name}");
        equal &= compare_bytes(&folder.join("plots").join(name), &path, &shown)?;
    }
    Ok(equal)
}
