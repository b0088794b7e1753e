//! `run.mcap`: the run recorded as it goes (docs/RUN-FOLDER.md), in [MCAP](https://mcap.dev),
//! the format Foxglove and Lichtblick open.
//!
//! The channels ([`CHANNELS`]), each with JSON messages and a JSON schema: [`TELEMETRY`] (every
//! telemetry record, a row of `telemetry.csv`), [`EVENTS`] (every line of `events.jsonl`),
//! [`STATUS`] and [`DECISIONS`] (what `launch` received of the agents' and the supervisor's
//! statuses and the supervisor's decisions), and for each telemetry record its pose as
//! Foxglove's well-known [`TRANSFORMS`](crate::scene::TRANSFORMS) and
//! [`SCENE`](crate::scene::SCENE) (`crate::scene`); with `[record] states = true`, every `State`
//! message `launch` received ([`STATES`]). Each message's log time is its simulated
//! time; its publish time is the wall time since the run's start where the writer knows it,
//! else the simulated time. The resolved scenario is attached as `scenario.toml`, and
//! [`Recording::finish`] adds the rest of what the summary is computed from as the metadata
//! record `flotilla.run` (`crate::replay`), so that the file alone gives the summary back.
//!
//! Messages are written in chunks of at most [`CHUNK_BYTES`] straight to the file, so a process
//! killed mid-run leaves every finished chunk readable; [`Recording::finish`] writes the summary
//! and footer that make the file indexed. Every message written is also handed to the
//! recording's [`Tap`]s (the live view, the watch keys), after it went to the file.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Duration;

use laws::Scenario;
use rundata::{Event, RunRecord, Sample, TimingsRecord};
use serde::Serialize;
use wire::{Counters, Decision, Phase, Sender};

use crate::scene::{self, Body};
use crate::{RunData, RunEnd, Timings};

/// The telemetry channel's topic.
pub const TELEMETRY: &str = "/flotilla/telemetry";
/// The events channel's topic.
pub const EVENTS: &str = "/flotilla/events";
/// The status channel's topic.
pub const STATUS: &str = "/flotilla/status";
/// The decisions channel's topic.
pub const DECISIONS: &str = "/flotilla/decisions";
/// The states channel's topic (`[record] states = true`, launch only).
pub const STATES: &str = "/flotilla/states";
/// The most bytes of messages held in memory before a chunk goes to the file: what a killed
/// process can lose at most.
pub const CHUNK_BYTES: u64 = 64 * 1024;

const TELEMETRY_SCHEMA: &str = r#"{"title":"flotilla.Telemetry","description":"One agent's record at one control update: a row of telemetry.csv","type":"object","properties":{"time":{"type":"number","description":"simulated time, s"},"tick":{"type":"integer"},"agent":{"type":"integer","minimum":1},"xi":{"type":"array","items":{"type":"number"},"description":"the agent's information state"},"vehicle":{"type":"object","properties":{"state":{"type":"array","items":{"type":"number"}},"desired":{"type":"array","items":{"type":"number"}},"controls":{"type":"array","items":{"type":"number"}},"tracking_error":{"type":"number"},"goal_error":{"type":"number"},"sync_error":{"type":"number"}},"required":["state","desired","controls","tracking_error","goal_error","sync_error"]}},"required":["time","tick","agent","xi"]}"#;
const EVENT_SCHEMA: &str = r#"{"title":"flotilla.Event","description":"A line of events.jsonl","type":"object","properties":{"time":{"type":"number","description":"simulated time, s"},"tick":{"type":"integer"},"kind":{"type":"string"},"agent":{"type":"integer","minimum":1},"agents":{"type":"integer"},"graph":{"type":"integer"},"index":{"type":"integer"}},"required":["time","tick","kind"]}"#;
const STATUS_SCHEMA: &str = r#"{"title":"flotilla.Status","description":"A status an agent or the supervisor published","type":"object","properties":{"sender":{"type":"string"},"stamp":{"type":"integer"},"time":{"type":"number"},"phase":{"type":"string","enum":["Ready","Running","Holding","Finished"]},"counters":{"type":"object","properties":{"sent":{"type":"integer"},"received":{"type":"integer"},"dropped":{"type":"integer"},"rejected":{"type":"integer"},"bytes_sent":{"type":"integer"}}},"telemetry_sent":{"type":"integer"}},"required":["sender","stamp","time","phase","counters","telemetry_sent"]}"#;
const DECISION_SCHEMA: &str = r#"{"title":"flotilla.Decision","description":"A decision of the supervisor's sequencer","type":"object","properties":{"check_stamp":{"type":"integer"},"current":{"type":"integer"},"current_start":{"type":"integer"},"pending":{"type":["array","null"],"items":{"type":"integer"}},"completed":{"type":"integer"}},"required":["check_stamp","current","current_start","pending","completed"]}"#;

const STATE_SCHEMA: &str = r#"{"title":"flotilla.State","description":"A State message an agent published (its information state at a tick)","type":"object","properties":{"agent":{"type":"integer","minimum":1},"stamp":{"type":"integer"},"time":{"type":"number","description":"simulated time, s"},"xi":{"type":"array","items":{"type":"number"}}},"required":["agent","stamp","time","xi"]}"#;

/// Every channel of a recording: topic, schema name, JSON schema.
pub const CHANNELS: [(&str, &str, &str); 7] = [
    (TELEMETRY, "flotilla.Telemetry", TELEMETRY_SCHEMA),
    (EVENTS, "flotilla.Event", EVENT_SCHEMA),
    (STATUS, "flotilla.Status", STATUS_SCHEMA),
    (DECISIONS, "flotilla.Decision", DECISION_SCHEMA),
    (
        scene::TRANSFORMS,
        "foxglove.FrameTransforms",
        scene::TRANSFORMS_SCHEMA,
    ),
    (scene::SCENE, "foxglove.SceneUpdate", scene::SCENE_SCHEMA),
    (STATES, "flotilla.State", STATE_SCHEMA),
];

/// Whoever follows a recording as it is written: each message once, in the order written,
/// after it went to the file. It must return at once (it runs inside the recorder).
pub trait Tap: Send {
    /// One message: its channel's topic (one of [`CHANNELS`]), log time (simulated, ns) and
    /// JSON text.
    fn message(&mut self, topic: &'static str, log_time_ns: u64, json: &[u8]);
}

/// The name of the attachment that holds the resolved scenario.
pub const SCENARIO_ATTACHMENT: &str = "scenario.toml";
/// The name of the metadata record that holds the [`RunRecord`] (as JSON, key `json`).
pub const RUN_METADATA: &str = "flotilla.run";

/// The signals that stop a launch (`RunEnd::Interrupted`), by name.
pub const SIGNALS: [&str; 3] = ["SIGINT", "SIGTERM", "SIGHUP"];

/// The record of a run, for its recording.
pub fn run_record(run: &RunData<'_>) -> RunRecord {
    RunRecord {
        detections: run.detections.to_vec(),
        counters: run.counters,
        wall_seconds: run.wall_seconds,
        timings: match run.timings {
            Timings::Reference => TimingsRecord::Reference,
            Timings::Launched { lives, run_seconds } => TimingsRecord::Launched {
                lives: lives.to_vec(),
                run_seconds,
            },
        },
        compared_with_reference: run.reference.is_some(),
        interrupted_by: match run.end {
            RunEnd::Complete | RunEnd::Stopped { .. } => None,
            RunEnd::Interrupted { signal } => Some(signal.to_owned()),
        },
        stopped_by: match run.end {
            RunEnd::Complete | RunEnd::Interrupted { .. } => None,
            RunEnd::Stopped { reason } => Some(reason.to_owned()),
        },
    }
}

/// Why `run.mcap` could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct RecordingError {
    /// The file.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: mcap::McapError,
}

/// A status as recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StatusEntry {
    /// Who published it: `agent <i>` or `supervisor`.
    #[serde(serialize_with = "sender_name")]
    pub sender: Sender,
    /// Its stamp (tick).
    pub stamp: u64,
    /// Its simulated time, s.
    pub time: f64,
    /// The phase it reported.
    pub phase: Phase,
    /// Its counters.
    pub counters: Counters,
    /// Telemetry messages it had published.
    pub telemetry_sent: u64,
}

fn sender_name<S: serde::Serializer>(sender: &Sender, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&sender.to_string())
}

/// The channel ids of one recording, in the order of [`CHANNELS`].
type Channels = [u16; CHANNELS.len()];

const TELEMETRY_CHANNEL: usize = 0;
const EVENTS_CHANNEL: usize = 1;
const STATUS_CHANNEL: usize = 2;
const DECISIONS_CHANNEL: usize = 3;
const TRANSFORMS_CHANNEL: usize = 4;
const SCENE_CHANNEL: usize = 5;
const STATES_CHANNEL: usize = 6;

/// `run.mcap` being written.
pub struct Recording {
    writer: mcap::Writer<File>,
    channels: Channels,
    sequence: u32,
    path: PathBuf,
    body: Option<Body>,
    taps: Vec<Box<dyn Tap>>,
}

impl std::fmt::Debug for Recording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording")
            .field("path", &self.path)
            .field("messages", &self.sequence)
            .finish()
    }
}

impl Recording {
    /// Creates `path`, declares the channels and attaches the resolved scenario.
    ///
    /// ```
    /// let dir = std::env::temp_dir().join(format!("flotilla-recording-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir).unwrap();
    /// let scenario = laws::Scenario::from_toml_str(include_str!("../../../scenarios/consensus-six.toml"), "consensus-six.toml").unwrap();
    /// let recording = record::Recording::create(&dir.join("run.mcap"), &scenario).unwrap();
    /// recording.finish(None).unwrap();
    /// assert!(std::fs::metadata(dir.join("run.mcap")).unwrap().len() > 0);
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn create(path: &Path, scenario: &Scenario) -> Result<Self, RecordingError> {
        let file = File::create(path).map_err(|e| RecordingError {
            path: path.to_path_buf(),
            source: e.into(),
        })?;
        Self::new(file, path.to_path_buf(), scenario)
    }

    /// [`Recording::create`] into `file`, already created (a run folder creates its files
    /// through its directory handle); `path` names it in messages.
    pub fn new(file: File, path: PathBuf, scenario: &Scenario) -> Result<Self, RecordingError> {
        let failed = |source| RecordingError {
            path: path.clone(),
            source,
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .chunk_size(Some(CHUNK_BYTES))
            .profile("")
            .library(concat!("flotilla ", env!("CARGO_PKG_VERSION")))
            .create(file)
            .map_err(failed)?;
        let mut channels: Channels = [0; CHANNELS.len()];
        for (id, (topic, name, schema)) in channels.iter_mut().zip(CHANNELS) {
            let schema = writer
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(failed)?;
            *id = writer
                .add_channel(schema, topic, "json", &BTreeMap::new())
                .map_err(failed)?;
        }
        writer
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: SCENARIO_ATTACHMENT.to_owned(),
                media_type: "application/toml".to_owned(),
                data: std::borrow::Cow::Owned(scenario.to_resolved_toml().into_bytes()),
            })
            .map_err(failed)?;
        Ok(Self {
            writer,
            channels,
            sequence: 0,
            path,
            body: scene::body(scenario),
            taps: Vec::new(),
        })
    }

    /// Hands every message written from now on to `tap` too.
    pub fn add_tap(&mut self, tap: Box<dyn Tap>) {
        self.taps.push(tap);
    }

    /// Records a telemetry sample; `wall` is the wall time since the run's start, if known.
    pub fn telemetry(
        &mut self,
        sample: &Sample,
        wall: Option<Duration>,
    ) -> Result<(), RecordingError> {
        self.write(TELEMETRY_CHANNEL, sample.time, wall, sample)?;
        if let Some(pose) = self.body.and_then(|b| scene::pose(b, sample)) {
            let transforms = scene::transforms(sample, &pose);
            self.write(TRANSFORMS_CHANNEL, sample.time, wall, &transforms)?;
            self.write(
                SCENE_CHANNEL,
                sample.time,
                wall,
                &scene::scene(sample, &pose),
            )?;
        }
        Ok(())
    }

    /// Records a `State` message agent `agent` published: its ξ at `stamp`.
    pub fn state(
        &mut self,
        agent: wire::AgentId,
        stamp: u64,
        time: f64,
        xi: &[f64],
        wall: Option<Duration>,
    ) -> Result<(), RecordingError> {
        #[derive(Serialize)]
        struct StateEntry<'a> {
            agent: u32,
            stamp: u64,
            time: f64,
            xi: &'a [f64],
        }
        let entry = StateEntry {
            agent: agent.get(),
            stamp,
            time,
            xi,
        };
        self.write(STATES_CHANNEL, time, wall, &entry)
    }

    /// Records an event (as its line of `events.jsonl`).
    pub fn event(&mut self, event: &Event) -> Result<(), RecordingError> {
        self.write(EVENTS_CHANNEL, event.time, None, event)
    }

    /// Records a status.
    pub fn status(
        &mut self,
        status: &StatusEntry,
        wall: Option<Duration>,
    ) -> Result<(), RecordingError> {
        self.write(STATUS_CHANNEL, status.time, wall, status)
    }

    /// Records a decision of the supervisor, taken at simulated time `time`.
    pub fn decision(
        &mut self,
        decision: &Decision,
        time: f64,
        wall: Option<Duration>,
    ) -> Result<(), RecordingError> {
        self.write(DECISIONS_CHANNEL, time, wall, decision)
    }

    /// Writes the run's record (what the summary is computed from besides the messages, when
    /// the run got that far), the last chunk, the summary and the footer.
    pub fn finish(mut self, run: Option<&crate::RunData<'_>>) -> Result<(), RecordingError> {
        let path = self.path.clone();
        let failed = |source| RecordingError {
            path: path.clone(),
            source,
        };
        if let Some(run) = run {
            let record = run_record(run);
            let json = serde_json::to_string(&record)
                .map_err(|e| failed(std::io::Error::other(e).into()))?;
            self.writer
                .write_metadata(&mcap::records::Metadata {
                    name: RUN_METADATA.to_owned(),
                    metadata: BTreeMap::from([("json".to_owned(), json)]),
                })
                .map_err(failed)?;
        }
        self.writer.finish().map(|_| ()).map_err(failed)
    }

    fn write(
        &mut self,
        channel: usize,
        time: f64,
        wall: Option<Duration>,
        message: &impl Serialize,
    ) -> Result<(), RecordingError> {
        let failed = |source| RecordingError {
            path: self.path.clone(),
            source,
        };
        let data =
            serde_json::to_vec(message).map_err(|e| failed(std::io::Error::other(e).into()))?;
        let log_time = nanoseconds(time);
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time,
            publish_time: wall.map_or(log_time, |w| {
                u64::try_from(w.as_nanos()).unwrap_or(u64::MAX)
            }),
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(failed)?;
        let topic = CHANNELS[channel].0;
        for tap in &mut self.taps {
            tap.message(topic, log_time, &data);
        }
        Ok(())
    }
}

/// A recording that goes on until a write fails, and then keeps the failure for whoever ends
/// the run (a recording's failure must stop the run, never be a silent loss).
#[derive(Debug)]
pub enum Live {
    /// Being written (boxed: the writer's buffers are large beside a failure).
    Writing(Box<Recording>),
    /// A write failed; nothing more is written.
    Failed(RecordingError),
    /// Finished, or its failure taken.
    Closed,
}

impl Live {
    /// Applies `what` to the recording, if it is still being written; a failure ends it.
    pub fn write(&mut self, what: impl FnOnce(&mut Recording) -> Result<(), RecordingError>) {
        if let Live::Writing(recording) = self
            && let Err(e) = what(recording)
        {
            *self = Live::Failed(e);
        }
    }

    /// The failure, if a write failed (once: it is taken).
    pub fn take_failure(&mut self) -> Option<RecordingError> {
        match std::mem::replace(self, Live::Closed) {
            Live::Failed(e) => Some(e),
            other => {
                *self = other;
                None
            }
        }
    }

    /// Finishes the recording with the run's record: its summary and footer, or the failure
    /// that ended it.
    pub fn finish(&mut self, run: Option<&crate::RunData<'_>>) -> Result<(), RecordingError> {
        match std::mem::replace(self, Live::Closed) {
            Live::Writing(recording) => recording.finish(run),
            Live::Failed(e) => Err(e),
            Live::Closed => Ok(()),
        }
    }
}

/// Seconds as whole nanoseconds (negative or non-finite times as 0).
fn nanoseconds(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * 1e9).round() as u64
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rundata::EventKind;
    use wire::AgentId;

    fn sample(agent: u32, tick: u64) -> Sample {
        Sample {
            agent: AgentId::new(agent).expect("agent ids start at 1"),
            tick,
            time: tick as f64 * 0.01,
            xi: vec![tick as f64, 0.5],
            vehicle: None,
        }
    }

    fn six() -> Scenario {
        Scenario::from_toml_str(
            include_str!("../../../scenarios/consensus-six.toml"),
            "consensus-six.toml",
        )
        .expect("a shipped scenario")
    }

    fn dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("flotilla-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        dir
    }

    /// (topic, JSON) of every message the mcap crate's reader finds, until the first error.
    fn read_back(bytes: &[u8]) -> Vec<(String, serde_json::Value)> {
        mcap::MessageStream::new(bytes)
            .expect("an MCAP file")
            .map_while(Result::ok)
            .map(|m| {
                (
                    m.channel.topic.clone(),
                    serde_json::from_slice(&m.data).expect("JSON messages"),
                )
            })
            .collect()
    }

    #[test]
    fn a_finished_recording_reads_back_with_its_channels_schemas_and_messages() {
        let dir = dir("recording-finished");
        let path = dir.join("run.mcap");
        let mut recording = Recording::create(&path, &six()).expect("create");
        for tick in 0..100 {
            for agent in 1..=3 {
                recording
                    .telemetry(&sample(agent, tick), Some(Duration::from_millis(tick)))
                    .expect("telemetry");
            }
        }
        let event = Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start { agents: 3 },
        };
        recording.event(&event).expect("event");
        recording.finish(None).expect("finish");
        let bytes = std::fs::read(&path).expect("read");
        let summary = mcap::Summary::read(&bytes)
            .expect("a summary")
            .expect("a finished file has one");
        let mut topics: Vec<(String, String, String)> = summary
            .channels
            .values()
            .map(|c| {
                let schema = c.schema.as_ref().expect("a schema");
                (
                    c.topic.clone(),
                    schema.name.clone(),
                    schema.encoding.clone(),
                )
            })
            .collect();
        topics.sort();
        assert_eq!(
            topics,
            [
                (DECISIONS, "flotilla.Decision"),
                (EVENTS, "flotilla.Event"),
                (scene::SCENE, "foxglove.SceneUpdate"),
                (STATES, "flotilla.State"),
                (STATUS, "flotilla.Status"),
                (TELEMETRY, "flotilla.Telemetry"),
                (scene::TRANSFORMS, "foxglove.FrameTransforms"),
            ]
            .map(|(t, n)| (t.to_owned(), n.to_owned(), "jsonschema".to_owned()))
        );
        let messages = read_back(&bytes);
        let telemetry: Vec<&serde_json::Value> = messages
            .iter()
            .filter(|(t, _)| t == TELEMETRY)
            .map(|(_, v)| v)
            .collect();
        assert_eq!(telemetry.len(), 300);
        assert_eq!(telemetry[4]["agent"], 2);
        assert_eq!(telemetry[4]["tick"], 1);
        assert_eq!(telemetry[4]["xi"], serde_json::json!([1.0, 0.5]));
        let events: Vec<&serde_json::Value> = messages
            .iter()
            .filter(|(t, _)| t == EVENTS)
            .map(|(_, v)| v)
            .collect();
        assert_eq!(events, [&serde_json::to_value(&event).expect("json")]);
        let transforms = messages
            .iter()
            .filter(|(t, _)| t == scene::TRANSFORMS)
            .count();
        assert_eq!(transforms, 0, "information-only agents have no pose");
        let attachments: Vec<String> = mcap::read::LinearReader::new(&bytes)
            .expect("an MCAP file")
            .filter_map(|r| match r.expect("a record") {
                mcap::records::Record::Attachment { header, .. } => Some(header.name),
                _ => None,
            })
            .collect();
        assert_eq!(attachments, [SCENARIO_ATTACHMENT]);
        std::fs::remove_dir_all(&dir).expect("clean up");
    }

    #[test]
    fn a_recording_cut_off_mid_chunk_reads_back_up_to_its_last_whole_chunk() {
        let dir = dir("recording-cut");
        let path = dir.join("run.mcap");
        let mut recording = Recording::create(&path, &six()).expect("create");
        let mut written = 0;
        // Several chunks' worth, then the process "dies": no finish.
        while std::fs::metadata(&path).expect("file").len() < 3 * CHUNK_BYTES {
            recording
                .telemetry(&sample(1, written), None)
                .expect("telemetry");
            written += 1;
        }
        let on_disk = std::fs::read(&path).expect("read");
        drop(recording);
        let read: Vec<_> = read_back(&on_disk)
            .into_iter()
            .filter(|(t, _)| t == TELEMETRY)
            .collect();
        assert!(
            read.len() as u64 > written / 2 && (read.len() as u64) < written,
            "{} of {written} messages readable",
            read.len()
        );
        // What is readable is the beginning, in order.
        for (i, (_, m)) in read.iter().enumerate() {
            assert_eq!(m["tick"], i as u64);
        }
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
