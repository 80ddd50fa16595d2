//! A false-colour map of per-pixel CIEDE2000 with a legend bar and tick labels (drawn with a
//! built-in 3 x 5 pixel digit font, so no font file is needed).

use sharp_trace::TraceError;
use sharp_trace::image_out::png_bytes_rgb8;

/// Colour ramp stops (position, RGB): dark blue, cyan, green, yellow, red.
const RAMP: [(f32, [f32; 3]); 5] = [
    (0.0, [0.05, 0.05, 0.35]),
    (0.25, [0.0, 0.55, 0.95]),
    (0.5, [0.15, 0.8, 0.3]),
    (0.75, [1.0, 0.85, 0.0]),
    (1.0, [0.85, 0.0, 0.0]),
];
/// Pixels the reference marks as emitters.
const EXCLUDED: [u8; 3] = [128, 128, 128];

/// 3 x 5 glyphs, rows top to bottom, 3 bits per row (MSB left): digits 0-9 and '.'.
const GLYPHS: [[u8; 5]; 11] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
    [0, 0, 0, 0, 2],
];

fn ramp(t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let k = RAMP
        .iter()
        .position(|(p, _)| *p >= t)
        .unwrap_or(RAMP.len() - 1)
        .max(1);
    let (p0, c0) = RAMP[k - 1];
    let (p1, c1) = RAMP[k];
    let w = if p1 > p0 { (t - p0) / (p1 - p0) } else { 0.0 };
    [0, 1, 2].map(|i| ((c0[i] + (c1[i] - c0[i]) * w) * 255.0 + 0.5) as u8)
}

/// The smallest "nice" scale maximum (0.5, 1, 2, 3, 5, 10, 20, 50) at or above `v`.
pub fn nice_scale(v: f64) -> f64 {
    [0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .find(|&s| s >= v)
        .unwrap_or(100.0)
}

struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        if x < self.w && y < self.h {
            let i = ((y * self.w + x) * 3) as usize;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }
    fn text(&mut self, x: u32, y: u32, s: &str, scale: u32, c: [u8; 3]) {
        let mut cx = x;
        for ch in s.chars() {
            let g = match ch {
                '0'..='9' => GLYPHS[ch as usize - '0' as usize],
                '.' => GLYPHS[10],
                _ => [0; 5],
            };
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                self.set(cx + col * scale + dx, y + row as u32 * scale + dy, c);
                            }
                        }
                    }
                }
            }
            cx += 4 * scale;
        }
    }
}

fn label(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v:.1}")
    }
}

/// Renders the map (values clipped at `scale_max`) with a legend below it, as PNG bytes.
pub fn de_map_png(
    width: u32,
    height: u32,
    de: &[Option<f64>],
    scale_max: f64,
) -> Result<Vec<u8>, TraceError> {
    let scale = if width >= 256 { 2 } else { 1 };
    let legend_h = 8 + 12 * scale + 8 + 5 * scale + 6;
    let mut c = Canvas {
        w: width,
        h: height + legend_h,
        px: vec![255; (width * (height + legend_h) * 3) as usize],
    };
    for y in 0..height {
        for x in 0..width {
            let v = de.get((y * width + x) as usize).copied().flatten();
            c.set(
                x,
                y,
                v.map(|d| ramp((d / scale_max) as f32)).unwrap_or(EXCLUDED),
            );
        }
    }
    let margin = 6 * scale;
    let bar_w = width.saturating_sub(2 * margin).max(1);
    let bar_y = height + 8;
    for x in 0..bar_w {
        let col = ramp(x as f32 / (bar_w - 1).max(1) as f32);
        for y in 0..12 * scale {
            c.set(margin + x, bar_y + y, col);
        }
    }
    let ticks = 5;
    for k in 0..ticks {
        let t = k as f64 / (ticks - 1) as f64;
        let x = margin + ((bar_w - 1) as f64 * t) as u32;
        for y in bar_y + 12 * scale..bar_y + 12 * scale + 4 {
            c.set(x, y, [0, 0, 0]);
        }
        let s = label(scale_max * t);
        let tw = s.len() as u32 * 4 * scale;
        let tx = x.saturating_sub(tw / 2).min(width.saturating_sub(tw));
        c.text(tx, bar_y + 12 * scale + 6, &s, scale, [0, 0, 0]);
    }
    png_bytes_rgb8(c.w, c.h, &c.px)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_nice_scale() {
        assert_eq!(ramp(0.0), [13, 13, 89]);
        assert_eq!(ramp(1.0), [217, 0, 0]);
        assert_eq!(nice_scale(0.7), 1.0);
        assert_eq!(nice_scale(4.2), 5.0);
    }
}
