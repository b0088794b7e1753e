//! Proptest strategies over every message kind, and access to every float in a message.

use crate::AgentId;
use crate::message::{
    AgentEvent, Command, Counters, Decision, Header, Measures, Message, Phase, RunOrigin, Sender,
    VehicleSample,
};
use crate::timing::{AgentTiming, LinkAge, Quantiles, SlowTick, UpdateCounts};
use proptest::prelude::*;

/// Finite floats of every magnitude, both signs, zeros and subnormals.
pub fn arb_finite() -> impl Strategy<Value = f64> {
    prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO
}

fn arb_vec() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(arb_finite(), 0..16)
}

fn arb_header(sender: impl Strategy<Value = Sender>) -> impl Strategy<Value = Header> {
    (
        "[A-Za-z0-9._-]{1,24}",
        sender,
        any::<u64>(),
        arb_finite(),
        any::<u64>(),
    )
        .prop_map(|(run, sender, stamp, time, sent_us)| {
            Header::new(run, sender, stamp, time).sent_at(sent_us)
        })
}

fn arb_agent_header() -> impl Strategy<Value = Header> {
    arb_header((1..=u32::MAX).prop_map(Sender::Agent))
}

fn arb_vehicle() -> impl Strategy<Value = VehicleSample> {
    (
        arb_vec(),
        arb_vec(),
        arb_vec(),
        arb_finite(),
        arb_finite(),
        arb_finite(),
    )
        .prop_map(
            |(state, desired, controls, tracking_error, goal_error, sync_error)| VehicleSample {
                state,
                desired,
                controls,
                tracking_error,
                goal_error,
                sync_error,
            },
        )
}

fn arb_phase() -> impl Strategy<Value = Phase> {
    prop_oneof![
        Just(Phase::Ready),
        Just(Phase::Running),
        Just(Phase::Holding),
        Just(Phase::Finished)
    ]
}

fn arb_command() -> impl Strategy<Value = Command> {
    prop_oneof![
        (any::<u64>(), any::<u64>(), any::<u64>()).prop_map(
            |(start_stamp, clock, monotonic_ns)| {
                Command::Start {
                    start_stamp,
                    origin: RunOrigin {
                        clock,
                        monotonic_ns,
                    },
                }
            }
        ),
        (any::<u32>(), any::<u64>())
            .prop_map(|(index, start_stamp)| Command::Pattern { index, start_stamp }),
        Just(Command::Finish),
        any::<u64>().prop_map(|stamp| Command::Resume { stamp }),
        arb_decision().prop_map(Command::Decision),
        (any::<u32>(), any::<u64>()).prop_map(|(agent, wall_ms)| Command::Fault {
            agent,
            fault: crate::SelfFault::Freeze { wall_ms },
        }),
    ]
}

fn arb_decision() -> impl Strategy<Value = Decision> {
    (
        any::<u64>(),
        any::<u32>(),
        any::<u64>(),
        any::<Option<(u32, u64)>>(),
        any::<u32>(),
    )
        .prop_map(
            |(check_stamp, current, current_start, pending, completed)| Decision {
                check_stamp,
                current,
                current_start,
                pending,
                completed,
            },
        )
}

fn arb_quantiles() -> impl Strategy<Value = Quantiles> {
    (any::<u64>(), arb_finite(), arb_finite(), arb_finite()).prop_map(
        |(count, p50_s, p99_s, max_s)| Quantiles {
            count,
            p50_s,
            p99_s,
            max_s,
        },
    )
}

fn arb_timing() -> impl Strategy<Value = AgentTiming> {
    let link = (1..=u32::MAX, arb_quantiles()).prop_map(|(from, age_s)| LinkAge {
        from: AgentId::new(from).expect("not zero"),
        age_s,
    });
    (
        (any::<u64>(), arb_finite(), arb_finite()),
        any::<[u64; 4]>(),
        (arb_quantiles(), arb_quantiles()),
        proptest::collection::vec(link, 0..4),
        prop::option::of((any::<u64>(), arb_finite())),
    )
        .prop_map(
            |((ticks, wall_s, busy_s), u, (period_s, lateness_s), links, slowest)| AgentTiming {
                ticks,
                wall_s,
                busy_s,
                updates: UpdateCounts {
                    due: u[0],
                    done: u[1],
                    late: u[2],
                    missed: u[3],
                },
                period_s,
                lateness_s,
                links,
                slowest_tick: slowest.map(|(tick, busy_s)| SlowTick { tick, busy_s }),
            },
        )
}

fn arb_event() -> impl Strategy<Value = AgentEvent> {
    let agent = 1..=u32::MAX;
    prop_oneof![
        agent
            .clone()
            .prop_map(|agent| AgentEvent::NeighbourLost { agent }),
        agent
            .clone()
            .prop_map(|agent| AgentEvent::NeighbourJoined { agent }),
        (agent.clone(), agent).prop_map(|(from, to)| AgentEvent::RingHealed { from, to }),
        any::<u32>().prop_map(|graph| AgentEvent::TopologySwitched { graph }),
        any::<u32>().prop_map(|index| AgentEvent::PatternReached { index }),
    ]
}

/// Valid messages of every kind (finite numbers, senders allowed for their kind).
pub fn arb_message() -> impl Strategy<Value = Message> {
    let status_sender = prop_oneof![
        (1..=u32::MAX).prop_map(Sender::Agent),
        Just(Sender::Supervisor)
    ];
    let command_sender = prop_oneof![Just(Sender::Supervisor), Just(Sender::Launcher)];
    prop_oneof![
        (arb_agent_header(), arb_vec()).prop_map(|(header, xi)| Message::State { header, xi }),
        (
            arb_agent_header(),
            arb_vec(),
            prop::option::of(arb_vehicle())
        )
            .prop_map(|(header, xi, vehicle)| Message::Telemetry {
                header,
                xi,
                vehicle
            }),
        (
            arb_header(status_sender),
            arb_phase(),
            prop::option::of(any::<u32>()),
            (arb_finite(), arb_finite(), arb_finite()),
            any::<[u64; 5]>(),
            any::<u64>(),
            prop::option::of(arb_decision()),
            prop::option::of(arb_timing()),
        )
            .prop_map(
                |(header, phase, pattern, m, c, telemetry_sent, decision, timing)| {
                    Message::Status {
                        header,
                        phase,
                        pattern,
                        measures: Measures {
                            goal_error: m.0,
                            sync_error: m.1,
                            tracking_error: m.2,
                        },
                        counters: Counters {
                            sent: c[0],
                            received: c[1],
                            dropped: c[2],
                            rejected: c[3],
                            bytes_sent: c[4],
                        },
                        telemetry_sent,
                        decision,
                        timing,
                    }
                }
            ),
        (arb_agent_header(), any::<u64>()).prop_map(|(header, start_stamp)| Message::Join {
            header,
            start_stamp
        }),
        (arb_header(command_sender), arb_command())
            .prop_map(|(header, command)| Message::Command { header, command }),
        (arb_agent_header(), arb_event())
            .prop_map(|(header, event)| Message::Event { header, event }),
        (arb_agent_header(), any::<u64>())
            .prop_map(|(header, from_stamp)| Message::Replay { header, from_stamp }),
    ]
}

/// Mutable references to every float in a message (at least the header's time).
pub fn float_slots(message: &mut Message) -> Vec<&mut f64> {
    match message {
        Message::State { header, xi } => {
            let mut slots = vec![&mut header.time];
            slots.extend(xi.iter_mut());
            slots
        }
        Message::Telemetry {
            header,
            xi,
            vehicle,
        } => {
            let mut slots = vec![&mut header.time];
            slots.extend(xi.iter_mut());
            if let Some(v) = vehicle {
                slots.extend(v.state.iter_mut());
                slots.extend(v.desired.iter_mut());
                slots.extend(v.controls.iter_mut());
                slots.push(&mut v.tracking_error);
                slots.push(&mut v.goal_error);
                slots.push(&mut v.sync_error);
            }
            slots
        }
        Message::Status {
            header,
            measures,
            timing,
            ..
        } => {
            let mut slots = vec![
                &mut header.time,
                &mut measures.goal_error,
                &mut measures.sync_error,
                &mut measures.tracking_error,
            ];
            if let Some(t) = timing {
                slots.extend([&mut t.wall_s, &mut t.busy_s]);
                for q in [&mut t.period_s, &mut t.lateness_s]
                    .into_iter()
                    .chain(t.links.iter_mut().map(|l| &mut l.age_s))
                {
                    slots.extend([&mut q.p50_s, &mut q.p99_s, &mut q.max_s]);
                }
                if let Some(slow) = &mut t.slowest_tick {
                    slots.push(&mut slow.busy_s);
                }
            }
            slots
        }
        Message::Join { header, .. }
        | Message::Command { header, .. }
        | Message::Event { header, .. }
        | Message::Replay { header, .. } => vec![&mut header.time],
    }
}
