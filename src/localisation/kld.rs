//! KLD-sampling (Fox, "Adapting the Sample Size in Particle Filters Through KLD-Sampling",
//! IJRR 2003): draw particles until their number bounds, with probability `z`, the
//! Kullback–Leibler distance between the sample and the posterior by `err`, given how many bins
//! of the pose space the sample occupies. Bins are 0.5 m × 0.5 m × 10°, as in Nav2 AMCL.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};

use crate::geometry::Pose;

/// The bins a sample has occupied so far.
#[derive(Debug, Default)]
pub struct KldBins {
    occupied: HashSet<u64, BuildHasherDefault<BinHasher>>,
}

impl KldBins {
    /// Adds a particle's pose.
    pub fn add(&mut self, pose: Pose) {
        // Offsets keep the bin numbers positive on any map within ±500 km, so that truncation
        // is the floor; 21 bits each pack them into one key.
        let x = ((pose.x * 2.0 + 1_000_000.0) as u64) & 0x1f_ffff;
        let y = ((pose.y * 2.0 + 1_000_000.0) as u64) & 0x1f_ffff;
        let yaw = ((pose.yaw_rad.to_degrees() / 10.0 + 100.0) as u64) & 0xff;
        self.occupied.insert((x << 29) | (y << 8) | yaw);
    }

    /// How many bins are occupied.
    pub fn count(&self) -> usize {
        self.occupied.len()
    }
}

/// A multiplicative hash for the packed bin keys: SipHash, the standard one, costs more than the
/// rest of a particle's resampling.
#[derive(Debug, Default)]
pub struct BinHasher(u64);

impl Hasher for BinHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
    }

    fn write_u64(&mut self, value: u64) {
        self.0 = (value ^ (value >> 29)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// KLD-sampling's bound for given ε and confidence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KldBound {
    err: f64,
    z: f64,
}

impl KldBound {
    /// The bound for error `err` with confidence `z_confidence`.
    pub fn new(err: f32, z_confidence: f32) -> Self {
        Self { err: f64::from(err), z: standard_normal_quantile(f64::from(z_confidence)) }
    }

    /// The number of particles KLD-sampling asks for with `bins` occupied: the Wilson–Hilferty
    /// approximation of the χ² quantile, n = (k − 1)/(2ε) · (1 − 2/(9(k − 1)) + √(2/(9(k − 1)))·z)³,
    /// with z the upper quantile of the standard normal. One bin asks for none.
    pub fn particles(&self, bins: usize) -> usize {
        if bins <= 1 {
            return 0;
        }
        let k = (bins - 1) as f64;
        let a = 2.0 / (9.0 * k);
        let n = k / (2.0 * self.err) * (1.0 - a + a.sqrt() * self.z).powi(3);
        n.ceil() as usize
    }
}

/// `KldBound::particles` in one call.
#[cfg(test)]
fn kld_bound(bins: usize, err: f32, z_confidence: f32) -> usize {
    KldBound::new(err, z_confidence).particles(bins)
}

/// The standard normal quantile (Acklam's rational approximation, relative error below 1.2e-9).
fn standard_normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -39.696_830_286_653_76,
        220.946_098_424_520_5,
        -275.928_510_446_968_7,
        138.357_751_867_269,
        -30.664_798_066_147_16,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -54.476_098_798_224_06,
        161.585_836_858_040_9,
        -155.698_979_859_886_6,
        66.801_311_887_719_72,
        -13.280_681_552_885_72,
    ];
    const C: [f64; 6] = [
        -0.007_784_894_002_430_293,
        -0.322_396_458_041_136_4,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] =
        [0.007_784_695_709_041_462, 0.322_467_129_070_039_8, 2.445_134_137_142_996, 3.754_408_661_907_416];
    let low = 0.024_25;
    if p < low {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - low {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -standard_normal_quantile(1.0 - p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantile_matches_tables() {
        // Published values: z(0.99) = 2.326348, z(0.975) = 1.959964, z(0.5) = 0.
        assert!((standard_normal_quantile(0.99) - 2.326_348).abs() < 1e-5);
        assert!((standard_normal_quantile(0.975) - 1.959_964).abs() < 1e-5);
        assert!(standard_normal_quantile(0.5).abs() < 1e-9);
        assert!((standard_normal_quantile(0.01) + 2.326_348).abs() < 1e-5);
    }

    #[test]
    fn the_bound_matches_fox_by_hand() {
        // k = 2 bins, ε = 0.05, z = 2.326348: (1/0.1)·(1 − 2/9 + √(2/9)·2.326348)³
        // = 10 · (0.777778 + 1.096654)³ = 10 · 6.5795… ≈ 65.8 → 66.
        assert_eq!(kld_bound(2, 0.05, 0.99), 66);
        // More bins ask for more particles, roughly (k − 1)/(2ε) for many.
        assert!(kld_bound(100, 0.05, 0.99) > kld_bound(10, 0.05, 0.99));
        let many = kld_bound(1000, 0.05, 0.99) as f64;
        assert!(many > 999.0 / 0.1 && many < 1.2 * 999.0 / 0.1);
        assert_eq!(kld_bound(1, 0.05, 0.99), 0);
    }
}
