//! Links the `flotilla` executable at a fixed address (not position-independent) on Linux.
//!
//! The dynamic loader relocates a position-independent executable at every start: it writes
//! the load address into each pointer of the executable's relocated read-only data (vtables,
//! tables of strings, panic locations; 0.75 MiB of `.data.rel.ro` here), so every process
//! holds a private copy of those pages, about half of an agent's own memory. Linked at a fixed
//! address the pages need no writing and stay shared with the file, one copy for all the
//! processes of a run (docs/PERFORMANCE.md, "Processes and memory"). The price: address-space
//! randomisation still moves the stack, the heap and the shared libraries, but no longer the
//! executable's own code and data (docs/SECURITY.md). `FLOTILLA_PIE=1` at build time keeps the
//! executable position-independent.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=FLOTILLA_PIE");
    let linux = std::env::var("CARGO_CFG_TARGET_OS").is_ok_and(|os| os == "linux");
    let position_independent = std::env::var("FLOTILLA_PIE").is_ok_and(|v| v == "1");
    if linux && !position_independent {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
