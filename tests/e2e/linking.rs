//! How the executable is linked: what a running `flotilla` process maps (src/maths.rs).

#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn a_flotilla_process_maps_no_system_maths_library() {
    let (router, _endpoint, _lines) =
        crate::support::start_router(&["--listen", "tcp/127.0.0.1:0"]);
    let maps = std::fs::read_to_string(format!("/proc/{}/maps", router.0.id()))
        .expect("the router's memory map");
    let libraries: Vec<&str> = maps
        .lines()
        .filter_map(|line| line.split_whitespace().nth(5))
        .filter(|path| path.contains(".so"))
        .collect();
    assert!(
        libraries.iter().any(|path| path.contains("/libc.so")),
        "the map lists the shared libraries: {libraries:?}"
    );
    assert!(
        !libraries.iter().any(|path| path.contains("/libm.so")),
        "a dependency calls a C maths function that src/maths.rs does not define, so the \
         executable loads libm.so again (add it there): {libraries:?}"
    );
}
