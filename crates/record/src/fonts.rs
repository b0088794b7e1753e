//! Finding a font for plot labels.
//!
//! plotters draws text with ab_glyph from a registered TrueType font. Rather than carry a font
//! in the repository, the recorder loads one from the system at first use: `FLOTILLA_FONT` if
//! set, else a list of common locations. Without any font, plots are skipped and the summary
//! says why.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// Where fonts usually live, DejaVu Sans first.
const CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

/// The font family name plots use.
pub const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<String, String>> = OnceLock::new();

/// Registers a font once per process; returns the path used, or why none could be used.
pub fn ensure_font() -> Result<String, String> {
    REGISTERED.get_or_init(register).clone()
}

fn register() -> Result<String, String> {
    let from_env = std::env::var("FLOTILLA_FONT").ok();
    let paths = from_env
        .iter()
        .map(String::as_str)
        .chain(CANDIDATES.iter().copied());
    for path in paths {
        let Ok(bytes) = std::fs::read(path) else {
            continue;
        };
        // plotters keeps fonts for the life of the process; leaking one file is the price.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        if plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).is_ok() {
            return Ok(path.to_string());
        }
    }
    Err("no TrueType font found for plot labels; set FLOTILLA_FONT to a .ttf file".to_string())
}
