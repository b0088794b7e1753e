//! `flotilla-python`: the command line (src/lib.rs) with the Python host installed, so that
//! `[python]` laws run (crates/python). `flotilla` re-executes itself as this executable when a
//! scenario needs it; the agents of such a run are started from it.

fn main() -> std::process::ExitCode {
    python::install();
    flotilla::main()
}
