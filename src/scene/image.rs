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
#[derive(Clone, Copy, Debug, Serialize, schemars::JsonSchema, PartialEq)]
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

/// Background grey of the strip and the colour bar.
const GROUND: [u8; 3] = [96, 96, 96];
/// Text colour.
const INK: [u8; 3] = [255, 255, 255];

/// The same crop `[x, y, w, h]` of each image, magnified `zoom` times, side by side on a grey
/// ground, each panel labelled below with its text — drawn at the largest dot size that fits
/// the panel's width, cut short if even the smallest does not, so no label runs into its
/// neighbour.
pub fn strip(panels: &[(&Rgb8, String)], crop: [u32; 4], zoom: u32) -> Rgb8 {
    let [x0, y0, cw, ch] = crop;
    let zoom = zoom.max(1);
    let (w, h) = (cw * zoom, ch * zoom);
    let count = panels.len() as u32;
    let width = count * w + (count + 1) * STRIP_GAP;
    let label_height = GLYPH_H * LABEL_SCALE + 2 * STRIP_GAP;
    let height = h + 2 * STRIP_GAP + label_height;
    let mut out = Rgb8::filled(width, height, GROUND);
    for (i, (image, label)) in panels.iter().enumerate() {
        let left = STRIP_GAP + i as u32 * (w + STRIP_GAP);
        for y in 0..h {
            for x in 0..w {
                let px = image.get(x0 + x / zoom, y0 + y / zoom);
                out.set(left + x, STRIP_GAP + y, px);
            }
        }
        let (text, scale) = fit_label(label, w);
        draw_text(&mut out, left, h + 2 * STRIP_GAP + STRIP_GAP, &text, scale);
    }
    out
}

/// The dot size (2 or 1) at which `label` fits `width` pixels, and the label, cut short
/// when it does not fit even at size 1.
fn fit_label(label: &str, width: u32) -> (String, u32) {
    for scale in (1..=LABEL_SCALE).rev() {
        if text_width(label, scale) <= width {
            return (label.to_string(), scale);
        }
    }
    let keep = ((width + 1) / ADVANCE) as usize;
    (label.chars().take(keep).collect(), 1)
}

/// Pixel width of `text` at dot size `scale` ([`GLYPH_W`] dots per glyph, 1 between).
pub fn text_width(text: &str, scale: u32) -> u32 {
    (text.chars().count() as u32 * ADVANCE).saturating_sub(1) * scale
}

/// Lines of at most `width` pixels at dot size `scale`, broken at spaces.
fn wrap(text: &str, width: u32, scale: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line} {word}"), scale) <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// `image` with `text` below it on the grey ground, wrapped to its width (dot size 1 or 2).
pub fn caption(image: &Rgb8, text: &str) -> Rgb8 {
    let scale = if image.width >= 400 { 2 } else { 1 };
    let usable = image.width.saturating_sub(2 * STRIP_GAP).max(4);
    let lines = wrap(text, usable, scale);
    let line_height = (GLYPH_H + 1) * scale + 2;
    let band = Rgb8::filled(
        image.width,
        lines.len() as u32 * line_height + 2 * STRIP_GAP,
        GROUND,
    );
    let mut out = stack(image, &band);
    for (i, line) in lines.iter().enumerate() {
        let (line, _) = fit_label(line, usable);
        draw_text(
            &mut out,
            STRIP_GAP,
            image.height + STRIP_GAP + i as u32 * line_height,
            &line,
            scale,
        );
    }
    out
}

/// The tick values of a colour bar from 0 to `full_scale` output levels: whole numbers,
/// distinct and increasing, 0 and `full_scale` included, at most six.
pub fn ticks(full_scale: u8) -> Vec<u8> {
    let top = full_scale.max(1);
    let step = [1u8, 2, 5, 10, 20, 25, 50, 100]
        .into_iter()
        .find(|&s| top / s <= 5)
        .unwrap_or(100);
    let mut out: Vec<u8> = (0..=top).step_by(step as usize).collect();
    if *out.last().expect("0 is a tick") != top {
        // Keep the ends; drop an inner tick that would crowd the top one.
        if out.len() > 1 && top - out[out.len() - 1] < step / 2 {
            out.pop();
        }
        out.push(top);
    }
    out
}

/// Reach of a colour-bar tick mark on each side of the bar's right edge, in pixels.
const TICK_LEN: u32 = 3;
/// Background between a tick mark's end and its label, in pixels: a tick touching a label
/// reads as a minus sign (`-1`).
const TICK_GAP: u32 = 6;

/// The heat-map with a colour bar on its right: the ramp from 0 (black) to `full_scale`
/// output levels (8-bit levels of the tone-mapped image), whole-number ticks, titled
/// `LEVELS`. The scale is absolute: the same colour means the same error in every image.
pub fn with_colour_bar(heat: &Rgb8, full_scale: u8) -> Rgb8 {
    let scale = 2;
    let top = full_scale.max(1);
    let labels: Vec<String> = ticks(full_scale).iter().map(|t| t.to_string()).collect();
    let label_w = labels
        .iter()
        .map(|l| text_width(l, scale))
        .max()
        .unwrap_or(0);
    let title = "LEVELS";
    let bar_w = 12;
    let panel_w =
        (bar_w + TICK_LEN + TICK_GAP + label_w).max(text_width(title, scale)) + 2 * STRIP_GAP;
    let title_h = GLYPH_H * scale + STRIP_GAP;
    let height = heat
        .height
        .max(6 * GLYPH_H * scale + title_h + 2 * STRIP_GAP);
    let width = heat.width + panel_w;
    let mut out = Rgb8::filled(width, height, GROUND);
    for y in 0..heat.height {
        for x in 0..heat.width {
            out.set(x, y, heat.get(x, y));
        }
    }
    let left = heat.width + STRIP_GAP;
    draw_text(&mut out, left, STRIP_GAP, title, scale);
    let bar_top = STRIP_GAP + title_h + GLYPH_H * scale / 2;
    let bar_h = height - bar_top - STRIP_GAP - GLYPH_H * scale / 2;
    // Level v sits at the bar's row for v / top, 0 at the bottom; the colour of a row is the
    // colour the heat-map gives the level it stands for.
    for y in 0..bar_h {
        let t = 1.0 - y as f64 / (bar_h - 1).max(1) as f64;
        let level = (t * top as f64).round();
        let colour = if level == 0.0 {
            [0, 0, 0]
        } else {
            ramp(level / top as f64)
        };
        for x in 0..bar_w {
            out.set(left + x, bar_top + y, colour);
        }
    }
    for (tick, label) in ticks(full_scale).iter().zip(&labels) {
        let y = bar_top + ((1.0 - *tick as f64 / top as f64) * (bar_h - 1) as f64).round() as u32;
        // The mark starts inside the bar, so it reads as the bar's, not as the label's.
        for x in bar_w - TICK_LEN..bar_w + TICK_LEN {
            out.set(left + x, y, INK);
        }
        let label_left = left + bar_w + TICK_LEN + TICK_GAP;
        draw_text(&mut out, label_left, y - GLYPH_H * scale / 2, label, scale);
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
const LABEL_SCALE: u32 = 2;

/// Dots across one glyph of [`FONT`].
pub const GLYPH_W: u32 = 5;
/// Dots down one glyph of [`FONT`].
pub const GLYPH_H: u32 = 7;
/// Dots from one glyph's left edge to the next (one blank column between).
const ADVANCE: u32 = GLYPH_W + 1;

/// A 5×7 dot font: digits, capital letters and the punctuation the captions use (lower case
/// is drawn as upper case). Each row is 5 bits, the leftmost dot in the highest bit. Every
/// two glyphs differ in at least 3 dots, so `W` is not `H` and `0` is not `8`.
pub const FONT: [(char, [u8; GLYPH_H as usize]); 48] = [
    (
        '0',
        [
            0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110,
        ],
    ),
    (
        '1',
        [
            0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
    ),
    (
        '2',
        [
            0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111,
        ],
    ),
    (
        '3',
        [
            0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110,
        ],
    ),
    (
        '4',
        [
            0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010,
        ],
    ),
    (
        '5',
        [
            0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110,
        ],
    ),
    (
        '6',
        [
            0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110,
        ],
    ),
    (
        '7',
        [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000,
        ],
    ),
    (
        '8',
        [
            0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110,
        ],
    ),
    (
        '9',
        [
            0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100,
        ],
    ),
    (
        'A',
        [
            0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
    ),
    (
        'B',
        [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110,
        ],
    ),
    (
        'C',
        [
            0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110,
        ],
    ),
    (
        'D',
        [
            0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100,
        ],
    ),
    (
        'E',
        [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111,
        ],
    ),
    (
        'F',
        [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
    ),
    (
        'G',
        [
            0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111,
        ],
    ),
    (
        'H',
        [
            0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
    ),
    (
        'I',
        [
            0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
    ),
    (
        'J',
        [
            0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100,
        ],
    ),
    (
        'K',
        [
            0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001,
        ],
    ),
    (
        'L',
        [
            0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111,
        ],
    ),
    (
        'M',
        [
            0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001,
        ],
    ),
    (
        'N',
        [
            0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001,
        ],
    ),
    (
        'O',
        [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
    ),
    (
        'P',
        [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
    ),
    (
        'Q',
        [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101,
        ],
    ),
    (
        'R',
        [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001,
        ],
    ),
    (
        'S',
        [
            0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110,
        ],
    ),
    (
        'T',
        [
            0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100,
        ],
    ),
    (
        'U',
        [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
    ),
    (
        'V',
        [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100,
        ],
    ),
    (
        'W',
        [
            0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010,
        ],
    ),
    (
        'X',
        [
            0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001,
        ],
    ),
    (
        'Y',
        [
            0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100,
        ],
    ),
    (
        'Z',
        [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111,
        ],
    ),
    (
        '=',
        [
            0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000,
        ],
    ),
    (
        '.',
        [
            0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100,
        ],
    ),
    (
        ',',
        [
            0b00000, 0b00000, 0b00000, 0b00000, 0b00110, 0b00010, 0b00100,
        ],
    ),
    (
        ':',
        [
            0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000,
        ],
    ),
    (
        ';',
        [
            0b00000, 0b01100, 0b01100, 0b00000, 0b00110, 0b00010, 0b00100,
        ],
    ),
    (
        '-',
        [
            0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000,
        ],
    ),
    (
        '+',
        [
            0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000,
        ],
    ),
    (
        '(',
        [
            0b00100, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b00100,
        ],
    ),
    (
        ')',
        [
            0b00100, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b00100,
        ],
    ),
    (
        '/',
        [
            0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000,
        ],
    ),
    (
        '>',
        [
            0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000,
        ],
    ),
    (
        '<',
        [
            0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010,
        ],
    ),
];

/// The rows of the glyph of `ch` (upper-cased); `None` if the font has none (drawn blank).
pub fn glyph(ch: char) -> Option<[u8; GLYPH_H as usize]> {
    let ch = ch.to_ascii_uppercase();
    FONT.iter().find(|(c, _)| *c == ch).map(|(_, rows)| *rows)
}

/// Draws `text` with its top-left corner at (left, top), `scale` pixels per dot.
fn draw_text(image: &mut Rgb8, left: u32, top: u32, text: &str, scale: u32) {
    for (i, ch) in text.chars().enumerate() {
        let Some(rows) = glyph(ch) else { continue };
        let gx = left + i as u32 * ADVANCE * scale;
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - c)) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let x = gx + c * scale + dx;
                        let y = top + r as u32 * scale + dy;
                        if x < image.width && y < image.height {
                            image.set(x, y, INK);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_distinct_whole_numbers_from_zero_to_full_scale() {
        for full in [0u8, 1, 2, 3, 4, 5, 7, 9, 10, 11, 23, 64, 99, 100, 101, 255] {
            let t = ticks(full);
            assert_eq!(t[0], 0, "{full}");
            assert_eq!(*t.last().unwrap(), full.max(1), "{full}");
            assert!(t.windows(2).all(|w| w[0] < w[1]), "{full}: {t:?}");
            assert!(t.len() <= 7, "{full}: {t:?}");
        }
        assert_eq!(ticks(4), [0, 1, 2, 3, 4]);
        assert_eq!(ticks(1), [0, 1]);
    }

    #[test]
    fn strip_labels_stay_inside_their_panels() {
        let img = Rgb8::filled(30, 30, [10, 20, 30]);
        let panels = vec![
            (&img, "EXACT".to_string()),
            (&img, "W=12".to_string()),
            (&img, "A LONG LABEL THAT CANNOT FIT".to_string()),
        ];
        let out = strip(&panels, [0, 0, 10, 10], 1);
        // No ink in the gaps between panels, below the images.
        for i in 0..=panels.len() as u32 {
            let gap = i * (10 + STRIP_GAP);
            for x in gap..gap + STRIP_GAP {
                for y in 10 + STRIP_GAP..out.height {
                    assert_ne!(out.get(x, y), INK, "ink at ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn colour_bar_runs_from_black_to_the_full_scale_colour() {
        let heat = Rgb8::filled(40, 40, [0, 0, 0]);
        let out = with_colour_bar(&heat, 4);
        assert!(out.width > heat.width);
        let column: Vec<[u8; 3]> = (0..out.height)
            .map(|y| out.get(heat.width + STRIP_GAP + 2, y))
            .collect();
        assert!(
            column.contains(&ramp(1.0)),
            "the full-scale colour is on the bar"
        );
        assert!(column.contains(&ramp(0.25)), "level 1 is on the bar");
        assert!(column.contains(&[0, 0, 0]), "level 0 is black");
    }
}
