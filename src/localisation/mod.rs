//! Localisation: where the robot believes it is, from its wheel odometry, its lidar and the map
//! — Monte Carlo localisation as Nav2's AMCL does it, or odometry alone for comparison.
//!
//! In: odometry poses and lidar scans (sensor data), the map. Out: the pose estimate
//! ([`Localiser::pose`]) that navigation, the camera, the person detector and acting use. The
//! simulator's true pose never enters; it is compared with the estimate only by the caller's
//! scoring.
//!
//! Like AMCL, the filter updates when the odometry has moved `update_min_d_m` or turned
//! `update_min_a_rad` since the last update (and on the first scan); between updates the
//! estimate is the last update's carried on by the odometry since (AMCL's map → odom transform).

mod config;
mod field;
mod filter;
mod kld;

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

pub use config::{LocalisationConfig, LocaliserKind};
pub use field::{LikelihoodField, free_cells};
pub use filter::{Estimate, Particle, ParticleFilter};

use crate::geometry::Pose;
use crate::map::Map;
use crate::sim::{MotionSplit, Scan, compose, relative};

/// How widely [`Localiser::relocalise`] spreads the particles about the estimate: σ in x and y
/// \[m\] …
const RELOCALISE_M: f32 = 1.0;
/// … and in heading \[°\].
const RELOCALISE_DEG: f32 = 30.0;

/// The localiser's work so far.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LocaliserStats {
    /// Filter updates (motion, measurement, resampling).
    pub updates: u64,
    /// Wall time spent in them \[s\].
    pub update_secs: f64,
    /// Particles summed over the updates (after resampling).
    pub particles: u64,
}

/// The robot's localiser.
pub struct Localiser {
    config: LocalisationConfig,
    field: Option<LikelihoodField>,
    broad: Option<LikelihoodField>,
    filter: Option<ParticleFilter>,
    /// The estimate at the last update, and the odometry then.
    at_update: Estimate,
    odometry_at_update: Pose,
    updated_once: bool,
    stats: LocaliserStats,
}

/// Why a localiser cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LocalisationError {
    /// Global localisation on a map with no cell the robot fits on.
    #[error("the map has no free cell the robot fits on, so there is nowhere to put particles")]
    NoFreeSpace,
}

impl Localiser {
    /// A localiser on `map` for a robot of `radius_m` with a lidar reaching `max_range_m`. It is
    /// told the robot starts at `start` unless the config asks for global localisation;
    /// `odometry` is the odometry's pose at that moment.
    pub fn new(
        config: LocalisationConfig,
        map: &Map,
        radius_m: f32,
        max_range_m: f32,
        start: Pose,
        odometry: Pose,
        rng: ChaCha8Rng,
    ) -> Result<Self, LocalisationError> {
        let (field, broad, filter) = match config.kind {
            LocaliserKind::Odometry => (None, None, None),
            LocaliserKind::Amcl => {
                let field = LikelihoodField::new(map, &config, radius_m, max_range_m);
                let broad = LikelihoodField::broad(map, &config, radius_m, max_range_m);
                let filter = if config.global {
                    ParticleFilter::global(config, &field, rng).ok_or(LocalisationError::NoFreeSpace)?
                } else {
                    ParticleFilter::around(config, start, rng)
                };
                (Some(field), Some(broad), Some(filter))
            }
        };
        let at_update = filter.as_ref().map_or(Estimate { pose: start, covariance: [[0.0; 3]; 3] }, |f| f.estimate());
        Ok(Self {
            config,
            field,
            broad,
            filter,
            at_update,
            odometry_at_update: odometry,
            updated_once: false,
            stats: LocaliserStats::default(),
        })
    }

    /// Takes a scan made when the odometry read `odometry`; updates the filter if the robot
    /// has moved enough since the last update. Returns whether it updated.
    pub fn on_scan(&mut self, scan: &Scan, odometry: Pose) -> bool {
        let (Some(filter), Some(field), Some(broad)) = (self.filter.as_mut(), self.field.as_ref(), self.broad.as_ref())
        else {
            return false;
        };
        let moved = relative(self.odometry_at_update, odometry);
        let due = !self.updated_once
            || moved.x.hypot(moved.y) >= self.config.update_min_d_m
            || moved.yaw_rad.abs() >= self.config.update_min_a_rad;
        if !due {
            return false;
        }
        let started = Instant::now();
        filter.predict(MotionSplit::between(self.odometry_at_update, odometry));
        // The estimate of the weighed particles, before resampling adds new ones anywhere.
        if filter.correct(scan, field) > 0 {
            self.at_update = filter.weighed();
            filter.resample(field, broad);
        } else {
            // No beam to weigh by: the particles only moved.
            self.at_update = filter.estimate();
        }
        self.odometry_at_update = odometry;
        self.updated_once = true;
        self.stats.updates += 1;
        self.stats.particles += filter.particles().len() as u64;
        self.stats.update_secs += started.elapsed().as_secs_f64();
        true
    }

    /// Searches for the robot again around where it is believed to be, the odometry reading
    /// `odometry`: particles spread σ 1 m and 30° (`RELOCALISE_M`, `RELOCALISE_DEG`) about the estimate,
    /// and some drawn from the scans, until the filter settles. For a robot whose estimate
    /// puts it where it cannot be (inside a wall): the error that put it there is most likely
    /// small, and a search over the whole map would take longer and may settle on a place alike.
    pub fn relocalise(&mut self, odometry: Pose) {
        let believed = self.pose(odometry);
        if let Some(filter) = self.filter.as_mut() {
            filter.widen(believed, RELOCALISE_M, RELOCALISE_DEG.to_radians());
            self.at_update = filter.estimate();
            self.odometry_at_update = odometry;
            // The next scan updates at once.
            self.updated_once = false;
        }
    }

    /// Where the robot believes it is now, the odometry reading `odometry`.
    pub fn pose(&self, odometry: Pose) -> Pose {
        compose(self.at_update.pose, relative(self.odometry_at_update, odometry))
    }

    /// The last update's estimate (its covariance; its pose as of that update).
    pub fn last_estimate(&self) -> Estimate {
        self.at_update
    }

    /// The particles (none without a filter).
    pub fn particles(&self) -> &[Particle] {
        self.filter.as_ref().map_or(&[], |f| f.particles())
    }

    /// The work so far.
    pub fn stats(&self) -> LocaliserStats {
        self.stats
    }
}
