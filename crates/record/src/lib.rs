//! The run folder: summary, events, telemetry and plots.
