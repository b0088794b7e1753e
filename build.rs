//! `flotilla-python` finds the libpython it was linked with: an rpath to the library of the
//! interpreter PyO3 built against (`PYO3_PYTHON`, else `python3` on the PATH), so the dynamic
//! loader does not pick another installation's library of the same name first. `flotilla`
//! itself links no libpython.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
    if let Some(lib_dir) = pyo3_build_config::get().lib_dir() {
        println!("cargo:rustc-link-arg-bin=flotilla-python=-Wl,-rpath,{lib_dir}");
    }
}
