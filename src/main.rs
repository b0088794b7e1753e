//! `flotilla`: the command line (src/lib.rs), without Python; a scenario whose law is a Python
//! class re-executes it as `flotilla-python`.

fn main() -> std::process::ExitCode {
    flotilla::main()
}
