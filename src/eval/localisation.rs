//! How well the robot knew where it was: its estimate against the true pose, sampled at every
//! scan while it is out (ground truth, scoring only).

use serde::Serialize;

use crate::geometry::{Pose, wrap_angle};
use crate::localisation::LocaliserStats;

/// An error above this means the robot is lost \[m\] (the kidnapped-robot trials' criterion).
pub const LOST_ABOVE_M: f32 = 0.45;

/// The summary's `localisation` object.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LocalisationSummary {
    /// Root-mean-square position error over the samples (absolute trajectory error) \[m\].
    pub ate_rmse_m: f32,
    /// Root-mean-square heading error \[°\].
    pub heading_rmse_deg: f32,
    /// 95th percentile of the position error \[m\].
    pub p95_error_m: f32,
    /// Largest position error \[m\].
    pub max_error_m: f32,
    /// Filter updates.
    pub updates: u64,
    /// Mean wall time of an update \[ms\] (differs between identical runs).
    pub mean_update_ms: f64,
    /// Mean particle count after an update.
    pub mean_particles: f64,
    /// Time with the position error above 0.45 m \[s\].
    pub lost_secs: f64,
}

/// One comparison of the estimate with the truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSample {
    /// Sim time \[s\].
    pub time_secs: f64,
    /// Position error \[m\].
    pub error_m: f32,
    /// Heading error, absolute \[rad\].
    pub heading_error_rad: f32,
    /// Whether the filter's covariance said it was converged.
    pub converged: bool,
}

/// The errors so far.
#[derive(Debug, Clone, Default)]
pub struct LocalisationScore {
    samples: Vec<ErrorSample>,
    lost_secs: f64,
}

impl LocalisationScore {
    /// Notes the estimate `believed` against the truth at `time_secs`, standing for `secs` of
    /// the run; `converged`: whether the filter believed itself converged.
    pub fn observe(&mut self, time_secs: f64, truth: Pose, believed: Pose, converged: bool, secs: f64) {
        let error_m = (truth.position() - believed.position()).length();
        let heading_error_rad = wrap_angle(truth.yaw_rad - believed.yaw_rad).abs();
        self.samples.push(ErrorSample { time_secs, error_m, heading_error_rad, converged });
        if error_m > LOST_ABOVE_M {
            self.lost_secs += secs;
        }
    }

    /// Every comparison so far, in time order.
    pub fn samples(&self) -> &[ErrorSample] {
        &self.samples
    }

    /// The summary, with the localiser's own counts.
    pub fn summary(&self, stats: &LocaliserStats) -> LocalisationSummary {
        let n = self.samples.len();
        let mut sorted: Vec<f32> = self.samples.iter().map(|s| s.error_m).collect();
        sorted.sort_by(f32::total_cmp);
        let rms = |sum_sq: f64| if n == 0 { 0.0 } else { (sum_sq / n as f64).sqrt() };
        let sum_sq: f64 = sorted.iter().map(|e| f64::from(*e).powi(2)).sum();
        let heading_sq: f64 = self.samples.iter().map(|s| f64::from(s.heading_error_rad).powi(2)).sum();
        LocalisationSummary {
            ate_rmse_m: rms(sum_sq) as f32,
            heading_rmse_deg: rms(heading_sq).to_degrees() as f32,
            // The nearest-rank percentile.
            p95_error_m: if n == 0 { 0.0 } else { sorted[((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1] },
            max_error_m: sorted.last().copied().unwrap_or(0.0),
            updates: stats.updates,
            mean_update_ms: if stats.updates == 0 { 0.0 } else { stats.update_secs * 1e3 / stats.updates as f64 },
            mean_particles: if stats.updates == 0 { 0.0 } else { stats.particles as f64 / stats.updates as f64 },
            lost_secs: self.lost_secs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_summarise_by_hand() {
        let mut score = LocalisationScore::default();
        // Errors 0.3, 0.4 and 0.5 m (the last lost), headings off by 0, 0 and 3°.
        let truth = Pose::new(0.0, 0.0, 0.0);
        score.observe(0.0, truth, Pose::new(0.3, 0.0, 0.0), true, 0.2);
        score.observe(0.2, truth, Pose::new(0.0, 0.4, 0.0), true, 0.2);
        score.observe(0.4, truth, Pose::new(0.3, 0.4, 3f32.to_radians()), true, 0.2);
        let s = score.summary(&LocaliserStats { updates: 4, update_secs: 0.002, particles: 2000 });
        // √((0.09 + 0.16 + 0.25) / 3) = √(0.1667) = 0.4082; heading √(9/3) = 1.732°.
        assert!((s.ate_rmse_m - 0.408_25).abs() < 1e-4, "{s:?}");
        assert!((s.heading_rmse_deg - 1.732_05).abs() < 1e-3);
        assert!((s.p95_error_m - 0.5).abs() < 1e-6 && (s.max_error_m - 0.5).abs() < 1e-6);
        assert!((s.lost_secs - 0.2).abs() < 1e-9);
        assert!((s.mean_update_ms - 0.5).abs() < 1e-9 && (s.mean_particles - 500.0).abs() < 1e-9);
    }
}
