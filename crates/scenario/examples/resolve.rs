//! Prints the resolved form of a scenario file, or its error: `cargo run -p scenario --example
//! resolve -- scenarios/consensus-six.toml`. (The library itself never opens files.)

use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: resolve SCENARIO.toml");
        return ExitCode::from(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    match scenario::Scenario::from_toml_str(&text, &path) {
        Ok(s) => {
            print!("{}", s.to_resolved_toml());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}
