//! Reading a run back from `run.mcap` alone: the resolved scenario (attachment
//! [`SCENARIO_ATTACHMENT`]), every telemetry record and event (their channels), and the rest of
//! what the summary is computed from ([`RunRecord`], metadata [`RUN_METADATA`], written when
//! the run ended). `flotilla replay` recomputes the summary and the plots from it and compares
//! them with the folder's (docs/RUN-FOLDER.md).

use std::collections::BTreeMap;

use rundata::{Event, RunRecord, Sample, TimingsRecord};

use crate::recording::{EVENTS, RUN_METADATA, SCENARIO_ATTACHMENT, SIGNALS, TELEMETRY};
use crate::{RunEnd, Timings};

/// Why a recording cannot be read back as a run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Not a readable MCAP file.
    #[error("not a readable MCAP file: {0}")]
    Mcap(#[from] mcap::McapError),
    /// The scenario attachment is missing or not text.
    #[error(
        "the recording holds no `{SCENARIO_ATTACHMENT}` attachment: not a run.mcap of Flotilla"
    )]
    NoScenario,
    /// The run record is missing: the run did not end (the launcher was killed).
    #[error(
        "the recording holds no `{RUN_METADATA}` record: the run did not end (was the launcher killed?), so there is no summary to check"
    )]
    NoRunRecord,
    /// A message or the run record is not what its schema says.
    #[error("a {what} in the recording is malformed: {source}")]
    Malformed {
        /// What was being read.
        what: &'static str,
        /// The JSON error.
        #[source]
        source: serde_json::Error,
    },
}

/// A run read back from its recording.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The resolved scenario, as TOML.
    pub scenario_toml: String,
    /// Every telemetry record, in recorded order.
    pub samples: Vec<Sample>,
    /// Every event, in recorded order.
    pub events: Vec<Event>,
    /// The rest of what the summary is computed from.
    pub record: RunRecord,
}

impl Replayed {
    /// Reads a whole `run.mcap`.
    pub fn read(bytes: &[u8]) -> Result<Self, ReplayError> {
        use mcap::records::Record;
        let mut topics: BTreeMap<u16, String> = BTreeMap::new();
        let mut scenario_toml = None;
        let mut record = None;
        let mut samples = Vec::new();
        let mut events = Vec::new();
        let malformed = |what| move |source| ReplayError::Malformed { what, source };
        for r in mcap::read::ChunkFlattener::new(bytes)? {
            match r? {
                Record::Channel(c) => {
                    topics.insert(c.id, c.topic);
                }
                Record::Attachment { header, data, .. } if header.name == SCENARIO_ATTACHMENT => {
                    scenario_toml = String::from_utf8(data.into_owned()).ok();
                }
                Record::Metadata(m) if m.name == RUN_METADATA => {
                    let json = m.metadata.get("json").ok_or(ReplayError::NoRunRecord)?;
                    record = Some(
                        serde_json::from_str::<RunRecord>(json).map_err(malformed("run record"))?,
                    );
                }
                Record::Message { header, data } => {
                    match topics.get(&header.channel_id).map(String::as_str) {
                        Some(TELEMETRY) => {
                            samples.push(
                                serde_json::from_slice(&data)
                                    .map_err(malformed("telemetry message"))?,
                            );
                        }
                        Some(EVENTS) => {
                            events.push(
                                serde_json::from_slice(&data)
                                    .map_err(malformed("event message"))?,
                            );
                        }
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        let record = record.ok_or(ReplayError::NoRunRecord)?;
        Ok(Self {
            scenario_toml: scenario_toml.ok_or(ReplayError::NoScenario)?,
            samples,
            events,
            record,
        })
    }

    /// How the run ended.
    pub fn end(&self) -> RunEnd<'_> {
        match (&self.record.interrupted_by, &self.record.stopped_by) {
            (Some(signal), _) => RunEnd::Interrupted {
                signal: SIGNALS
                    .into_iter()
                    .find(|known| *known == signal.as_str())
                    .unwrap_or("a signal"),
            },
            (None, Some(reason)) => RunEnd::Stopped { reason },
            (None, None) => RunEnd::Complete,
        }
    }

    /// The timings, as the summary takes them.
    pub fn timings(&self) -> Timings<'_> {
        match &self.record.timings {
            TimingsRecord::Reference => Timings::Reference,
            TimingsRecord::Launched { lives, run_seconds } => Timings::Launched {
                lives,
                run_seconds: *run_seconds,
            },
        }
    }
}

/// Where two JSON documents differ: the path of each differing value (`a.b[2].c`), with the
/// two values, in document order.
///
/// ```
/// let a = serde_json::json!({"x": 1.0, "y": [1, 2], "z": "s"});
/// let b = serde_json::json!({"x": 1.5, "y": [1, 2], "z": "s"});
/// let d = record::replay::json_differences(&a, &b);
/// assert_eq!(d, vec![("x".to_owned(), "1.0".to_owned(), "1.5".to_owned())]);
/// ```
pub fn json_differences(
    left: &serde_json::Value,
    right: &serde_json::Value,
) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    differences(String::new(), left, right, &mut out);
    out
}

fn differences(
    path: String,
    left: &serde_json::Value,
    right: &serde_json::Value,
    out: &mut Vec<(String, String, String)>,
) {
    use serde_json::Value;
    let child = |name: &str| {
        if path.is_empty() {
            name.to_owned()
        } else {
            format!("{path}.{name}")
        }
    };
    match (left, right) {
        (Value::Object(a), Value::Object(b)) => {
            for (key, value) in a {
                match b.get(key) {
                    Some(other) => differences(child(key), value, other, out),
                    None => out.push((child(key), value.to_string(), "absent".to_owned())),
                }
            }
            for (key, value) in b.iter().filter(|(k, _)| !a.contains_key(*k)) {
                out.push((child(key), "absent".to_owned(), value.to_string()));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(format!("{path}[{i}]"), x, y, out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push((path, a.to_string(), b.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Recording;
    use crate::{RunData, run_record};
    use laws::Scenario;
    use rundata::EventKind;
    use wire::{AgentTiming, Counters};

    /// A fresh folder's `run.mcap` path, and the shipped six-agent scenario.
    fn fresh(name: &str) -> (std::path::PathBuf, std::path::PathBuf, Scenario) {
        let dir = std::env::temp_dir().join(format!("flotilla-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let scenario = Scenario::from_toml_str(
            include_str!("../../../scenarios/consensus-six.toml"),
            "consensus-six.toml",
        )
        .expect("a shipped scenario");
        (dir.join("run.mcap"), dir, scenario)
    }

    #[test]
    fn a_finished_recording_gives_back_its_scenario_records_and_run_record() {
        let (path, dir, scenario) = fresh("replay");
        let mut recording = Recording::create(&path, &scenario).expect("create");
        let samples: Vec<Sample> = (0..5)
            .map(|tick| Sample {
                agent: wire::AgentId::new(2).expect("nonzero"),
                tick,
                time: tick as f64 * 0.1 + 1e-17,
                xi: vec![1.0 / 3.0 + tick as f64, -0.1],
                vehicle: None,
            })
            .collect();
        for s in &samples {
            recording.telemetry(s, None).expect("telemetry");
        }
        let events = vec![Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start { agents: 6 },
        }];
        recording.event(&events[0]).expect("event");
        let lives = vec![vec![AgentTiming::default()]; 6];
        let run = RunData {
            scenario: &scenario,
            samples: &samples,
            events: &events,
            detections: &[],
            counters: Counters {
                sent: 7,
                ..Counters::default()
            },
            wall_seconds: 1.5,
            timings: Timings::Launched {
                lives: &lives,
                run_seconds: 1.25,
            },
            reference: None,
            end: RunEnd::Interrupted { signal: "SIGINT" },
            alone: None,
            simulate: &|_| Err("no reference here".to_string()),
        };
        recording.finish(Some(&run)).expect("finish");
        let back = Replayed::read(&std::fs::read(&path).expect("read")).expect("a run");
        assert_eq!(back.samples, samples, "numbers exactly as recorded");
        assert_eq!(back.events, events);
        assert_eq!(back.record, run_record(&run));
        assert_eq!(back.end(), RunEnd::Interrupted { signal: "SIGINT" });
        let stopped = RunData {
            end: RunEnd::Stopped {
                reason: "no progress for 60 s",
            },
            ..run
        };
        let record = run_record(&stopped);
        let json = serde_json::to_string(&record).expect("json");
        let back_again = Replayed {
            record: serde_json::from_str(&json).expect("read back"),
            ..back.clone()
        };
        assert_eq!(back_again.end(), stopped.end);
        // A record written before `stopped_by` existed still reads.
        let old: RunRecord =
            serde_json::from_str(&json.replace(",\"stopped_by\":\"no progress for 60 s\"", ""))
                .expect("an older record");
        assert_eq!(old.stopped_by, None);
        assert_eq!(
            Scenario::from_toml_str(&back.scenario_toml, "run.mcap")
                .expect("the resolved scenario"),
            scenario
        );
        std::fs::remove_dir_all(&dir).expect("clean up");
    }

    #[test]
    fn json_differences_name_every_changed_added_and_removed_value() {
        let a = serde_json::json!({"a": {"b": [1, 2, 3], "c": true}, "d": 1});
        let b = serde_json::json!({"a": {"b": [1, 5, 3], "c": true}, "e": 1});
        assert_eq!(
            json_differences(&a, &b),
            vec![
                ("a.b[1]".to_owned(), "2".to_owned(), "5".to_owned()),
                ("d".to_owned(), "1".to_owned(), "absent".to_owned()),
                ("e".to_owned(), "absent".to_owned(), "1".to_owned()),
            ]
        );
        assert!(json_differences(&a, &a).is_empty());
    }

    #[test]
    fn a_recording_without_its_run_record_or_not_mcap_is_refused() {
        assert!(matches!(
            Replayed::read(b"not an mcap file"),
            Err(ReplayError::Mcap(_))
        ));
        let (path, dir, scenario) = fresh("replay-cut");
        Recording::create(&path, &scenario)
            .expect("create")
            .finish(None)
            .expect("finish");
        assert!(matches!(
            Replayed::read(&std::fs::read(&path).expect("read")),
            Err(ReplayError::NoRunRecord)
        ));
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
