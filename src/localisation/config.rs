//! The localiser's parameters, as the scenario's `[localisation]` section gives them.
//!
//! Defaults are Nav2 AMCL's (nav2_params.yaml of nav2_bringup) or the issue's, except:
//! `min_particles` 200, `confident_beams` 30 and `confident_particles` 100 (the look-ups are
//! most of an update, and a converged filter needs fewer); beam skipping on; σ_hit (0.05 m, from the lidar's accuracy); the motion model's α, a few
//! times the simulated odometry's own (Nav2's 0.2 suit a real robot whose odometry error nobody
//! measured; here it is known); the recovery rates α_slow 0.001 and α_fast 0.1 (the issue's; Nav2 ships 0, recovery
//! off); and `kld_z` is a confidence whose standard normal quantile KLD-sampling takes, as in
//! Fox's paper (Nav2 puts 0.99 itself where the quantile belongs).

use serde::{Deserialize, Serialize};

use crate::checks::{FieldProblem, positive, within};
use crate::geometry::PoseSpec;

/// Where the pose comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LocaliserKind {
    /// Monte Carlo localisation on the lidar and the map (AMCL).
    #[default]
    Amcl,
    /// Wheel odometry alone, from the start pose: dead reckoning, for comparison.
    Odometry,
}

/// `[localisation]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocalisationConfig {
    /// Which localiser.
    pub kind: LocaliserKind,
    /// Start with particles over all free space instead of around the start pose.
    pub global: bool,
    /// Where the robot is told it starts; none: where it truly starts (`robot.start`, as a
    /// robot is put on its dock).
    pub initial_pose: Option<PoseSpec>,
    /// The start pose's uncertainty, σ of x and of y \[m\].
    pub initial_stddev_m: f32,
    /// … and of the heading \[°\].
    pub initial_stddev_deg: f32,
    /// Fewest particles.
    pub min_particles: usize,
    /// Most particles.
    pub max_particles: usize,
    /// Beams used of each scan.
    pub beams: usize,
    /// Beams used of each scan once the filter is confident (its estimate within 5 cm and 2°):
    /// the look-ups are most of an update, and a converged cloud needs fewer to stay put.
    pub confident_beams: usize,
    /// KLD-sampling's floor once the filter is confident (as for `confident_beams`): a cloud
    /// a few centimetres wide fills one of KLD's bins, and the floor alone sets its size.
    pub confident_particles: usize,
    /// Weight of the Gaussian hit term of the likelihood field.
    pub z_hit: f32,
    /// Weight of the uniform random term.
    pub z_rand: f32,
    /// σ of the hit term \[m\].
    pub sigma_hit_m: f32,
    /// σ of the hit term of the field that scores the particles a lost filter draws from the
    /// scan \[m\].
    pub sigma_lost_m: f32,
    /// Distance to the nearest wall beyond which an end point counts as this far \[m\].
    pub likelihood_max_dist_m: f32,
    /// Skip the beams the map does not explain (Nav2's `do_beamskip`): a beam whose end point
    /// lies within `beam_skip_distance_m` of a wall for no more than `beam_skip_threshold` of
    /// the particles hit something not on the map — the occupant, a door leaf — and is left
    /// out of the weights, unless more than `beam_skip_error_threshold` of the beams would be
    /// (then the filter, not the world, is wrong).
    pub beam_skip: bool,
    /// … the distance \[m\] …
    pub beam_skip_distance_m: f32,
    /// … the share of particles …
    pub beam_skip_threshold: f32,
    /// … and the share of beams.
    pub beam_skip_error_threshold: f32,
    /// KLD-sampling's bound on the error between the sample and the true posterior.
    pub kld_err: f32,
    /// KLD-sampling's confidence (the upper standard normal quantile is taken of it).
    pub kld_z: f32,
    /// Update after this much travel \[m\] …
    pub update_min_d_m: f32,
    /// … or this much turning \[rad\].
    pub update_min_a_rad: f32,
    /// Rate of the long-term average of the measurement likelihood (augmented MCL).
    pub alpha_slow: f32,
    /// Rate of the short-term average.
    pub alpha_fast: f32,
    /// The motion model's α1 … α4 (see `sim::OdometryConfig`).
    pub alpha1: f32,
    /// α2.
    pub alpha2: f32,
    /// α3.
    pub alpha3: f32,
    /// α4.
    pub alpha4: f32,
}

impl Default for LocalisationConfig {
    fn default() -> Self {
        Self {
            kind: LocaliserKind::Amcl,
            global: false,
            initial_pose: None,
            initial_stddev_m: 0.1,
            initial_stddev_deg: 5.0,
            // Nav2's 500 is KLD-sampling's floor, where a converged filter sits: at 200 a day
            // of the small house has the same ATE (0.018 m) and its updates cost 40 % less.
            min_particles: 200,
            max_particles: 2000,
            beams: 60,
            confident_beams: 30,
            confident_particles: 100,
            z_hit: 0.5,
            z_rand: 0.5,
            // Nav2's 0.2 m is 8 times the LDS-01's own σ at 1 m (2.5 %); with it the estimate
            // wanders by 2 cm, which in a 0.5 m doorway is a wall contact (METHOD.md).
            sigma_hit_m: 0.05,
            // Nav2's σ_hit: wide enough for a candidate decimetres from the truth to stand out.
            sigma_lost_m: 0.2,
            likelihood_max_dist_m: 2.0,
            // Nav2 ships beam skipping off, its numbers on. On: the occupant standing 0.75 m
            // from the robot in a corridor of the IPA apartment hid a sixth of the beams, the
            // true pose scored worse than a place across the flat and the filter jumped there.
            beam_skip: true,
            beam_skip_distance_m: 0.5,
            beam_skip_threshold: 0.3,
            beam_skip_error_threshold: 0.9,
            kld_err: 0.05,
            kld_z: 0.99,
            update_min_d_m: 0.25,
            update_min_a_rad: 0.2,
            alpha_slow: 0.001,
            alpha_fast: 0.1,
            alpha1: 0.002,
            alpha2: 0.001,
            alpha3: 0.0005,
            alpha4: 0.0005,
        }
    }
}

impl LocalisationConfig {
    /// Checks the numbers, naming the field within `localisation`.
    pub fn validate(&self) -> Result<(), FieldProblem> {
        if self.global && self.kind == LocaliserKind::Odometry {
            return Err(FieldProblem::new("global", "needs kind = \"amcl\": dead reckoning cannot start from no pose"));
        }
        if let Some(pose) = self.initial_pose
            && !(pose.x.is_finite() && pose.y.is_finite() && pose.yaw_deg.is_finite())
        {
            return Err(FieldProblem::new("initial_pose", format!("must be finite numbers, got {pose:?}")));
        }
        positive("initial_stddev_m", f64::from(self.initial_stddev_m))?;
        positive("initial_stddev_deg", f64::from(self.initial_stddev_deg))?;
        if self.min_particles == 0 || self.min_particles > self.max_particles {
            return Err(FieldProblem::new(
                "min_particles",
                format!(
                    "must be at least 1 and at most max_particles {}, got {}",
                    self.max_particles, self.min_particles
                ),
            ));
        }
        within("max_particles", self.max_particles as f64, 1.0, 1e6)?;
        within("beams", self.beams as f64, 1.0, 1e5)?;
        within("confident_beams", self.confident_beams as f64, 1.0, 1e5)?;
        within("confident_particles", self.confident_particles as f64, 1.0, self.max_particles as f64)?;
        within("z_hit", f64::from(self.z_hit), 0.0, 1.0)?;
        within("z_rand", f64::from(self.z_rand), 0.0, 1.0)?;
        if self.z_rand <= 0.0 {
            // Without the uniform term an end point far from every wall has likelihood 0, and
            // one such beam (the occupant in front of the lidar) zeroes every particle.
            return Err(FieldProblem::new("z_rand", format!("must be > 0, got {}", self.z_rand)));
        }
        positive("sigma_hit_m", f64::from(self.sigma_hit_m))?;
        positive("sigma_lost_m", f64::from(self.sigma_lost_m))?;
        positive("likelihood_max_dist_m", f64::from(self.likelihood_max_dist_m))?;
        positive("beam_skip_distance_m", f64::from(self.beam_skip_distance_m))?;
        within("beam_skip_threshold", f64::from(self.beam_skip_threshold), 0.0, 1.0)?;
        within("beam_skip_error_threshold", f64::from(self.beam_skip_error_threshold), 0.0, 1.0)?;
        within("kld_err", f64::from(self.kld_err), 1e-4, 1.0)?;
        within("kld_z", f64::from(self.kld_z), 0.5, 0.999_999)?;
        positive("update_min_d_m", f64::from(self.update_min_d_m))?;
        positive("update_min_a_rad", f64::from(self.update_min_a_rad))?;
        within("alpha_slow", f64::from(self.alpha_slow), 0.0, 1.0)?;
        within("alpha_fast", f64::from(self.alpha_fast), 0.0, 1.0)?;
        for (name, value) in
            [("alpha1", self.alpha1), ("alpha2", self.alpha2), ("alpha3", self.alpha3), ("alpha4", self.alpha4)]
        {
            within(name, f64::from(value), 0.0, 10.0)?;
        }
        Ok(())
    }
}
