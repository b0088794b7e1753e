//! Wiring an agent process: scenario + id + transport → its law (`laws::build_law`) on the
//! scenario's clock.

use std::sync::Arc;

use rules::WallClock;
use scenario::Mode;
use transport::Transport;

use crate::config::AgentConfig;
use crate::error::AgentError;
use crate::io::Io;
use crate::ticks::{AgentReport, Pace, TickLoop};

/// Runs one agent to the end of the run over `transport`.
///
/// Needs tokio's multi-thread runtime (Zenoh panics under the current-thread one).
pub async fn run(
    config: AgentConfig,
    transport: Arc<dyn Transport>,
) -> Result<AgentReport, AgentError> {
    let scenario = Arc::clone(config.scenario());
    let resumed = config.resume.as_ref().map(rules::Resume::resumed);
    let law = laws::build_law(&scenario, config.agent, resumed)?;
    let state_len = law.state().len();
    let watched = config.watched();
    let io = Io::open(
        transport,
        config.run_id.clone(),
        config.agent,
        state_len,
        &watched,
    )?;
    let pace = match scenario.run.mode {
        Mode::Stepped => Pace::Stepped,
        Mode::Wall => Pace::Wall(WallClock::of(&scenario)),
    };
    let (report, io) = TickLoop::new(config, law, io, pace).run().await?;
    io.close()?;
    Ok(report)
}
