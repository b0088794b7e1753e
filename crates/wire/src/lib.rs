//! Flotilla's messages, their one codec and the key expressions.
//!
//! Pure: no I/O, no runtime. The transport moves opaque bytes; this crate gives them meaning.
//!
//! - [`message`]: the [`Message`] enum and the [`Header`] every message carries;
//! - [`codec`]: [`encode`] / [`decode`], the only way messages become bytes and back
//!   (frame = magic + [`PROTOCOL_VERSION`] + postcard body, at most [`MAX_MESSAGE_BYTES`]);
//! - [`validate`](mod@validate): [`validate()`] / [`accept`] — run id, sender, finiteness;
//! - [`timing`]: the [`AgentTiming`] an agent reports in its status;
//! - [`keys`]: every key expression under `flotilla/<run-id>/…`, and [`keys::parse`].
//!
//! The protocol is described in `docs/PROTOCOL.md`.
//!
//! ```
//! use wire::{accept, encode, keys, Expected, Header, Message, Sender};
//! let run = keys::RunId::new("demo")?;
//! let key = keys::state(&run, wire::AgentId::new(1).unwrap());
//! let frame = encode(&Message::State { header: Header::new("demo", Sender::Agent(1), 0, 0.0), xi: vec![0.1] });
//! let message = accept(&frame, &Expected::for_key(&run, &key))?;
//! assert_eq!(message.header().stamp, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod agent_id;
pub mod codec;
mod finite;
pub mod keys;
pub mod message;
pub mod timing;
pub mod validate;

#[cfg(test)]
mod test_support;

pub use agent_id::AgentId;
pub use codec::{DecodeError, MAGIC, MAX_MESSAGE_BYTES, PROTOCOL_VERSION, decode, encode};
pub use message::{
    AgentEvent, Command, Counters, Decision, Header, Measures, Message, MessageKind, Phase,
    RunOrigin, SelfFault, Sender, VehicleSample,
};
pub use timing::{AgentTiming, LinkAge, Quantiles, SlowTick, UpdateCounts};
pub use validate::{Expected, InboundError, Rejection, accept, validate};
