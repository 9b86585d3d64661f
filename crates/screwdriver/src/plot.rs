//! A small raster plotter for the report's figures: panels with axes, grid lines at round
//! values with their labels, a title, lines, points and bars, written as PNG. Text uses a
//! built-in 5 x 7 bitmap font (upper case), so no font files or system libraries are needed.

use std::path::Path;

use crate::error::{file_error, Result};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Colours by series: blue, orange, green, red, purple, grey.
pub const PALETTE: [Rgb; 7] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [127, 127, 127],
    [140, 86, 75],
];

/// An image of panels.
#[derive(Debug, Clone)]
pub struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<Rgb>,
}

/// A plotting area of the canvas with its data ranges.
#[derive(Debug, Clone, Copy)]
pub struct Panel {
    /// Left, top, width, height in pixels.
    pub rect: (usize, usize, usize, usize),
    /// Data range along x.
    pub x: (f64, f64),
    /// Data range along y.
    pub y: (f64, f64),
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![[255, 255, 255]; width * height],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    fn line_px(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: Rgb, thick: i64) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            for dx in -thick / 2..=thick / 2 {
                for dy in -thick / 2..=thick / 2 {
                    self.put(x.round() as i64 + dx, y.round() as i64 + dy, c);
                }
            }
        }
    }

    /// `text` with its top-left corner at (x, y), glyphs 5 x 7 scaled 2x.
    pub fn text(&mut self, x: usize, y: usize, text: &str, c: Rgb) {
        for (i, ch) in text.chars().enumerate() {
            let rows = crate::plot_font::glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let px = (x + i * 12 + col * 2 + dx) as i64;
                            let py = (y + r * 2 + dy) as i64;
                            self.put(px, py, c);
                        }
                    }
                }
            }
        }
    }

    /// Width of `text` in pixels.
    pub fn text_width(text: &str) -> usize {
        text.chars().count() * 12
    }

    /// The panel's title above it, and labels of its grid lines (y left, x below).
    pub fn labels(&mut self, p: &Panel, title: &str) {
        let (l, t, _, h) = p.rect;
        let black = [0, 0, 0];
        self.text(l, t.saturating_sub(20), title, black);
        for v in round_steps(p.y.0, p.y.1) {
            let (_, y) = p.to_px(p.x.0, v);
            let s = tick(v, p.y.1 - p.y.0);
            let x = l.saturating_sub(Self::text_width(&s) + 6);
            self.text(x, (y as usize).saturating_sub(7), &s, black);
        }
        for v in round_steps(p.x.0, p.x.1) {
            let (x, _) = p.to_px(v, p.y.0);
            let s = tick(v, p.x.1 - p.x.0);
            let x = (x as usize).saturating_sub(Self::text_width(&s) / 2);
            self.text(x, t + h + 5, &s, black);
        }
    }

    /// Frame, a zero line if in range, and light grid lines at round steps.
    pub fn axes(&mut self, p: &Panel) {
        let (l, t, w, h) = p.rect;
        let grey = [225, 225, 225];
        for v in round_steps(p.y.0, p.y.1) {
            let (_, y) = p.to_px(p.x.0, v);
            self.line_px((l as f64, y), ((l + w) as f64, y), grey, 1);
        }
        for v in round_steps(p.x.0, p.x.1) {
            let (x, _) = p.to_px(v, p.y.0);
            self.line_px((x, t as f64), (x, (t + h) as f64), grey, 1);
        }
        if p.y.0 < 0.0 && p.y.1 > 0.0 {
            let (_, y) = p.to_px(p.x.0, 0.0);
            self.line_px((l as f64, y), ((l + w) as f64, y), [120, 120, 120], 1);
        }
        let black = [0, 0, 0];
        let (l, t, r, b) = (l as f64, t as f64, (l + w) as f64, (t + h) as f64);
        self.line_px((l, t), (r, t), black, 1);
        self.line_px((l, b), (r, b), black, 1);
        self.line_px((l, t), (l, b), black, 1);
        self.line_px((r, t), (r, b), black, 1);
    }

    /// A polyline through data points.
    pub fn line(&mut self, p: &Panel, xy: &[(f64, f64)], c: Rgb) {
        for w in xy.windows(2) {
            self.line_px(p.to_px(w[0].0, w[0].1), p.to_px(w[1].0, w[1].1), c, 2);
        }
    }

    /// Square markers at data points.
    pub fn points(&mut self, p: &Panel, xy: &[(f64, f64)], c: Rgb) {
        for &(x, y) in xy {
            let (px, py) = p.to_px(x, y);
            for dx in -2..=2 {
                for dy in -2..=2 {
                    self.put(px.round() as i64 + dx, py.round() as i64 + dy, c);
                }
            }
        }
    }

    /// Vertical bars from 0 to each y, of `width` in data units.
    pub fn bars(&mut self, p: &Panel, xy: &[(f64, f64)], width: f64, c: Rgb) {
        for &(x, y) in xy {
            let (x0, y0) = p.to_px(x - 0.5 * width, 0.0);
            let (x1, y1) = p.to_px(x + 0.5 * width, y);
            let (ya, yb) = (y0.min(y1).round() as i64, y0.max(y1).round() as i64);
            for px in x0.round() as i64..=x1.round() as i64 {
                for py in ya..=yb {
                    self.put(px, py, c);
                }
            }
        }
    }

    /// Writes the canvas as an 8-bit RGB PNG (atomically, [`crate::write_atomically`]).
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| file_error(path, e))?;
        let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        writer
            .write_image_data(&data)
            .map_err(|e| file_error(path, e))?;
        writer.finish().map_err(|e| file_error(path, e))?;
        crate::write_atomically(path, &bytes)
    }
}

impl Panel {
    /// Data to pixel coordinates (y up).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let (l, t, w, h) = self.rect;
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (l as f64 + fx * w as f64, (t + h) as f64 - fy * h as f64)
    }

    /// A panel whose y range covers `values` with a 5% margin (and 0 if `with_zero`).
    pub fn fitted(
        rect: (usize, usize, usize, usize),
        x: (f64, f64),
        values: &[f64],
        with_zero: bool,
    ) -> Self {
        let mut lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let mut hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if with_zero {
            lo = lo.min(0.0);
            hi = hi.max(0.0);
        }
        if !(lo.is_finite() && hi.is_finite()) || hi - lo < 1e-9 {
            (lo, hi) = (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
        }
        let pad = 0.05 * (hi - lo);
        Self {
            rect,
            x,
            y: (lo - pad, hi + pad),
        }
    }
}

/// A tick label with as many decimals as the range needs.
fn tick(v: f64, span: f64) -> String {
    let decimals = if span >= 10.0 {
        0
    } else if span >= 1.0 {
        1
    } else if span >= 0.1 {
        2
    } else {
        3
    };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// Round grid values (1, 2 or 5 times a power of ten) within [lo, hi], about 5 of them.
pub fn round_steps(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Vec::new();
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut v = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while v <= hi && out.len() < 50 {
        out.push(v);
        v += step;
    }
    out
}
