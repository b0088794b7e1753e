//! Pure control laws and vehicle models of W. Ren's dissertation (BYU, 2004).
//!
//! Every law is a plain function or a small struct with the equation number it implements in
//! its doc comment. Nothing here does I/O, reads a clock or knows about processes: the
//! reference simulator and the agent runtime both call these functions, which is what makes a
//! distributed run reproduce the centralized one.
//!
//! | module | dissertation |
//! |---|---|
//! | [`consensus`] | (3.1) discrete, (3.3) continuous, (3.7) dynamic consensus |
//! | [`law`] | the per-agent law interface every agent kind implements and every clock drives |
//! | [`double_integrator`] | double-integrator consensus, the final chapter's extension (Ren 2008) |
//! | [`links`] | receiver-side link impairments: dropout, delay, noise (Sec. 3.1's imperfect links) |
//! | [`integrate`] | RK4 and Euler steps used by the plants |
//! | [`attitude`] | Sec. 4.2.1 quaternion conventions on nalgebra's `UnitQuaternion` |
//! | [`virtual_structure`] | the coordination vector ξ, (4.1), (4.2), (4.8)–(4.11) |
//! | [`spacecraft`] | (4.3), (4.4), force (4.6) and torque (4.7) with saturation |
//! | [`formation`] | E_G, E_S, coordination error, V of (4.12), gain design of Sec. 4.2.3 |
//! | [`sequencer`] | the discrete-event pattern supervisor G of Figs. 4.2/4.3 |
//! | [`satisficing`] | Sec. 4.3: (4.21)–(4.25), (4.29)–(4.31) |
//! | [`unicycle`] | unicycle kinematics and the off-axis point linearisation of Sec. 4.3.3 |
//! | [`uav`] | Sec. 5.2: (5.1)–(5.35) |
//! | [`robot`] | Sec. 5.3: (5.43)–(5.62) |
//! | [`trajectory`] | reference trajectories inside the constraints (5.5)/(5.47) |
//! | [`disturbance`] | measurement noise and input uncertainty (Lemmas 5.2.4/5.2.5) |

pub mod attitude;
pub mod consensus;
pub mod disturbance;
pub mod double_integrator;
pub mod formation;
pub mod integrate;
pub mod law;
pub mod links;
pub mod robot;
pub mod satisficing;
pub mod sequencer;
pub mod spacecraft;
pub mod trajectory;
pub mod uav;
pub mod unicycle;
pub mod virtual_structure;
