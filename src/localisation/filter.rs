//! The particle filter: sample the motion model, weigh by the likelihood field, resample by
//! KLD-sampling with a low-variance draw, and inject random particles when the measurements
//! turn worse than they have been (augmented MCL, *Probabilistic Robotics* table 8.3).

use std::collections::HashMap;

use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::config::LocalisationConfig;
use super::field::LikelihoodField;
use super::kld::{KldBins, KldBound};
use crate::geometry::{Pose, wrap_angle};
use crate::sim::{MotionSplit, OdometryConfig, Scan};

/// A hypothesis of the robot's pose and its weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// The pose.
    pub pose: Pose,
    /// Its normalised weight (the weights sum to 1).
    pub weight: f32,
}

/// The filter's estimate: the weighted mean of its heaviest hypothesis, and the spread of all its
/// particles about it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// The weighted mean of the particles near the heaviest place (the heading's circular mean).
    pub pose: Pose,
    /// Covariance of x, y and heading \[m², m·rad, rad²\], row-major.
    pub covariance: [[f32; 3]; 3],
}

impl Estimate {
    /// Whether the filter is sure of itself: σ below 0.2 m in x and y and below 10° in heading
    /// (what the trials' `false_converged` tests the error against).
    pub fn converged(&self) -> bool {
        let c = &self.covariance;
        c[0][0].sqrt() < 0.2 && c[1][1].sqrt() < 0.2 && c[2][2].sqrt() < 10f32.to_radians()
    }
}

/// The particle filter.
pub struct ParticleFilter {
    config: LocalisationConfig,
    particles: Vec<Particle>,
    rng: ChaCha8Rng,
    w_slow: f64,
    w_fast: f64,
    /// A global start: the first update replaces every particle by ones drawn from the scan.
    reset_pending: bool,
    /// Updates left of a search (after a global start or once lost), counted down while the
    /// filter stays converged.
    searching: u32,
    /// The estimate of the particles as last weighed (before resampling).
    weighed: Estimate,
    /// Updates in a row that asked for more than `LOST_INJECTION` new particles.
    asking: u32,
    /// Whether the last scan had too few beams to judge the filter by (see `WEAK_SCAN_SHARE`).
    weak_scan: bool,
    /// How many beams the last scan was asked for (`beams` or `confident_beams`).
    asked_beams: usize,
    /// Scratch: end points of the used beams in the robot frame.
    beams: Vec<(f32, f32)>,
    /// Scratch: those of the scan's usable beams that beam skipping left out of the weights.
    skipped: Vec<(f32, f32)>,
    /// Updates in a row that skipped more than `MISFIT_SHARE` of the usable beams.
    misfits: u32,
    /// Scratch: each particle's x, y, cos and sin of its heading.
    frames: Vec<[f32; 4]>,
    log_weights: Vec<f32>,
}

impl ParticleFilter {
    /// Particles drawn around `pose` with the config's initial σ.
    pub fn around(config: LocalisationConfig, pose: Pose, mut rng: ChaCha8Rng) -> Self {
        let (sd, sd_yaw) = (config.initial_stddev_m, config.initial_stddev_deg.to_radians());
        let particles = draw_around(config.max_particles, pose, sd, sd_yaw, &mut rng);
        Self::with(config, particles, rng)
    }

    /// Starts again from `pose` known only to `sd_m` and `sd_rad`, searching the scans meanwhile
    /// (as after a global start): what a robot does that finds its estimate where it cannot
    /// be. The likelihood's averages start afresh too: they were of the wrong place.
    pub fn widen(&mut self, pose: Pose, sd_m: f32, sd_rad: f32) {
        self.particles = draw_around(self.config.max_particles, pose, sd_m, sd_rad, &mut self.rng);
        (self.w_slow, self.w_fast, self.asking, self.misfits) = (0.0, 0.0, 0, 0);
        self.searching = SEARCH_UPDATES;
        self.weighed = self.estimate();
    }

    /// Particles over all the free space of `field` (global localisation).
    /// `None` if no cell is free for the robot.
    pub fn global(config: LocalisationConfig, field: &LikelihoodField, mut rng: ChaCha8Rng) -> Option<Self> {
        if field.free_cells().is_empty() {
            return None;
        }
        let n = config.max_particles;
        let particles =
            (0..n).map(|_| Particle { pose: random_pose(field, &mut rng), weight: 1.0 / n as f32 }).collect();
        let mut filter = Self::with(config, particles, rng);
        filter.reset_pending = true;
        Some(filter)
    }

    fn with(config: LocalisationConfig, particles: Vec<Particle>, rng: ChaCha8Rng) -> Self {
        let mut filter = Self {
            config,
            particles,
            rng,
            w_slow: 0.0,
            w_fast: 0.0,
            reset_pending: false,
            searching: 0,
            weighed: Estimate::default(),
            asking: 0,
            weak_scan: false,
            asked_beams: 0,
            beams: Vec::new(),
            skipped: Vec::new(),
            misfits: 0,
            frames: Vec::new(),
            log_weights: Vec::new(),
        };
        // Weighed or not, the particles as they start are what the filter is sure of.
        filter.weighed = filter.estimate();
        filter
    }

    /// The particles.
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// Moves every particle by the odometry's motion `split`, each with its own draw of the
    /// motion model's error.
    pub fn predict(&mut self, split: MotionSplit) {
        let model = OdometryConfig {
            alpha1: self.config.alpha1,
            alpha2: self.config.alpha2,
            alpha3: self.config.alpha3,
            alpha4: self.config.alpha4,
            ..OdometryConfig::default()
        };
        let spread = split.spread(&model);
        for particle in &mut self.particles {
            particle.pose = spread.draw(&split, &mut self.rng).apply(particle.pose);
        }
    }

    /// Weighs the particles by how well `scan` fits the map from each, updates the averages of
    /// the likelihood, and returns how many beams were used.
    pub fn correct(&mut self, scan: &Scan, field: &LikelihoodField) -> usize {
        self.select_beams(scan);
        if self.beams.is_empty() {
            return 0;
        }
        self.frames.clear();
        self.frames.extend(self.particles.iter().map(|p| {
            let (s, c) = p.pose.yaw_rad.sin_cos();
            [p.pose.x, p.pose.y, c, s]
        }));
        self.skipped.clear();
        if self.config.beam_skip {
            self.skip_beams(field);
        }
        weigh(&self.beams, &self.frames, field, &mut self.log_weights);
        // A filter converged in the wrong place explains few of the beams: beam skipping leaves
        // them out, and judged on the rest alone the filter would never find itself lost. The
        // occupant in front of the lidar hides a sixth; more than `MISFIT_SHARE` of the usable
        // beams skipped, `LOST_AFTER` scans in a row, is the filter lost.
        // (Not on a scan too weak to judge by: a handful of beams, half of them skipped, is the
        // middle of a wide room.)
        let usable = self.beams.len() + self.skipped.len();
        if usable as f32 >= WEAK_SCAN_SHARE * self.asked_beams as f32 {
            let misfit = self.skipped.len() as f32 > MISFIT_SHARE * usable as f32;
            self.misfits = if misfit { self.misfits + 1 } else { 0 };
        }
        let best = self.log_weights.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let mut total = 0.0f64;
        for (particle, &lw) in self.particles.iter_mut().zip(&self.log_weights) {
            let w = f64::from(particle.weight) * f64::from(lw - best).exp();
            particle.weight = w as f32;
            total += w;
        }
        for particle in &mut self.particles {
            particle.weight = (f64::from(particle.weight) / total) as f32;
        }
        // The mean likelihood (the prior weights sum to 1), per beam: ln(Σ wᵢ·pᵢ) / beams keeps
        // the number in range (a product of 60 densities under- or overflows).
        let w_avg = ((f64::from(best) + total.ln()) / self.beams.len() as f64).exp();
        // Judged on the weighed particles: after resampling, the new ones a search draws from
        // the scans would spread the cloud over every place alike.
        self.weighed = self.estimate();
        // A scan that sees little of the map (the middle of a room wider than the lidar's
        // reach) cannot tell a lost filter from a right one: a handful of beams fit many places
        // alike, and new particles drawn on them would be drawn anywhere.
        self.weak_scan = (self.beams.len() as f32) < WEAK_SCAN_SHARE * self.asked_beams as f32;
        if self.weak_scan {
            return self.beams.len();
        }
        if self.w_slow == 0.0 {
            self.w_slow = w_avg;
            self.w_fast = w_avg;
        } else {
            self.w_slow += f64::from(self.config.alpha_slow) * (w_avg - self.w_slow);
            self.w_fast += f64::from(self.config.alpha_fast) * (w_avg - self.w_fast);
        }
        let asks = self.w_slow > 0.0 && 1.0 - self.w_fast / self.w_slow > LOST_INJECTION;
        self.asking = if asks { self.asking + 1 } else { 0 };
        self.beams.len()
    }

    /// Leaves out of `beams` those the map does not explain (see
    /// [`LocalisationConfig::beam_skip`]), unless that would leave out too many. The beams
    /// left stay for the scan's other use, drawing new particles.
    ///
    /// The share is counted on at most [`SKIP_SAMPLE`] particles evenly spread through the
    /// set: it is a share, known to a few per cent from them, and counting it on all of them
    /// would double the update's look-ups.
    fn skip_beams(&mut self, field: &LikelihoodField) {
        // A confident cloud is centimetres wide: its particles agree on every beam, and a few
        // of them tell which beams the map explains.
        let sample = if self.confident() { CONFIDENT_SKIP_SAMPLE } else { SKIP_SAMPLE };
        let stride = self.frames.len().div_ceil(sample).max(1);
        let sample: Vec<[f32; 4]> = self.frames.iter().step_by(stride).copied().collect();
        let need = self.config.beam_skip_threshold * sample.len() as f32;
        let explained: Vec<bool> = self
            .beams
            .iter()
            .map(|&(bx, by)| {
                let near = sample
                    .iter()
                    .filter(|&&[x0, y0, c, s]| field.near_wall(x0 + c * bx - s * by, y0 + s * bx + c * by))
                    .count();
                near as f32 > need
            })
            .collect();
        let skipped = explained.iter().filter(|e| !**e).count();
        if (skipped as f32) < self.config.beam_skip_error_threshold * self.beams.len() as f32 {
            let mut keep = explained.into_iter();
            let skipped_beams = &mut self.skipped;
            self.beams.retain(|&beam| {
                let kept = keep.next().unwrap_or(true);
                if !kept {
                    skipped_beams.push(beam);
                }
                kept
            });
        }
    }

    /// Whether the last weighed estimate is within `CONFIDENT_M` and `CONFIDENT_DEG`.
    fn confident(&self) -> bool {
        let c = &self.weighed.covariance;
        c[0][0].max(c[1][1]).sqrt() < CONFIDENT_M && c[2][2].sqrt() < CONFIDENT_DEG.to_radians()
    }

    /// The used beams' end points in the robot frame: `beams` of the scan, evenly spaced,
    /// skipping those with no reading (nothing in range, or closer than the minimum).
    fn select_beams(&mut self, scan: &Scan) {
        self.beams.clear();
        let count = scan.ranges_m.len();
        let beams = if self.confident() { self.config.confident_beams } else { self.config.beams };
        let wanted = beams.min(count).max(1);
        self.asked_beams = wanted;
        for k in 0..wanted {
            let i = k * count / wanted;
            let range = scan.ranges_m[i];
            if range.is_finite() {
                let angle = scan.beam_angle_rad(i);
                self.beams.push((range * angle.cos(), range * angle.sin()));
            }
        }
    }

    /// The share of new particles augmented MCL asks for: max(0, 1 − w_fast/w_slow), none while
    /// that is no more than `WOBBLE` — all of them at the first update of a global start.
    fn injection(&self, field: &LikelihoodField) -> f64 {
        if field.free_cells().is_empty() {
            0.0
        } else if self.reset_pending {
            1.0
        } else if self.weak_scan {
            0.0
        } else {
            let asked = if self.w_slow > 0.0 { (1.0 - self.w_fast / self.w_slow).max(0.0) } else { 0.0 };
            let asked = if asked <= WOBBLE { 0.0 } else { asked };
            if self.searching > 0 { asked.max(SEARCH_INJECTION) } else { asked }
        }
    }

    /// Whether the filter has asked for more than `LOST_INJECTION` new particles, or skipped
    /// more than `MISFIT_SHARE` of the beams, at the last `LOST_AFTER` updates in a row (the
    /// occupant in front of the lidar dims one or two).
    fn asks_much(&self) -> bool {
        self.asking >= LOST_AFTER || self.misfits >= LOST_AFTER
    }

    /// Draws the next generation: its size by KLD-sampling (between min and max particles), each
    /// slot with the probability max(0, 1 − w_fast/w_slow) a new particle — from the last scan
    /// (`draw_from_scan`) while lost, else a random one — and otherwise drawn by the
    /// low-variance sampler. Returns how many were new.
    pub fn resample(&mut self, field: &LikelihoodField, broad: &LikelihoodField) -> usize {
        let max = self.config.max_particles;
        // The low-variance draw of `max` candidates, taken in a random order so that any prefix
        // of them is a fair sample.
        let mut drawn = Vec::with_capacity(max);
        let step = 1.0 / max as f64;
        let mut target = self.rng.random::<f64>() * step;
        let mut cumulative = 0.0f64;
        for particle in &self.particles {
            cumulative += f64::from(particle.weight);
            while drawn.len() < max && target < cumulative {
                drawn.push(particle.pose);
                target += step;
            }
        }
        // Rounding may leave the last slots: they go to the last particle.
        let last = self.particles.last().map_or(Pose::default(), |p| p.pose);
        drawn.resize(max, last);
        let inject = self.injection(field);
        // Lost or searching, new particles come from the scan; otherwise (the likelihood's own
        // wobble) from anywhere, as in the book's augmented MCL: a particle put where the scan
        // also fits could take over from the right one in a home of rooms alike.
        let wanted = (inject * max as f64).ceil() as usize;
        let mut fresh = if inject <= 0.0 {
            Vec::new()
        } else if self.reset_pending || self.searching > 0 || self.asks_much() {
            self.draw_from_scan(broad, wanted)
        } else {
            (0..wanted).map(|_| random_pose(field, &mut self.rng)).collect()
        };
        let floor = if self.confident() {
            self.config.confident_particles.min(self.config.min_particles)
        } else {
            self.config.min_particles
        };
        let mut bins = KldBins::default();
        let bound = KldBound::new(self.config.kld_err, self.config.kld_z);
        let mut next = Vec::with_capacity(max);
        let mut injected = 0;
        for k in 0..max {
            // A Fisher–Yates shuffle drawn only as far as it is taken.
            let j = self.rng.random_range(k..max);
            drawn.swap(k, j);
            let pose = drawn[k];
            let pose = match fresh.pop() {
                Some(new) if self.rng.random::<f64>() < inject => {
                    injected += 1;
                    new
                }
                Some(unused) => {
                    fresh.push(unused);
                    pose
                }
                None => pose,
            };
            bins.add(pose);
            next.push(pose);
            let enough = bound.particles(bins.count());
            if next.len() >= floor && next.len() >= enough {
                break;
            }
        }
        let weight = 1.0 / next.len() as f32;
        self.particles = next.into_iter().map(|pose| Particle { pose, weight }).collect();
        // A search lasts until the filter has converged over `SEARCH_UPDATES` updates in a row,
        // still drawing some particles from the scans meanwhile: the first place that fits may
        // be one of two alike, and only driving on tells them apart.
        if self.reset_pending || self.asks_much() {
            self.reset_pending = false;
            self.searching = SEARCH_UPDATES;
        } else if self.searching > 0 {
            self.searching = if self.weighed.converged() { self.searching - 1 } else { SEARCH_UPDATES };
        }
        injected
    }

    /// `count` new particles drawn from the last scan (sensor resetting, Lenser & Veloso 2000;
    /// the dual proposal of Mixture-MCL, Thrun et al. 2001): uniform random free poses, 25 for
    /// each particle wanted and one for every four free cells of the map, whichever is more (at
    /// least 5,000, at most 400,000: on the 1,100 m² floor of utexas_gdc_3ne, 100,000 found a
    /// kidnapped robot in 4 trials of 10, 112,000 in 7), weighed on the scan's beams with
    /// the `broad` field (a candidate decimetres from the truth must still stand out), and
    /// `count` of them drawn by weight — new particles where the scan fits, not anywhere.
    fn draw_from_scan(&mut self, broad: &LikelihoodField, count: usize) -> Vec<Pose> {
        let tries = (count * 25).max(broad.free_cells().len() / 4).clamp(5_000, 400_000);
        let candidates: Vec<Pose> = (0..tries).map(|_| random_pose(broad, &mut self.rng)).collect();
        let frames: Vec<[f32; 4]> = candidates
            .iter()
            .map(|p| {
                let (s, c) = p.yaw_rad.sin_cos();
                [p.x, p.y, c, s]
            })
            .collect();
        let mut log_weights = Vec::new();
        // Every usable beam: those skipped were skipped for fitting the cloud's place badly.
        let beams: Vec<(f32, f32)> = self.beams.iter().chain(&self.skipped).copied().collect();
        weigh(&beams, &frames, broad, &mut log_weights);
        let best = log_weights.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let weights: Vec<f64> = log_weights.iter().map(|&lw| f64::from(lw - best).exp()).collect();
        let total: f64 = weights.iter().sum();
        let step = total / count as f64;
        let mut target = self.rng.random::<f64>() * step;
        let (mut cumulative, mut drawn) = (0.0, Vec::with_capacity(count));
        for (pose, w) in candidates.iter().zip(&weights) {
            cumulative += w;
            while drawn.len() < count && target < cumulative {
                drawn.push(*pose);
                target += step;
            }
        }
        drawn.shuffle(&mut self.rng);
        drawn
    }

    /// The estimate of the particles as last weighed, before resampling.
    pub fn weighed(&self) -> Estimate {
        self.weighed
    }

    /// The weighted mean of the particles and their covariance about it while they are one
    /// hypothesis (the mean's spread is converged); else the weighted mean of the particles within
    /// `CLUSTER_M` and `CLUSTER_DEG` of the heaviest place, and the covariance of all of them
    /// about it. As AMCL reports its heaviest cluster: a search spreads particles over places
    /// alike, and the mean of two places 20 m apart is neither (the spread about the one chosen
    /// still says the filter is unsure).
    pub fn estimate(&self) -> Estimate {
        let whole = spread_about(&self.particles, weighted_mean(self.particles.iter()));
        if whole.converged() {
            return whole;
        }
        let mut bins: HashMap<(i32, i32, i32), f64> = HashMap::new();
        let sector = std::f32::consts::TAU / HEADING_SECTORS as f32;
        let bin = |p: &Pose| {
            let k = ((p.yaw_rad + std::f32::consts::PI) / sector).floor() as i32;
            ((p.x / CLUSTER_M).floor() as i32, (p.y / CLUSTER_M).floor() as i32, k.rem_euclid(HEADING_SECTORS))
        };
        for p in &self.particles {
            *bins.entry(bin(&p.pose)).or_default() += f64::from(p.weight);
        }
        // The heaviest bin; ties go to the smallest key, so the result never depends on the
        // map's iteration order.
        let heaviest = bins.into_iter().max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0))).map(|(key, _)| key);
        let mut centre = weighted_mean(self.particles.iter().filter(|p| Some(bin(&p.pose)) == heaviest));
        // Twice about the bin's mean: a hypothesis cut by a bin's edge is gathered whole.
        for _ in 0..2 {
            let near = |p: &&Particle| {
                (p.pose.position() - centre.position()).length() <= CLUSTER_M
                    && wrap_angle(p.pose.yaw_rad - centre.yaw_rad).abs() <= CLUSTER_DEG.to_radians()
            };
            centre = weighted_mean(self.particles.iter().filter(near));
        }
        spread_about(&self.particles, centre)
    }
}

/// `centre`, and the weighted covariance of `particles` about it.
fn spread_about(particles: &[Particle], centre: Pose) -> Estimate {
    let (x, y) = (f64::from(centre.x), f64::from(centre.y));
    let mut cov = [[0.0f64; 3]; 3];
    for p in particles {
        let w = f64::from(p.weight);
        let d =
            [f64::from(p.pose.x) - x, f64::from(p.pose.y) - y, f64::from(wrap_angle(p.pose.yaw_rad - centre.yaw_rad))];
        for (r, row) in cov.iter_mut().enumerate() {
            for (k, cell) in row.iter_mut().enumerate() {
                *cell += w * d[r] * d[k];
            }
        }
    }
    Estimate { pose: centre, covariance: cov.map(|row| row.map(|v| v as f32)) }
}

/// The weighted mean pose of `particles` (the heading's circular mean); the origin if none.
fn weighted_mean<'a>(particles: impl Iterator<Item = &'a Particle>) -> Pose {
    let (mut x, mut y, mut s, mut c, mut total) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for p in particles {
        let w = f64::from(p.weight);
        x += w * f64::from(p.pose.x);
        y += w * f64::from(p.pose.y);
        s += w * f64::from(p.pose.yaw_rad.sin());
        c += w * f64::from(p.pose.yaw_rad.cos());
        total += w;
    }
    if total <= 0.0 {
        return Pose::default();
    }
    Pose::new((x / total) as f32, (y / total) as f32, s.atan2(c) as f32)
}

/// Adds to `log_weights` (resized to one per frame, zeroed) the log-likelihood of `beams` (end
/// points in the robot frame) from each of `frames` (x, y, cos θ, sin θ), beam by beam: the
/// particles of a converged filter put one beam's end points within centimetres of each other,
/// so the table's cells they read stay cached.
fn weigh(beams: &[(f32, f32)], frames: &[[f32; 4]], field: &LikelihoodField, log_weights: &mut Vec<f32>) {
    log_weights.clear();
    log_weights.resize(frames.len(), 0.0);
    for &(bx, by) in beams {
        for (lw, &[x0, y0, c, s]) in log_weights.iter_mut().zip(frames) {
            *lw += field.at(x0 + c * bx - s * by, y0 + s * bx + c * by);
        }
    }
}

/// The estimate's hypothesis: the particles within this distance \[m\] …
const CLUSTER_M: f32 = 1.0;
/// … and this heading \[°\] of the heaviest place (the filter's bins, coarser: `HEADING_SECTORS`).
const CLUSTER_DEG: f32 = 45.0;
/// Heading sectors of the bins the heaviest place is found in.
const HEADING_SECTORS: i32 = 8;

/// The most particles the share that explains a beam is counted on (see `skip_beams`): its
/// error is then at most ±5 % for two in three scans.
const SKIP_SAMPLE: usize = 100;

/// … and on this many once the filter is confident.
const CONFIDENT_SKIP_SAMPLE: usize = 20;

/// A filter whose last weighed estimate is tighter than this in x and y \[m\] …
const CONFIDENT_M: f32 = 0.05;
/// … and in heading \[°\] weighs the next scan on `confident_beams` and keeps at least
/// `confident_particles`.
const CONFIDENT_DEG: f32 = 2.0;

/// A scan with fewer usable beams than this share of those asked for weighs the particles but
/// neither moves the likelihood's averages nor draws new particles (a quarter: 15 of Nav2's 60).
const WEAK_SCAN_SHARE: f32 = 0.25;

/// A share of new particles asked for at most this is the likelihood's own wobble, not a sign of
/// being lost: no new particle is drawn for it.
const WOBBLE: f64 = 0.1;

/// Above this share of new particles asked for, the filter takes itself to be lost.
const LOST_INJECTION: f64 = 0.2;

/// Above this share of the usable beams skipped, the scan does not fit the filter's place (the
/// occupant hides a sixth of them, a wrong place half).
const MISFIT_SHARE: f32 = 0.4;

/// Updates in a row asking for many new particles before the filter takes itself to be lost.
const LOST_AFTER: u32 = 3;

/// Updates a search lasts once the filter has converged.
const SEARCH_UPDATES: u32 = 10;

/// The least share of new particles drawn from the scans while searching.
const SEARCH_INJECTION: f64 = 0.1;

/// `n` equally weighted particles drawn around `pose` with σ `sd_m` in x and y and `sd_rad` in
/// heading.
fn draw_around(n: usize, pose: Pose, sd_m: f32, sd_rad: f32, rng: &mut ChaCha8Rng) -> Vec<Particle> {
    (0..n)
        .map(|_| {
            let mut normal = || rng.sample::<f32, _>(StandardNormal);
            let p = Pose::new(
                pose.x + sd_m * normal(),
                pose.y + sd_m * normal(),
                wrap_angle(pose.yaw_rad + sd_rad * normal()),
            );
            Particle { pose: p, weight: 1.0 / n as f32 }
        })
        .collect()
}

/// A pose on a random free cell (anywhere within it), facing anywhere; there must be one.
fn random_pose(field: &LikelihoodField, rng: &mut ChaCha8Rng) -> Pose {
    let free = field.free_cells();
    let half = field.cell_m() / 2.0;
    let centre = free[rng.random_range(0..free.len())];
    Pose::new(
        centre.x + rng.random_range(-half..half),
        centre.y + rng.random_range(-half..half),
        rng.random_range(-std::f32::consts::PI..std::f32::consts::PI),
    )
}

#[cfg(test)]
mod tests;
