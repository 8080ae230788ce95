//! Wheel odometry: the pose the robot would estimate from its wheel encoders.
//!
//! The error is the usual odometry motion model of a differential drive (Thrun, Burgard & Fox,
//! *Probabilistic Robotics*, table 5.6; Nav2 AMCL's `DifferentialMotionModel`): a motion is a
//! rotation δ_rot1 towards where the robot went, a translation δ_trans and a rotation δ_rot2 to
//! its final heading, and each is read with a zero-mean Gaussian error of variance
//!
//!   δ_rot1: α1·δ_rot1² + α2·δ_trans²      δ_trans: α3·δ_trans² + α4·(δ_rot1² + δ_rot2²)
//!   δ_rot2: α1·δ_rot2² + α2·δ_trans².
//!
//! Variances that grow with the square of the motion make the error depend on how the motion
//! is cut up, so the model is applied to *segments*: the true motion is integrated from the
//! body's twist, and once it has gone `segment_m` or turned `segment_rad` since the last draw,
//! the segment is read with the model's error and added to the odometry pose. These are AMCL's
//! update distances (0.25 m, 0.2 rad), the motion its model is stated over. Within a segment the
//! odometry follows the true motion, so its pose is continuous but for a small step at each
//! segment's end.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, within};
use crate::geometry::{Pose, wrap_angle};

use super::robot::Twist;

/// Odometry noise: the differential-drive motion model's α1…α4, per segment of motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryConfig {
    /// Rotation error from rotation \[rad²/rad²\].
    pub alpha1: f32,
    /// Rotation error from translation \[rad²/m²\].
    pub alpha2: f32,
    /// Translation error from translation \[m²/m²\].
    pub alpha3: f32,
    /// Translation error from rotation \[m²/rad²\].
    pub alpha4: f32,
    /// A segment ends after this much travel \[m\].
    pub segment_m: f32,
    /// … or this much turning \[rad\].
    pub segment_rad: f32,
}

impl Default for OdometryConfig {
    fn default() -> Self {
        // ROBOTIS publishes no odometry error for the TurtleBot3; these give a 1 % (σ) distance
        // error on straight runs — the wheel-slip σ this simulator used before — 2 % on turns,
        // and about 0.3° of heading error per 0.25 m driven (Borenstein & Feng's UMBmark
        // measured non-systematic errors of this order on small differential drives).
        Self { alpha1: 4e-4, alpha2: 2e-4, alpha3: 1e-4, alpha4: 1e-4, segment_m: 0.25, segment_rad: 0.2 }
    }
}

impl OdometryConfig {
    /// No error at all.
    pub fn exact() -> Self {
        Self { alpha1: 0.0, alpha2: 0.0, alpha3: 0.0, alpha4: 0.0, ..Self::default() }
    }

    /// Checks the noise, naming the field within `odometry`.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        for (name, value) in
            [("alpha1", self.alpha1), ("alpha2", self.alpha2), ("alpha3", self.alpha3), ("alpha4", self.alpha4)]
        {
            within(name, f64::from(value), 0.0, 1.0)?;
        }
        within("segment_m", f64::from(self.segment_m), 0.01, 10.0)?;
        within("segment_rad", f64::from(self.segment_rad), 0.01, 6.3)
    }
}

/// A motion as the odometry model splits it: rotate, translate, rotate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionSplit {
    /// The first rotation \[rad\].
    pub rot1: f32,
    /// The translation \[m\].
    pub trans: f32,
    /// The second rotation \[rad\].
    pub rot2: f32,
}

impl MotionSplit {
    /// The split of the motion from `from` to `to` (both in one frame).
    pub fn between(from: Pose, to: Pose) -> Self {
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let trans = dx.hypot(dy);
        // Turning on the spot: the direction of a millimetre's drift means nothing.
        let rot1 = if trans < 0.01 { 0.0 } else { wrap_angle(dy.atan2(dx) - from.yaw_rad) };
        Self { rot1, trans, rot2: wrap_angle(to.yaw_rad - from.yaw_rad - rot1) }
    }

    /// `pose` moved by this split.
    pub fn apply(&self, pose: Pose) -> Pose {
        let (s, c) = (pose.yaw_rad + self.rot1).sin_cos();
        Pose::new(pose.x + self.trans * c, pose.y + self.trans * s, wrap_angle(pose.yaw_rad + self.rot1 + self.rot2))
    }

    /// The split read with the model's error, drawn from `rng`.
    pub fn noisy(&self, a: &OdometryConfig, rng: &mut impl Rng) -> Self {
        self.spread(a).draw(self, rng)
    }

    /// The σ of each part's error under the model `a` (the same for every particle a filter
    /// moves by this split).
    pub fn spread(&self, a: &OdometryConfig) -> MotionSpread {
        // Driving backwards, δ_rot1 is near ±π; its error is that of the small turn it stands for.
        let rot1 = wrap_angle(self.rot1).abs().min(wrap_angle(self.rot1 - std::f32::consts::PI).abs());
        let rot2 = wrap_angle(self.rot2).abs().min(wrap_angle(self.rot2 - std::f32::consts::PI).abs());
        let trans = self.trans;
        let sd = |variance: f32| variance.max(0.0).sqrt();
        MotionSpread {
            rot1: sd(a.alpha1 * rot1 * rot1 + a.alpha2 * trans * trans),
            trans: sd(a.alpha3 * trans * trans + a.alpha4 * (rot1 * rot1 + rot2 * rot2)),
            rot2: sd(a.alpha1 * rot2 * rot2 + a.alpha2 * trans * trans),
        }
    }
}

/// The σ of a motion's parts' errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionSpread {
    rot1: f32,
    trans: f32,
    rot2: f32,
}

impl MotionSpread {
    /// `split` with one draw of the errors.
    pub fn draw(&self, split: &MotionSplit, rng: &mut impl Rng) -> MotionSplit {
        let mut normal = || rng.sample::<f32, _>(StandardNormal);
        MotionSplit {
            rot1: split.rot1 - self.rot1 * normal(),
            trans: split.trans - self.trans * normal(),
            rot2: split.rot2 - self.rot2 * normal(),
        }
    }
}

/// `pose` composed with `delta`, a motion expressed in `pose`'s frame.
pub fn compose(pose: Pose, delta: Pose) -> Pose {
    let (s, c) = pose.yaw_rad.sin_cos();
    Pose::new(
        pose.x + c * delta.x - s * delta.y,
        pose.y + s * delta.x + c * delta.y,
        wrap_angle(pose.yaw_rad + delta.yaw_rad),
    )
}

/// The motion from `from` to `to`, expressed in `from`'s frame (the inverse of [`compose`]).
pub fn relative(from: Pose, to: Pose) -> Pose {
    let (s, c) = from.yaw_rad.sin_cos();
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    Pose::new(c * dx + s * dy, -s * dx + c * dy, wrap_angle(to.yaw_rad - from.yaw_rad))
}

/// Dead-reckoned pose from the wheels.
pub struct Odometry {
    config: OdometryConfig,
    rng: ChaCha8Rng,
    /// The odometry pose at the end of the last segment.
    settled: Pose,
    /// The true motion since then, in the frame of the segment's start.
    segment: Pose,
    /// The last twist the encoders measured.
    twist: Twist,
}

impl Odometry {
    /// Starts at `start` (the robot is told where its dock is).
    pub fn new(config: OdometryConfig, rng: ChaCha8Rng, start: Pose) -> Self {
        Self { config, rng, settled: start, segment: Pose::default(), twist: Twist::default() }
    }

    /// Integrates one step in which the robot truly moved with `true_twist`, at the step's
    /// midpoint heading.
    pub fn update(&mut self, true_twist: Twist, dt_secs: f32) {
        self.twist = true_twist;
        let turn = true_twist.angular_radps * dt_secs;
        let mid_yaw = self.segment.yaw_rad + turn / 2.0;
        let distance = true_twist.linear_mps * dt_secs;
        self.segment.x += distance * mid_yaw.cos();
        self.segment.y += distance * mid_yaw.sin();
        // Not wrapped: a segment's turning is compared with segment_rad.
        self.segment.yaw_rad += turn;
        let travelled = self.segment.x.hypot(self.segment.y);
        if travelled >= self.config.segment_m || self.segment.yaw_rad.abs() >= self.config.segment_rad {
            let split = MotionSplit::between(Pose::default(), self.segment);
            self.settled = split.noisy(&self.config, &mut self.rng).apply(self.settled);
            self.segment = Pose::default();
        }
    }

    /// The odometry pose.
    pub fn pose(&self) -> Pose {
        compose(self.settled, self.segment)
    }

    /// The twist the encoders last measured (the wheels' speeds are read exactly; slip shows as
    /// the segments' error).
    pub fn twist(&self) -> Twist {
        self.twist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Stream, rng_for};

    #[test]
    fn noiseless_odometry_integrates_a_quarter_circle() {
        let mut odom = Odometry::new(OdometryConfig::exact(), rng_for(1, Stream::Odometry), Pose::default());
        // v = 0.1 m/s and ω = 0.5 rad/s for 2π s turn the robot by π on a circle of radius 0.2 m.
        let steps = 10_000;
        let dt = std::f32::consts::TAU / steps as f32;
        for _ in 0..steps {
            odom.update(Twist::new(0.1, 0.5), dt);
        }
        // Half a circle of radius v/ω = 0.2 m ends at (0, 0.4) facing −x.
        let p = odom.pose();
        assert!(p.x.abs() < 1e-3 && (p.y - 0.4).abs() < 1e-3, "{p:?}");
        assert!((p.yaw_rad.abs() - std::f32::consts::PI).abs() < 1e-3);
    }

    #[test]
    fn a_split_applied_gives_the_motion_back() {
        let from = Pose::new(1.0, 2.0, 0.3);
        let to = Pose::new(1.5, 1.8, -1.0);
        let back = MotionSplit::between(from, to).apply(from);
        assert!((back.x - to.x).abs() < 1e-5 && (back.y - to.y).abs() < 1e-5);
        assert!(wrap_angle(back.yaw_rad - to.yaw_rad).abs() < 1e-5);
        let r = relative(from, to);
        let again = compose(from, r);
        assert!((again.x - to.x).abs() < 1e-5 && (again.y - to.y).abs() < 1e-5);
    }

    #[test]
    fn the_distance_error_has_the_models_spread() {
        // Straight 0.25 m segments: δ_trans's σ is √α3 · 0.25 m, so 1,000 of them give a total
        // with σ = √1000 · 0.01 · 0.25 m ≈ 0.079 m; over 200 seeds the sample σ is within 15 %.
        // (Without α2: heading errors would shorten the run along x by far more.)
        let config = OdometryConfig { alpha2: 0.0, ..OdometryConfig::default() };
        let errors: Vec<f32> = (0..200)
            .map(|seed| {
                let mut odom = Odometry::new(config, rng_for(seed, Stream::Odometry), Pose::default());
                for _ in 0..1000 {
                    odom.update(Twist::new(0.25, 0.0), 1.0);
                }
                odom.pose().x - 250.0
            })
            .collect();
        let mean = errors.iter().sum::<f32>() / errors.len() as f32;
        let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f32>() / errors.len() as f32).sqrt();
        let expected = (1000.0f32).sqrt() * 0.01 * 0.25;
        assert!((sd - expected).abs() < 0.15 * expected, "σ {sd} against {expected}");
    }
}
