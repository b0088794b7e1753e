//! The C maths library's functions, defined in the executable by the `libm` crate (Rust's port
//! of musl's), so that the program does not load the system's `libm.so`.
//!
//! Rust's `f64::sin`, `f64::atan2` and the rest, and so nalgebra's quaternions and every law,
//! call the C library's `sin`, `atan2`, …; whatever defines those symbols computes them. Defined
//! here, in the executable:
//!
//! - **the same bits on every machine.** glibc's implementations differ between versions in the
//!   last bit, so agents on two machines of a distributed run, or a run and its reference on
//!   another machine, could part in the last digit of a stepped run; these are one
//!   implementation, built into the binary.
//! - **smaller processes.** The linker drops `libm.so.6` from the executable's dependencies
//!   (`--as-needed`, rustc's default) once nothing is left for it to define, and each agent no
//!   longer maps the 0.6 MiB of it that it touched (docs/PERFORMANCE.md, "Processes and memory").
//!
//! The list is every function of `libm.so.6` that the build imported (`nm -D --undefined-only`
//! of the executable against its symbols); a dependency that calls another one brings `libm.so`
//! back, which the end-to-end test `a_flotilla_process_maps_no_system_maths_library` reports.
//! Only on Linux with glibc, where that is measured; elsewhere the platform's library stays.

#![cfg(all(target_os = "linux", target_env = "gnu"))]

/// Defines `extern "C" fn $name($argument: $ty, …) -> $ty` as `libm::$name`.
macro_rules! c_functions {
    ($($name:ident($($argument:ident: $ty:ty),+) -> $out:ty;)+) => {$(
        #[doc = concat!("C's `", stringify!($name), "`, computed by `libm::", stringify!($name), "`.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $name($($argument: $ty),+) -> $out {
            libm::$name($($argument),+)
        }
    )+};
}

c_functions! {
    acos(x: f64) -> f64;
    asin(x: f64) -> f64;
    atan(x: f64) -> f64;
    atan2(y: f64, x: f64) -> f64;
    cos(x: f64) -> f64;
    cosh(x: f64) -> f64;
    exp(x: f64) -> f64;
    hypot(x: f64, y: f64) -> f64;
    hypotf(x: f32, y: f32) -> f32;
    log(x: f64) -> f64;
    log10(x: f64) -> f64;
    log1p(x: f64) -> f64;
    log2(x: f64) -> f64;
    pow(x: f64, y: f64) -> f64;
    sin(x: f64) -> f64;
    sinh(x: f64) -> f64;
    tan(x: f64) -> f64;
    tanh(x: f64) -> f64;
}

/// C's `sincos` (the compiler joins a `sin` and a `cos` of one angle into it), computed by
/// `libm::sincos`.
///
/// # Safety
///
/// `sine` and `cosine` must be valid for writes of one `f64` each, as C's `sincos` requires.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sincos(x: f64, sine: *mut f64, cosine: *mut f64) {
    let (s, c) = libm::sincos(x);
    // SAFETY: the caller passes two writable `f64`s, the contract of C's `sincos`.
    unsafe {
        sine.write(s);
        cosine.write(c);
    }
}

#[cfg(test)]
mod tests {
    /// Each C name computes its `libm` function (and so not, say, a neighbour's by a typo).
    #[test]
    fn each_c_function_is_its_libm_function() {
        let x = 0.37_f64;
        assert_eq!(super::sin(x).to_bits(), libm::sin(x).to_bits());
        assert_eq!(super::cos(x).to_bits(), libm::cos(x).to_bits());
        assert_eq!(
            super::atan2(x, 1.5).to_bits(),
            libm::atan2(x, 1.5).to_bits()
        );
        assert_eq!(super::pow(1.5, x).to_bits(), libm::pow(1.5, x).to_bits());
        assert_eq!(super::hypotf(3.0, 4.0), 5.0);
        let (mut s, mut c) = (0.0, 0.0);
        // SAFETY: two local f64s.
        unsafe { super::sincos(x, &mut s, &mut c) };
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (libm::sin(x).to_bits(), libm::cos(x).to_bits())
        );
    }

    /// Rust's own `f64` methods reach these definitions: the executable computes with `libm`.
    /// At these arguments glibc 2.36 and libm differ in the last bit (the sine: glibc
    /// 0.4875209732569739, libm 0.48752097325697397), so the test tells the two apart.
    #[test]
    fn the_standard_library_s_maths_is_libm() {
        let sine = std::hint::black_box(0.509_248_192_661_623_9_f64);
        let exponent = std::hint::black_box(-0.845_589_293_149_306_1_f64);
        let y = std::hint::black_box(0.720_717_337_553_536_7_f64);
        assert_eq!(sine.sin().to_bits(), libm::sin(sine).to_bits());
        assert_eq!(exponent.exp().to_bits(), libm::exp(exponent).to_bits());
        assert_eq!(y.atan2(0.7).to_bits(), libm::atan2(y, 0.7).to_bits());
    }
}
