//! End-to-end tests, one binary: each module starts the real `flotilla` binary — a launcher with
//! its router, supervisor and agent processes — in a fresh run folder, waits on events (exits,
//! files, log lines; never a fixed sleep) and checks what it wrote and that no process is left.

mod bounded;
mod chaos;
mod cli;
mod consensus;
mod delay;
mod double_integrator;
mod edges;
mod ends;
mod faults;
mod flood;
mod formation;
mod hostile;
mod linking;
mod multihost;
mod python;
mod recording;
mod router;
mod secure;
mod shipped;
mod signals;
mod slurm;
mod study;
mod support;
mod sweep;
mod theory;
mod topologies;
mod uavs;
mod wall;
mod wall_vehicles;
mod watchers;
