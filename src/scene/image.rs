//! 8-bit images: the tone curve, PNG bytes, the error heat-map, error statistics and the
//! width strip.

use super::format::{Image, Rgb, Tonemap};
use serde::Serialize;

/// An 8-bit sRGB image, row-major RGB.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3·width·height` bytes.
    pub data: Vec<u8>,
}

impl Rgb8 {
    /// A width × height image filled with one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 3]) -> Self {
        let data = colour
            .iter()
            .copied()
            .cycle()
            .take(3 * (width * height) as usize)
            .collect();
        Rgb8 {
            width,
            height,
            data,
        }
    }

    /// The pixel at (x, y).
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * (y * self.width + x) as usize;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Sets the pixel at (x, y).
    pub fn set(&mut self, x: u32, y: u32, rgb: [u8; 3]) {
        let i = 3 * (y * self.width + x) as usize;
        self.data[i..i + 3].copy_from_slice(&rgb);
    }

    /// Encodes as PNG (deterministic bytes: fixed compression and filter, no metadata).
    pub fn png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut bytes, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_compression(png::Compression::Balanced);
            let mut writer = encoder.write_header().expect("PNG header into memory");
            writer
                .write_image_data(&self.data)
                .expect("PNG data into memory");
        }
        bytes
    }
}

/// The sRGB transfer curve of a linear value in [0, 1].
fn srgb(x: f64) -> f64 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear radiance to 8-bit sRGB through the scene's exposure and tone curve.
pub fn tonemap(image: &Image, radiance: &[Rgb]) -> Rgb8 {
    let data = radiance
        .iter()
        .flat_map(|px| {
            px.map(|v| {
                let x = (v * image.exposure).max(0.0);
                let t = match image.tonemap {
                    Tonemap::Clamp => x.min(1.0),
                    Tonemap::Reinhard => x / (1.0 + x),
                };
                (srgb(t) * 255.0).round() as u8
            })
        })
        .collect();
    Rgb8 {
        width: image.width,
        height: image.height,
        data,
    }
}

/// Error of one 8-bit image against a reference.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct ErrorStats {
    /// Largest |difference| over every channel, in 8-bit levels.
    pub max_levels: u8,
    /// Mean |difference| over every channel of every pixel, in 8-bit levels.
    pub mean_levels: f64,
    /// 10·log10(255²/MSE) in dB; `None` (JSON null) when the images are identical.
    pub psnr_db: Option<f64>,
    /// Pixels where any channel differs.
    pub pixels_differing: u64,
}

/// Compares `image` with `reference` (same size).
pub fn compare(image: &Rgb8, reference: &Rgb8) -> ErrorStats {
    let mut max = 0u8;
    let mut sum = 0u64;
    let mut sum_sq = 0u64;
    let mut differing = 0u64;
    for (a, b) in image.data.chunks(3).zip(reference.data.chunks(3)) {
        let mut any = false;
        for k in 0..3 {
            let d = a[k].abs_diff(b[k]);
            max = max.max(d);
            sum += d as u64;
            sum_sq += (d as u64) * (d as u64);
            any |= d != 0;
        }
        differing += any as u64;
    }
    let count = image.data.len().max(1) as f64;
    let mse = sum_sq as f64 / count;
    ErrorStats {
        max_levels: max,
        mean_levels: sum as f64 / count,
        psnr_db: (mse > 0.0).then(|| 10.0 * (255.0 * 255.0 / mse).log10()),
        pixels_differing: differing,
    }
}

/// Colour ramp anchors of the heat-map (black → blue → magenta → orange → yellow-white).
const RAMP: [[f64; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [0.10, 0.10, 0.75],
    [0.80, 0.15, 0.55],
    [1.0, 0.55, 0.05],
    [1.0, 1.0, 0.75],
];

fn ramp(t: f64) -> [u8; 3] {
    let x = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let f = x - i as f64;
    let mut out = [0u8; 3];
    for k in 0..3 {
        let v = RAMP[i][k] * (1.0 - f) + RAMP[i + 1][k] * f;
        out[k] = (v * 255.0).round() as u8;
    }
    out
}

/// Heat-map of the per-pixel error (largest channel difference in 8-bit levels): black where
/// equal, up the ramp to `full_scale` levels (brightest). Returns the image.
pub fn heatmap(image: &Rgb8, reference: &Rgb8, full_scale: u8) -> Rgb8 {
    let scale = full_scale.max(1) as f64;
    let data = image
        .data
        .chunks(3)
        .zip(reference.data.chunks(3))
        .flat_map(|(a, b)| {
            let d = (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0);
            if d == 0 {
                [0, 0, 0]
            } else {
                ramp(d as f64 / scale)
            }
        })
        .collect();
    Rgb8 {
        width: image.width,
        height: image.height,
        data,
    }
}

/// Gap between strip panels, in pixels.
pub const STRIP_GAP: u32 = 4;

/// The same crop `[x, y, w, h]` of each image, magnified `zoom` times, side by side on a grey
/// ground, each panel labelled below with its text.
pub fn strip(panels: &[(&Rgb8, String)], crop: [u32; 4], zoom: u32) -> Rgb8 {
    let [x0, y0, cw, ch] = crop;
    let zoom = zoom.max(1);
    let (w, h) = (cw * zoom, ch * zoom);
    let count = panels.len() as u32;
    let width = count * w + (count + 1) * STRIP_GAP;
    let label_height = 5 * LABEL_SCALE + 2 * STRIP_GAP;
    let height = h + 2 * STRIP_GAP + label_height;
    let mut out = Rgb8::filled(width, height, [96, 96, 96]);
    for (i, (image, label)) in panels.iter().enumerate() {
        let left = STRIP_GAP + i as u32 * (w + STRIP_GAP);
        for y in 0..h {
            for x in 0..w {
                let px = image.get(x0 + x / zoom, y0 + y / zoom);
                out.set(left + x, STRIP_GAP + y, px);
            }
        }
        draw_text(&mut out, left, h + 2 * STRIP_GAP + STRIP_GAP, label);
    }
    out
}

/// `top` above `bottom` (same width).
pub fn stack(top: &Rgb8, bottom: &Rgb8) -> Rgb8 {
    let mut data = top.data.clone();
    data.extend_from_slice(&bottom.data);
    Rgb8 {
        width: top.width,
        height: top.height + bottom.height,
        data,
    }
}

/// Pixel size of one label font dot.
const LABEL_SCALE: u32 = 3;

/// A 3×5 dot font for the labels the strip needs (digits, `W`, `=`, `exact`, `err`).
fn glyph(ch: char) -> [u8; 5] {
    match ch.to_ascii_uppercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'W' => [5, 5, 5, 7, 5],
        '=' => [0, 7, 0, 7, 0],
        'E' => [7, 4, 7, 4, 7],
        'X' => [5, 5, 2, 5, 5],
        'A' => [2, 5, 7, 5, 5],
        'C' => [7, 4, 4, 4, 7],
        'T' => [7, 2, 2, 2, 2],
        'R' => [6, 5, 6, 5, 5],
        _ => [0; 5],
    }
}

fn draw_text(image: &mut Rgb8, left: u32, top: u32, text: &str) {
    for (i, ch) in text.chars().enumerate() {
        let rows = glyph(ch);
        let gx = left + i as u32 * 4 * LABEL_SCALE;
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..3u32 {
                if bits & (4 >> c) == 0 {
                    continue;
                }
                for dy in 0..LABEL_SCALE {
                    for dx in 0..LABEL_SCALE {
                        let x = gx + c * LABEL_SCALE + dx;
                        let y = top + r as u32 * LABEL_SCALE + dy;
                        if x < image.width && y < image.height {
                            image.set(x, y, [255, 255, 255]);
                        }
                    }
                }
            }
        }
    }
}
