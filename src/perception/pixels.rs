//! A patch as planes of floating-point intensities, and the few per-pixel measures the
//! classifiers share: luminance and how red or green a pixel is regardless of the light.

use image::RgbImage;

/// A patch read as 0 … 1 floats, pixel by pixel (no copy is made: the classifiers look at
/// some pixels many times and at others never).
pub struct Planes<'a> {
    /// Width \[px\].
    pub width: usize,
    /// Height \[px\].
    pub height: usize,
    raw: &'a [u8],
}

impl<'a> Planes<'a> {
    /// The planes of an 8-bit RGB image.
    pub fn of(image: &'a RgbImage) -> Self {
        Self { width: image.width() as usize, height: image.height() as usize, raw: image.as_raw() }
    }

    /// The pixel at column `x`, row `y`.
    pub fn at(&self, x: usize, y: usize) -> [f32; 3] {
        let i = 3 * (y * self.width + x);
        [f32::from(self.raw[i]), f32::from(self.raw[i + 1]), f32::from(self.raw[i + 2])].map(|c| c * (1.0 / 255.0))
    }
}

/// Mean of the three channels.
pub fn luminance(p: [f32; 3]) -> f32 {
    (p[0] + p[1] + p[2]) / 3.0
}

/// How much redder than its other channels a pixel is, relative to its brightness: about 0.6
/// for the door's leaf or the thermometer's liquid in any light, near 0 for greys.
pub fn redness(p: [f32; 3]) -> f32 {
    (p[0] - p[1].max(p[2])) / (p[0] + p[1] + p[2] + 0.05)
}

/// Blue over the mean of red and green, relative to brightness: linear in the channels, so
/// zero-mean sensor noise on a grey pixel averages to zero (for measuring, not thresholding).
pub fn blueness_linear(p: [f32; 3]) -> f32 {
    (p[2] - 0.5 * (p[0] + p[1])) / (p[0] + p[1] + p[2] + 0.05)
}

/// Red against both grey and the thermometer's blue marks ([0.10, 0.22, 0.80]), relative to
/// brightness: the channels weighed by (0.58, −0.70, 0.12), the cross product of grey and the
/// mark's colour. Zero on the board, on the marks and on any blend of them (blur spreads a mark
/// across the liquid's top when the reading is near 40 °C), near zero on the glass, 0.42 on the
/// liquid.
pub fn red_not_blue(p: [f32; 3]) -> f32 {
    (0.58 * p[0] - 0.70 * p[1] + 0.12 * p[2]) / (p[0] + p[1] + p[2] + 0.05)
}

/// The same as [`redness`] for green over red and blue.
pub fn greenness(p: [f32; 3]) -> f32 {
    (p[1] - p[0].max(p[2])) / (p[0] + p[1] + p[2] + 0.05)
}

/// The `q`-quantile (0 … 1) of `values` (which it reorders).
pub fn quantile(values: &mut [f32], q: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let k = ((values.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, v, _) = values.select_nth_unstable_by(k, f32::total_cmp);
    *v
}

/// The `q`-quantile of `values` in 0 … 1, to 1/1024, from a histogram: linear time, for the
/// patch-wide levels the classifiers set their thresholds by.
pub fn quantile_unit(values: impl Iterator<Item = f32>, q: f32) -> f32 {
    const BINS: usize = 1024;
    let mut counts = [0u32; BINS];
    let mut n = 0u32;
    for v in values {
        counts[((v.clamp(0.0, 1.0) * (BINS - 1) as f32) as usize).min(BINS - 1)] += 1;
        n += 1;
    }
    let target = (q.clamp(0.0, 1.0) * n as f32).ceil().max(1.0) as u32;
    let mut seen = 0;
    for (i, &c) in counts.iter().enumerate() {
        seen += c;
        if seen >= target {
            return (i as f32 + 0.5) / (BINS - 1) as f32;
        }
    }
    1.0
}
