//! The interpreter PyO3 builds against (`PYO3_PYTHON`, else `python3` on the PATH): its
//! `sys.executable` for the crate (the embedded interpreter starts as that installation), and
//! an rpath to its library for the crate's own tests (the executable that embeds it,
//! `flotilla-python`, gets its rpath from the workspace's build script).

fn main() {
    let config = pyo3_build_config::get();
    println!(
        "cargo:rustc-env=FLOTILLA_PYTHON_EXECUTABLE={}",
        config.executable().unwrap_or_default()
    );
    pyo3_build_config::add_libpython_rpath_link_args();
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
}
