//! `habitbot localisation-trial`: kidnapped-robot and global-localisation trials.
//!
//! A kidnapped-robot trial drives the patrol's route for a while, then puts the robot's true
//! pose on a random free pose without telling the filter, and drives on. A global trial puts
//! the robot on a random free pose at the start and gives the filter no pose at all (particles
//! over all free space). Either way the trial is *recovered* at the first moment from which the
//! estimate stays within 0.45 m and 15° of the truth for 10 s (Fox, Burgard, Dellaert & Thrun,
//! "Monte Carlo Localization", AAAI 1999); the recovery time is from the kidnapping (or the
//! start) to that moment. A trial ends when it has recovered, or 60 s after the kidnapping
//! (plus the 10 s that would confirm a late recovery).

use std::sync::atomic::{AtomicBool, Ordering};

use rand::Rng;
use serde::Serialize;

use super::PatrolOptions;
use super::body::PatrolRun;
use crate::Error;
use crate::act::Trip;
use crate::eval::{ErrorSample, LOST_ABOVE_M};
use crate::geometry::Pose;
use crate::localisation::free_cells;
use crate::scenario::Scenario;
use crate::seed::{Stream, rng_for};
use crate::sim::Twist;

/// Within this heading error a trial counts as recovered \[°\].
const RECOVERED_WITHIN_DEG: f32 = 15.0;
/// For this long the estimate must stay within the bounds \[s\].
const HOLD_SECS: f64 = 10.0;
/// A trial gives up this long after the kidnapping \[s\].
const GIVE_UP_SECS: f64 = 60.0;

/// How to run the trials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialOptions {
    /// How many.
    pub trials: usize,
    /// The first trial's seed (trial k uses seed + k); none: the scenario's.
    pub seed: Option<u64>,
    /// Global localisation from no pose instead of a kidnapping.
    pub global: bool,
}

/// One trial's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialResult {
    /// Its seed.
    pub seed: u64,
    /// When the robot was put elsewhere (0 for a global trial) \[s\].
    pub kidnapped_at_secs: f64,
    /// Where it was put: x, y \[m\], heading \[°\].
    pub put_at: [f32; 3],
    /// From the kidnapping to the start of the 10 s within bounds, if it recovered \[s\].
    pub recovery_secs: Option<f64>,
    /// The position error when the trial ended \[m\].
    pub final_error_m: f32,
    /// Whether the filter's covariance said converged when the trial ended.
    pub final_converged: bool,
}

/// The JSON `localisation-trial` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialSummary {
    /// Trials run.
    pub trials: usize,
    /// Of them, recovered within 60 s.
    pub recovered: usize,
    /// Of them, recovered within 30 s.
    pub recovered_within_30s: usize,
    /// The median recovery time of the recovered trials \[s\].
    pub median_recovery_secs: Option<f64>,
    /// Trials that ended with the filter's covariance saying converged while the error was over
    /// 0.45 m (converged on the wrong place).
    pub false_converged: usize,
    /// Every trial.
    pub runs: Vec<TrialResult>,
}

/// Runs the trials on `scenario`.
pub fn run_localisation_trials(
    scenario: &Scenario,
    options: &TrialOptions,
    interrupt: &AtomicBool,
) -> Result<TrialSummary, Error> {
    let first = options.seed.unwrap_or(scenario.file.seed);
    if first.checked_add(options.trials as u64).is_none() {
        return Err(Error::Option {
            option: "seed",
            problem: format!("{first} + {} trials passes the largest seed, {}", options.trials, u64::MAX),
        });
    }
    let mut runs = Vec::with_capacity(options.trials);
    for k in 0..options.trials {
        if interrupt.load(Ordering::Relaxed) {
            break;
        }
        let mut trial = scenario.clone().with_seed(first + k as u64);
        trial.file.localisation.global = options.global;
        runs.push(one_trial(&trial, options.global, interrupt)?);
    }
    let mut times: Vec<f64> = runs.iter().filter_map(|r| r.recovery_secs).collect();
    times.sort_by(f64::total_cmp);
    let median = (!times.is_empty()).then(|| {
        let n = times.len();
        if n % 2 == 1 { times[n / 2] } else { (times[n / 2 - 1] + times[n / 2]) / 2.0 }
    });
    Ok(TrialSummary {
        trials: runs.len(),
        recovered: times.len(),
        recovered_within_30s: times.iter().filter(|t| **t <= 30.0).count(),
        median_recovery_secs: median,
        false_converged: runs.iter().filter(|r| r.final_converged && r.final_error_m > LOST_ABOVE_M).count(),
        runs,
    })
}

fn one_trial(scenario: &Scenario, global: bool, interrupt: &AtomicBool) -> Result<TrialResult, Error> {
    let options = PatrolOptions { days: 1.0, ..PatrolOptions::default() };
    let mut run = PatrolRun::open(scenario, &options, 86_400.0)?;
    let mut rng = rng_for(scenario.file.seed, Stream::Kidnap);
    // Where the world may put the robot: free cells with 0.2 m to spare around its body, so it
    // lands clear of walls, and out of every door leaf's swing (a doorway cut into a wall is
    // free on the map; the leaf is not).
    let spec = *run.truth.world.spec();
    let mut cells = free_cells(&scenario.map, spec.radius_m + 0.2);
    cells.retain(|&c| {
        scenario
            .file
            .door_leaves()
            .all(|(_, leaf)| (c - leaf.hinge()).length() > leaf.length_m + leaf.thickness_m + spec.radius_m)
    });
    if cells.is_empty() {
        return Err(crate::ScenarioError::Field {
            file: scenario.source.clone(),
            field: "map".into(),
            problem: "has no free cell with room for the robot to be put on".into(),
        }
        .into());
    }
    let centre = cells[rng.random_range(0..cells.len())];
    let put = Pose::new(centre.x, centre.y, rng.random_range(-std::f32::consts::PI..std::f32::consts::PI));
    let drive_first_secs = if global { 0.0 } else { rng.random_range(10.0..40.0) };
    let route = super::route(scenario);
    let mut leg = 0;
    let mut kidnapped_at = None;
    run.update_household()?;
    if global {
        run.truth.world.teleport_robot(put);
        kidnapped_at = Some(run.now_secs);
    }
    loop {
        if interrupt.load(Ordering::Relaxed) {
            break;
        }
        let at = kidnapped_at.unwrap_or(f64::INFINITY);
        if run.now_secs >= at + GIVE_UP_SECS + HOLD_SECS
            || recovery(run.truth.localisation_score.samples(), at).is_some()
        {
            break;
        }
        let before = run.now_secs;
        let waypoint = &route[leg % route.len()];
        leg += 1;
        let until = if kidnapped_at.is_none() { drive_first_secs } else { at + GIVE_UP_SECS + HOLD_SECS };
        match run.go_until(waypoint, until, interrupt)? {
            Some(Trip::Interrupted) => break,
            // Lost robots plan from where they believe they are, and may not find a way; a robot
            // already at its only waypoint goes nowhere: turning on the spot lets time pass and
            // still gives the filter new scans.
            Some(Trip::Failed(_)) if run.now_secs - before < 1.0 => run.turn_in_place(2.0, interrupt)?,
            _ if run.now_secs - before < 1e-9 => run.turn_in_place(2.0, interrupt)?,
            _ => {}
        }
        if kidnapped_at.is_none() && run.now_secs >= drive_first_secs {
            run.truth.world.teleport_robot(put);
            kidnapped_at = Some(run.now_secs);
        }
    }
    let at = kidnapped_at.unwrap_or(run.now_secs);
    let samples = run.truth.localisation_score.samples();
    let recovery_secs = recovery(samples, at);
    // The trial ends when its recovery is confirmed (the leg being driven may go on longer), or
    // when it gives up.
    let end = recovery_secs.map_or(f64::INFINITY, |r| at + r + HOLD_SECS);
    let last = samples.iter().take_while(|s| s.time_secs <= end + 1e-9).last().copied();
    Ok(TrialResult {
        seed: scenario.file.seed,
        kidnapped_at_secs: at,
        put_at: [put.x, put.y, put.yaw_rad.to_degrees()],
        recovery_secs,
        final_error_m: last.map_or(0.0, |s| s.error_m),
        final_converged: last.is_some_and(|s| s.converged),
    })
}

/// The time from `since` to the first sample from which the estimate stays within bounds for
/// `HOLD_SECS` (and the samples reach that far), if there is one within `GIVE_UP_SECS`.
fn recovery(samples: &[ErrorSample], since: f64) -> Option<f64> {
    let within =
        |s: &ErrorSample| s.error_m <= LOST_ABOVE_M && s.heading_error_rad <= RECOVERED_WITHIN_DEG.to_radians();
    let after: Vec<&ErrorSample> = samples.iter().filter(|s| s.time_secs >= since).collect();
    let mut start: Option<f64> = None;
    for s in after {
        if !within(s) {
            start = None;
            continue;
        }
        let from = *start.get_or_insert(s.time_secs);
        if from - since > GIVE_UP_SECS {
            return None;
        }
        if s.time_secs - from >= HOLD_SECS {
            return Some(from - since);
        }
    }
    None
}

impl PatrolRun<'_> {
    /// Turns on the spot for `secs`, sensing.
    fn turn_in_place(&mut self, secs: f64, interrupt: &AtomicBool) -> Result<(), Error> {
        let until = self.now_secs + secs;
        while self.now_secs < until && !interrupt.load(Ordering::Relaxed) {
            self.sense()?;
            self.step(Twist::new(0.0, 0.8));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time_secs: f64, error_m: f32) -> ErrorSample {
        ErrorSample { time_secs, error_m, heading_error_rad: 0.0, converged: true }
    }

    #[test]
    fn recovery_is_the_start_of_ten_seconds_within_bounds() {
        // Kidnapped at 100 s; wrong until 112 s, right from 112.2 s on except one sample at 115 s,
        // right again from 115.2 s: the 10 s window starts at 115.2 s, 15.2 s after.
        let mut samples: Vec<ErrorSample> = (0..500).map(|k| sample(100.0 + k as f64 * 0.2, 0.1)).collect();
        for s in &mut samples {
            if s.time_secs < 112.1 || (s.time_secs - 115.0).abs() < 0.05 {
                s.error_m = 2.0;
            }
        }
        let recovered = recovery(&samples, 100.0).unwrap();
        assert!((recovered - 15.2).abs() < 1e-6, "{recovered}");
        // Samples that stop before 10 s have passed do not count.
        assert_eq!(recovery(&samples[..100], 100.0), None);
        // A heading 20° off is not recovered.
        let turned: Vec<ErrorSample> =
            samples.iter().map(|s| ErrorSample { heading_error_rad: 20f32.to_radians(), ..*s }).collect();
        assert_eq!(recovery(&turned, 100.0), None);
    }
}
