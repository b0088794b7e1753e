//! Small value checks shared by the section resolvers; each error says what was expected.

use crate::error::{ScenarioError, Source};
use crate::raw::S;

/// Relative tolerance for "a whole number of ticks".
const TICK_TOLERANCE: f64 = 1e-9;

/// A finite number.
pub(crate) fn finite(
    src: &Source,
    v: &S<f64>,
    key: &str,
    what: &str,
) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} is not a finite number: expected {what}"),
        ))
    }
}

/// A finite number > 0.
pub(crate) fn positive(
    src: &Source,
    v: &S<f64>,
    key: &str,
    what: &str,
) -> Result<f64, ScenarioError> {
    let x = finite(src, v, key, what)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} must be > 0: expected {what}"),
        ))
    }
}

/// A finite number ≥ 0.
pub(crate) fn non_negative(
    src: &Source,
    v: &S<f64>,
    key: &str,
    what: &str,
) -> Result<f64, ScenarioError> {
    let x = finite(src, v, key, what)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} is negative: expected {what} ≥ 0"),
        ))
    }
}

/// A probability in [0, 1].
pub(crate) fn probability(src: &Source, v: &S<f64>, key: &str) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} is outside [0, 1]: expected a probability"),
        ))
    }
}

/// A 1-based agent id in 1…n, returned 0-based.
pub(crate) fn agent_id(
    src: &Source,
    v: &S<i64>,
    n: usize,
    key: &str,
) -> Result<usize, ScenarioError> {
    let id = *v.get_ref();
    if id >= 1 && (id as u64) <= n as u64 {
        Ok(id as usize - 1)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {id} is not an agent: expected an id in 1…{n}"),
        ))
    }
}

/// A time in [0, duration] seconds.
pub(crate) fn within_run(
    src: &Source,
    v: &S<f64>,
    key: &str,
    duration: f64,
) -> Result<f64, ScenarioError> {
    let x = finite(src, v, key, "a time in seconds")?;
    if (0.0..=duration).contains(&x) {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} s is outside the run: expected a time in [0, {duration}] s"),
        ))
    }
}

/// Whether `secs` is a whole number of ticks of `dt`.
pub(crate) fn is_whole_ticks(secs: f64, dt: f64) -> bool {
    let k = secs / dt;
    (k - k.round()).abs() <= TICK_TOLERANCE * k.abs().max(1.0)
}

/// Checks that `secs` (the value of `v`) is a whole number of ticks of `dt`; `why` says why
/// it must be.
pub(crate) fn whole_ticks(
    src: &Source,
    v: &S<f64>,
    secs: f64,
    key: &str,
    dt: f64,
    why: &str,
) -> Result<(), ScenarioError> {
    if is_whole_ticks(secs, dt) {
        return Ok(());
    }
    let below = tidy((secs / dt).floor() * dt);
    let above = tidy((secs / dt).ceil() * dt);
    let suggestion = if below > 0.0 {
        format!("{below} or {above}")
    } else {
        format!("{above}")
    };
    Err(src.error(
        v.span(),
        format!(
            "{key} = {secs} s is not a whole number of ticks of dt = {dt} s: {why}; \
             use a multiple of dt such as {suggestion}"
        ),
    ))
}

/// A number rounded to 12 significant digits for messages (0.30000000000000004 → 0.3).
pub(crate) fn tidy(x: f64) -> f64 {
    significant(x, 12)
}

/// A positive limit rounded *down* to 4 significant digits, so that "keep x < short(limit)"
/// stays true (1/120 → 0.008333, 2/3 → 0.6666).
pub(crate) fn short(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.log10().floor() as i32);
    // Rounding first removes binary noise (2 must stay 2, not 1.999).
    let exact = (x * scale * 1e6).round() / 1e6;
    exact.floor() / scale
}

fn significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_ticks_tolerate_rounding_only() {
        assert!(is_whole_ticks(0.3, 0.1));
        assert!(is_whole_ticks(40.0, 0.01));
        assert!(is_whole_ticks(0.0, 0.01));
        assert!(!is_whole_ticks(0.015, 0.01));
        assert!(!is_whole_ticks(0.25, 0.1));
    }

    #[test]
    fn tidy_removes_binary_noise() {
        assert_eq!(tidy(0.30000000000000004), 0.3);
        assert_eq!(tidy(0.0625), 0.0625);
        assert_eq!(tidy(-2.5e-7), -2.5e-7);
        assert_eq!(short(1.0 / 120.0), 0.008333);
        assert_eq!(short(100.0 / 3.0), 33.33);
        assert_eq!(short(2.0 / 3.0), 0.6666);
        assert_eq!(short(2.0), 2.0);
        assert_eq!(short(0.02), 0.02);
    }
}
