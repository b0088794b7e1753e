//! How the `flotilla` executable is linked, so that the many agent processes of a run share
//! as much of it as they can and map little more than what they run (docs/PERFORMANCE.md,
//! "Processes and memory").
//!
//! **At a fixed address** (not position-independent) on Linux with glibc; the musl targets link
//! statically, `-static-pie`, and are left as they are. The dynamic loader relocates a
//! position-independent executable at every start: it writes the load address into each pointer
//! of the executable's relocated read-only data (vtables, tables of strings, panic locations;
//! 0.75 MiB of `.data.rel.ro` here), so every process holds a private copy of those pages, about
//! half of an agent's own memory. Linked at a fixed address the pages need no writing and stay
//! shared with the file, one copy for all the processes of a run. The price: address-space
//! randomisation still moves the stack, the heap and the shared libraries, but no longer the
//! executable's own code and data (docs/SECURITY.md). `FLOTILLA_PIE=1` at build time keeps the
//! executable position-independent.
//!
//! **Agent code first.** A process's resident set counts every window of the executable it ever
//! runs code in (the kernel maps the pages around each page fault, and a whole large folio of
//! the page cache where one fits), and an agent's functions lay scattered over the whole of
//! `.text`. In a release build for x86-64 Linux with glibc, whose linker is LLD (the toolchain's
//! default there; not if the flags choose another with `-fuse-ld`, unless mold), the functions
//! that agent processes execute, listed in `tools/hot-text/agent-functions.txt` by
//! `tools/hot-text/profile.py`, are placed first and together (`--symbol-ordering-file`). A name
//! the build no longer has (after a toolchain or dependency update) is skipped: the build stays
//! correct, only less compact, until the list is made again.

//!
//! **`flotilla-python` finds the libpython it was linked with**: an rpath to the library of the
//! interpreter PyO3 built against (`PYO3_PYTHON`, else `python3` on the PATH), so the dynamic
//! loader does not pick another installation's library of the same name first. `flotilla`
//! itself links no libpython.

use std::path::Path;

/// The list of functions agent processes execute, relative to the package's root.
const AGENT_FUNCTIONS: &str = "tools/hot-text/agent-functions.txt";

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
    if let Some(lib_dir) = pyo3_build_config::get().lib_dir() {
        println!("cargo:rustc-link-arg-bin=flotilla-python=-Wl,-rpath,{lib_dir}");
    }
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
    // LLD and mold read a symbol ordering file; GNU ld, if a user's flags choose it, does not.
    let rustflags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    let linker_reads_orderings = !rustflags.split('\x1f').any(|flag| {
        flag.contains("fuse-ld=") && !flag.contains("fuse-ld=lld") && !flag.contains("fuse-ld=mold")
    });
    if linux_glibc
        && env_is("CARGO_CFG_TARGET_ARCH", "x86_64")
        && env_is("PROFILE", "release")
        && linker_reads_orderings
    {
        let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
        let list = Path::new(&root).join(AGENT_FUNCTIONS);
        println!("cargo:rerun-if-changed={}", list.display());
        if list.is_file() {
            println!(
                "cargo:rustc-link-arg-bins=-Wl,--symbol-ordering-file={}",
                list.display()
            );
            println!("cargo:rustc-link-arg-bins=-Wl,--no-warn-symbol-ordering");
        }
    }
}
