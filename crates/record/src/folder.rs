//! The run folder (docs/RUN-FOLDER.md): `scenario.toml`, `summary.json`, `events.jsonl`,
//! `telemetry.csv`, `plots/*.png`.
//!
//! Everything is written at the end of a run, from the whole record, sorted by (tick, agent):
//! two runs that produced the same numbers produce byte-identical telemetry whatever order
//! their samples arrived in.

use std::fs;
use std::path::{Path, PathBuf};

use laws::Scenario;
use rundata::Sample;

use crate::fonts;
use crate::plots;
use crate::summary::{RunData, Summary, summarize};

/// Why the run folder could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The folder exists and holds files: refuse to mix two runs.
    #[error("{0} already exists and is not empty; choose another --out folder or remove it")]
    NotEmpty(PathBuf),
    /// A file could not be written.
    #[error("cannot write {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The telemetry CSV could not be written.
    #[error("cannot write {path}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: csv::Error,
    },
    /// The summary could not be serialised.
    #[error("cannot serialise the summary")]
    Json(#[from] serde_json::Error),
    /// `run.mcap` could not be written.
    #[error(transparent)]
    Recording(#[from] crate::RecordingError),
}

/// A run folder being written.
#[derive(Debug, Clone)]
pub struct RunFolder {
    dir: PathBuf,
}

impl RunFolder {
    /// Creates `dir` (and its parents); an existing empty folder is fine.
    pub fn create(dir: &Path) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: dir.to_path_buf(),
            source,
        };
        if dir.exists() && fs::read_dir(dir).map_err(io)?.next().is_some() {
            return Err(RecordError::NotEmpty(dir.to_path_buf()));
        }
        fs::create_dir_all(dir.join("plots")).map_err(io)?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Starts `run.mcap`, recorded as the run goes.
    pub fn recording(&self, scenario: &Scenario) -> Result<crate::Recording, RecordError> {
        Ok(crate::Recording::create(
            &self.dir.join("run.mcap"),
            scenario,
        )?)
    }

    /// Writes the whole folder and returns the summary it wrote.
    pub fn write(&self, run: &RunData<'_>) -> Result<Summary, RecordError> {
        self.write_text_unless_there("scenario.toml", &run.scenario.to_resolved_toml())?;
        let mut events = String::new();
        for e in run.events {
            events.push_str(&serde_json::to_string(e)?);
            events.push('\n');
        }
        self.write_text("events.jsonl", &events)?;
        let mut samples: Vec<&Sample> = run.samples.iter().collect();
        samples.sort_by_key(|s| (s.tick, s.agent));
        let mut header: Vec<String> = ["time", "tick", "agent"].map(String::from).to_vec();
        header.extend(run.scenario.law.spec().columns(run.scenario));
        self.write_telemetry(&samples, header)?;
        let mut summary = summarize(run);
        summary.plots = self.write_plots(run, &summary);
        self.write_text(
            "summary.json",
            &(serde_json::to_string_pretty(&summary)? + "\n"),
        )?;
        Ok(summary)
    }

    fn write_text(&self, name: &str, text: &str) -> Result<(), RecordError> {
        let path = self.dir.join(name);
        fs::write(&path, text).map_err(|source| RecordError::Io { path, source })
    }

    /// [`RunFolder::write_text`], unless the file already holds `text` (a launch writes its
    /// resolved scenario at the start, for its children). Rewriting a file truncates it, and
    /// ext4 then writes it back when it is closed, waiting on a busy disk: a launcher's loop
    /// was seen stalled 0.4 s there.
    fn write_text_unless_there(&self, name: &str, text: &str) -> Result<(), RecordError> {
        match fs::read(self.dir.join(name)) {
            Ok(there) if there == text.as_bytes() => Ok(()),
            _ => self.write_text(name, text),
        }
    }

    fn write_telemetry(&self, samples: &[&Sample], names: Vec<String>) -> Result<(), RecordError> {
        let path = self.dir.join("telemetry.csv");
        let csv_err = |source| RecordError::Csv {
            path: path.clone(),
            source,
        };
        let mut out = csv::Writer::from_path(&path).map_err(csv_err)?;
        out.write_record(names).map_err(csv_err)?;
        let mut row: Vec<String> = Vec::new();
        for s in samples {
            row.clear();
            row.extend([
                format_number(s.time),
                s.tick.to_string(),
                s.agent.to_string(),
            ]);
            row.extend(s.xi.iter().map(|v| format_number(*v)));
            if let Some(v) = &s.vehicle {
                let numbers = v.state.iter().chain(&v.desired).chain(&v.controls);
                row.extend(numbers.map(|x| format_number(*x)));
                row.extend([v.tracking_error, v.goal_error, v.sync_error].map(format_number));
            }
            out.write_record(&row).map_err(csv_err)?;
        }
        out.flush().map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })
    }

    /// Draws the plots; returns the notes for the summary (files written, or why not).
    fn write_plots(&self, run: &RunData<'_>, summary: &Summary) -> Vec<String> {
        if let Err(why) = fonts::ensure_font() {
            return vec![format!("plots skipped: {why}")];
        }
        let mut notes = Vec::new();
        let mut attempt = |name: &str, result: Result<(), String>| match result {
            Ok(()) => notes.push(format!("plots/{name}")),
            Err(e) => notes.push(format!("plots/{name} failed: {e}")),
        };
        let dir = self.dir.join("plots");
        for figure in &summary.figures {
            let file = figure.file();
            attempt(file, crate::render::draw(&dir.join(file), figure));
        }
        if run.scenario.topology.is_switching() {
            let graphs = run.scenario.topology.graphs().len();
            attempt(
                "switching.png",
                plots::switching(
                    &dir.join("switching.png"),
                    run.events,
                    graphs,
                    summary.final_time,
                ),
            );
        }
        if !summary.timing.agents.is_empty() {
            let title = format!(
                "{}: timing ({} clock, {:.0} ticks/s)",
                run.scenario.name, summary.timing.clock, summary.timing.ticks_per_second
            );
            attempt(
                "timing.png",
                crate::timing_plot::timing(&dir.join("timing.png"), &summary.timing, &title),
            );
        }
        notes
    }
}

/// Shortest representation that reads back to the same f64 (Rust's `Display` for f64).
fn format_number(x: f64) -> String {
    format!("{x}")
}

/// Writes a run folder in one call: creates `dir`, writes everything, returns the summary.
pub fn write_run_folder(dir: &Path, run: &RunData<'_>) -> Result<Summary, RecordError> {
    let folder = RunFolder::create(dir)?;
    folder.write(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_that_already_holds_the_text_is_not_rewritten() {
        let dir = std::env::temp_dir().join(format!("flotilla-folder-once-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let folder = RunFolder::create(&dir).unwrap();
        let path = dir.join("scenario.toml");
        fs::write(&path, "name = \"a\"\n").unwrap();
        // Dated a day back: a rewrite now would show.
        let before = std::time::SystemTime::now() - std::time::Duration::from_secs(86_400);
        fs::File::options()
            .write(true)
            .open(&path)
            .unwrap()
            .set_modified(before)
            .unwrap();
        let modified = || fs::metadata(&path).unwrap().modified().unwrap();
        folder
            .write_text_unless_there("scenario.toml", "name = \"a\"\n")
            .unwrap();
        assert_eq!(modified(), before, "rewritten although unchanged");
        folder
            .write_text_unless_there("scenario.toml", "name = \"b\"\n")
            .unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "name = \"b\"\n");
        assert_ne!(modified(), before);
        fs::remove_dir_all(&dir).unwrap();
    }
}
