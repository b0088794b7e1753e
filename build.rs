//! Links the `flotilla` executable at a fixed address (not position-independent) on Linux with
//! glibc (the musl targets link statically, `-static-pie`, and are left as they are).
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
    let env_is = |key: &str, value: &str| std::env::var(key).is_ok_and(|v| v == value);
    let linux_glibc =
        env_is("CARGO_CFG_TARGET_OS", "linux") && env_is("CARGO_CFG_TARGET_ENV", "gnu");
    let position_independent = env_is("FLOTILLA_PIE", "1");
    if linux_glibc && !position_independent {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
