//! What every figure shares: the embedded font, the methods' colours, means with their 95%
//! intervals, and the PNG written atomically from plotters' bitmap backend.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use screwdriver::{write_atomically, Result, TaskError};

/// The figures' font, DejaVu Sans (assets/fonts/, its licence beside it), embedded so that no
/// system font library is needed.
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
/// The family name the figures ask plotters for.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers [`FONT`] with plotters once; `Err` if the embedded file is not a font.
pub(crate) fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the embedded DejaVu Sans is not a font".to_string())
        })
        .clone()
        .map_err(|reason| TaskError::Invalid {
            name: "figure font",
            reason,
        })
}

/// A method's colour in every figure: a built-in method's registered one
/// ([`screwdriver::Method::colour`]), grey for others.
pub fn colour(method: &str) -> RGBColor {
    let [r, g, b] =
        screwdriver::methods::built_in_named(method).map_or([127, 127, 127], |m| m.colour());
    RGBColor(r, g, b)
}

/// Whether `method` is a built-in method that reads ground truth (the expert).
pub(crate) fn reads_ground_truth(method: &str) -> bool {
    screwdriver::methods::built_in_named(method).is_ok_and(|m| m.reads_ground_truth())
}

/// The true pose's line in the pose figure (blue; the figures use Okabe and Ito's
/// colour-blind-safe palette).
pub(crate) const TRUE_COLOUR: RGBColor = RGBColor(0, 114, 178);
/// The estimated pose's line in the pose figure (orange).
pub(crate) const ESTIMATE_COLOUR: RGBColor = RGBColor(230, 159, 0);

/// Bars above zero (more turned than the baseline; bluish green).
pub(crate) const MORE: RGBColor = RGBColor(0, 158, 115);
/// Bars below zero (vermillion).
pub(crate) const LESS: RGBColor = RGBColor(213, 94, 0);

/// The mean of `values` and the half-width of its 95% interval (normal approximation,
/// 1.96 standard errors; 0 for a single value). `None` for no values.
pub(crate) fn mean_ci95(values: &[f64]) -> Option<(f64, f64)> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some((mean, 0.0));
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((mean, 1.96 * (var / n as f64).sqrt()))
}

/// The y range that holds every value with a margin, and 0 when `with_zero`.
pub(crate) fn y_range(values: impl Iterator<Item = f64>, with_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if with_zero {
        (lo, hi) = (lo.min(0.0), hi.max(0.0));
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

/// Draws a figure of `width` x `height` pixels with `draw` and writes it to `path` as a PNG,
/// atomically. `Err` naming the file if drawing or writing fails.
pub(crate) fn write_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> DrawResult,
) -> Result<()> {
    register_font()?;
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| TaskError::file(path, e))
            .and_then(|()| draw(&root).map_err(|e| TaskError::file(path, e)))?;
        root.present().map_err(|e| TaskError::file(path, e))?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder
            .write_header()
            .map_err(|e| TaskError::file(path, e))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| TaskError::file(path, e))?;
    }
    write_atomically(path, &png_bytes)
}

/// What a figure's drawing returns: plotters' errors, as text.
pub(crate) type DrawResult = std::result::Result<(), String>;

/// Turns a plotters error into [`DrawResult`]'s.
pub(crate) fn drawn<T, E: std::fmt::Display>(
    r: std::result::Result<T, E>,
) -> std::result::Result<T, String> {
    r.map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::expect_used, clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_interval_is_196_standard_errors() {
        assert_eq!(mean_ci95(&[]), None);
        assert_eq!(mean_ci95(&[2.0]), Some((2.0, 0.0)));
        // Sample standard deviation 1 over 4 values: standard error 0.5.
        let (mean, half) = mean_ci95(&[1.0, 1.0, 3.0, 3.0]).unwrap();
        let sd = (4.0f64 / 3.0).sqrt();
        assert!((mean - 2.0).abs() < 1e-12 && (half - 1.96 * sd / 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_range_holds_the_values_and_zero_when_asked() {
        let (lo, hi) = y_range([0.2, 0.5].into_iter(), true);
        assert!(lo < 0.0 && hi > 0.5);
        let (lo, hi) = y_range([0.2, 0.5].into_iter(), false);
        assert!(lo > 0.0 && lo < 0.2 && hi > 0.5);
        assert_eq!(y_range([f64::NAN].into_iter(), false), (-0.08, 1.08));
    }

    #[test]
    fn a_figure_is_a_png_of_its_size_and_the_font_loads() {
        let path = std::env::temp_dir().join(format!("chart-test-{}.png", std::process::id()));
        write_png(&path, (200, 100), |root| {
            drawn(root.draw(&Text::new("turned (rad)", (10, 10), (FAMILY, 14))))
        })
        .unwrap();
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let reader = decoder.read_info().unwrap();
        assert_eq!((reader.info().width, reader.info().height), (200, 100));
        std::fs::remove_file(&path).unwrap();
    }
}
