//! The occupant: a person who comes and goes on a schedule, walks about the home with the
//! robot's planner, and changes the objects as their hidden habit says — plus a share of
//! irregular changes that have nothing to do with the cues.
//!
//! The occupant is event driven: [`Occupant::next_event_secs`] says when something next happens
//! (arriving, reaching the end of a walk, a comfort check, the urge to move elsewhere, leaving)
//! and [`Occupant::handle`] does it. Between events they walk along a [`Walk`] at a steady pace,
//! so their position is known at any time without stepping physics while the robot is docked.
//!
//! At each comfort check (on arriving, then every `check_every_min` ± 50 %) they compare the home
//! with their habit ([`Habit::verdict`]), walk to every object that is not as they want it, and
//! change it. Irregular changes are held to the configured share by a quota: each regular change
//! earns `share / (1 − share)` of an irregular one, and once half of one is earned a whole one is
//! spent at a later check (a coin toss each check, so their timing is random). So the count of
//! irregular changes is the expected count rounded, give or take one, and the share stays near
//! the rate even on a short run, where a coin per change would scatter it widely.

mod walk;

use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;

use rand::Rng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

pub use walk::{PersonPlanner, Walk};

use super::habit::{Cues, Habit, HomeState};
use super::objects::{Actor, Objects};
use super::schedule::ScheduleConfig;
use crate::checks::{FieldProblem, non_negative, positive, within};
use crate::vocab::{DoorState, ObjectKind, ObjectState, Point};

/// Where the occupant was, sampled along their walks and at their stops.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Sim times \[s\].
    pub times_secs: Vec<f64>,
    /// Positions at those times \[m\].
    pub positions: Vec<Vector>,
}

/// A place where the occupant spends time (the sofa, the desk, the kitchen).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    /// Its name.
    pub name: String,
    /// x \[m\].
    pub x: f32,
    /// y \[m\].
    pub y: f32,
}

/// The occupant section of a scenario (`[household.occupant]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OccupantConfig {
    /// The habit file (TOML), relative to the scenario.
    pub habit: PathBuf,
    /// Share of the occupant's changes that are irregular, unrelated to the cues (0 ≤ share <
    /// 0.9).
    #[serde(default = "default_irregular_share")]
    pub irregular_share: f64,
    /// Mean interval between comfort checks while home \[min\].
    #[serde(default = "default_check_every")]
    pub check_every_min: f64,
    /// Mean interval between moves to another place while home \[min\].
    #[serde(default = "default_wander_every")]
    pub wander_every_min: f64,
    /// Walking speed \[m/s\].
    #[serde(default = "default_walk_speed")]
    pub walk_speed_mps: f32,
    /// The body's radius, as the lidar sees the legs and the planner keeps it off walls \[m\].
    #[serde(default = "default_radius")]
    pub radius_m: f32,
    /// Time spent at an object to change it \[s\].
    #[serde(default = "default_act_secs")]
    pub act_secs: f64,
    /// Where they come in and go out.
    pub entrance: Point,
    /// Where they spend their time at home.
    pub places: Vec<Place>,
    /// When they are home.
    #[serde(default)]
    pub schedule: ScheduleConfig,
}

impl OccupantConfig {
    /// Checks the occupant's numbers, naming the field within `occupant` (where they can stand
    /// is for the scenario to check, against its map).
    pub fn validate(&self) -> Result<(), FieldProblem> {
        within("irregular_share", self.irregular_share, 0.0, 0.9)?;
        positive("check_every_min", self.check_every_min)?;
        positive("wander_every_min", self.wander_every_min)?;
        positive("walk_speed_mps", f64::from(self.walk_speed_mps))?;
        positive("radius_m", f64::from(self.radius_m))?;
        non_negative("act_secs", self.act_secs)?;
        if self.places.is_empty() {
            return Err(FieldProblem::new("places", "must list at least one place"));
        }
        Ok(())
    }
}

/// Where a person stands to reach an object at `object` whose face looks along `facing_rad`:
/// a hand's breadth in front of it, their body clear of the wall.
pub fn stand_point(object: Vector, facing_rad: f32, radius_m: f32) -> Vector {
    object + Vector::new(facing_rad.cos(), facing_rad.sin()) * (radius_m + 0.15)
}

fn default_irregular_share() -> f64 {
    0.1
}
fn default_check_every() -> f64 {
    15.0
}
fn default_wander_every() -> f64 {
    45.0
}
fn default_walk_speed() -> f32 {
    1.0
}
fn default_radius() -> f32 {
    0.2
}
fn default_act_secs() -> f64 {
    3.0
}

/// One change the occupant made, with the home state just before it (ground truth for scoring).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OccupantAction {
    /// Sim time \[s\].
    pub time_secs: f64,
    /// The object.
    pub object: String,
    /// Its new state.
    pub new: ObjectState,
    /// Whether the habit asked for it (false: an irregular change).
    pub regular: bool,
    /// The home just before.
    pub before: HomeState,
}

/// Counts over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct OccupantStats {
    /// Times they came home.
    pub arrivals: u32,
    /// Comfort checks made.
    pub checks: u32,
    /// Walks started.
    pub walks: u32,
    /// Walks that found no path (the errand was dropped).
    pub failed_walks: u32,
    /// Distance walked \[m\].
    pub walked_m: f64,
    /// Time spent waiting for the robot to get out of the way \[s\].
    pub waited_secs: f64,
    /// Walks re-planned around the robot after waiting for it.
    pub reroutes: u32,
}

#[derive(Debug, Clone, PartialEq)]
enum Errand {
    Change { object: String, state: ObjectState, regular: bool },
    Rest,
    Leave,
}

/// The occupant.
pub struct Occupant {
    config: OccupantConfig,
    habit: Habit,
    planner: PersonPlanner,
    /// Where to stand to reach each changeable object.
    stands: BTreeMap<String, Vector>,
    /// When they are home \[s\], in order; `stay` indexes the current or next one.
    stays: Vec<(f64, f64)>,
    stay: usize,
    present: bool,
    position: Vector,
    walk: Option<(Walk, Errand)>,
    errands: VecDeque<(Vector, Errand)>,
    next_check_secs: f64,
    next_wander_secs: f64,
    irregular_quota: f64,
    /// How long they have been waiting for the robot without a break \[s\].
    waiting_secs: f64,
    /// The clearance the current walk was re-planned with, if it was.
    rerouted_clearance_m: Option<f32>,
    rng: ChaCha8Rng,
    actions: Vec<OccupantAction>,
    /// Positions to record: times \[s\] and points, sampled while walking.
    track: Track,
    next_sample_secs: f64,
    /// Arrivals (true) and departures (false) to record.
    presence: Vec<(f64, bool)>,
    /// Paths of walks started (and re-planned), with their start times, to record.
    paths: Vec<(f64, Vec<Vector>)>,
    stats: OccupantStats,
}

/// Interval between recorded positions while walking \[s\].
const TRACK_EVERY_SECS: f64 = 0.5;

/// How long the occupant waits for the robot before looking for a way around it \[s\].
const REROUTE_AFTER_SECS: f64 = 2.0;

impl Occupant {
    /// An occupant with `habit`, home during `stays`, who stands at `stands` to reach objects.
    pub fn new(
        config: OccupantConfig,
        habit: Habit,
        planner: PersonPlanner,
        stands: BTreeMap<String, Vector>,
        stays: Vec<(f64, f64)>,
        rng: ChaCha8Rng,
    ) -> Self {
        let position = config.entrance.vector();
        Self {
            config,
            habit,
            planner,
            stands,
            stays,
            stay: 0,
            present: false,
            position,
            walk: None,
            errands: VecDeque::new(),
            next_check_secs: f64::INFINITY,
            next_wander_secs: f64::INFINITY,
            irregular_quota: 0.0,
            waiting_secs: 0.0,
            rerouted_clearance_m: None,
            rng,
            actions: Vec::new(),
            track: Track::default(),
            next_sample_secs: 0.0,
            presence: Vec::new(),
            paths: Vec::new(),
            stats: OccupantStats::default(),
        }
    }

    /// The habit (ground truth).
    pub fn habit(&self) -> &Habit {
        &self.habit
    }

    /// Their body's radius \[m\].
    pub fn radius_m(&self) -> f32 {
        self.config.radius_m
    }

    /// Whether they are home.
    pub fn is_present(&self) -> bool {
        self.present
    }

    /// Where they are at `time_secs` (no later than the next event), if home.
    pub fn position(&self, time_secs: f64) -> Option<Vector> {
        self.present.then(|| self.walk.as_ref().map_or(self.position, |(walk, _)| walk.position(time_secs)))
    }

    /// Every change they made so far.
    pub fn actions(&self) -> &[OccupantAction] {
        &self.actions
    }

    /// Counts so far.
    pub fn stats(&self) -> OccupantStats {
        self.stats
    }

    /// When the next event happens \[s\] (infinite: never again).
    pub fn next_event_secs(&self) -> f64 {
        if !self.present {
            return self.stays.get(self.stay).map_or(f64::INFINITY, |s| s.0);
        }
        if let Some((walk, _)) = &self.walk {
            return walk.end_secs();
        }
        let leave = self.stays.get(self.stay).map_or(f64::INFINITY, |s| s.1);
        self.next_check_secs.min(self.next_wander_secs).min(leave)
    }

    /// Handles the event due at `time_secs` with the home as it is then.
    pub fn handle(&mut self, time_secs: f64, cues: &Cues, objects: &mut Objects) {
        self.sample_track(time_secs);
        if !self.present {
            self.present = true;
            self.position = self.config.entrance.vector();
            self.presence.push((time_secs, true));
            self.stats.arrivals += 1;
            self.next_check_secs = time_secs; // they look around as they come in
            self.next_wander_secs = time_secs + self.draw_interval(self.config.wander_every_min);
            return;
        }
        if let Some((walk, errand)) = self.walk.take() {
            self.position = walk.position(time_secs);
            self.record_position(time_secs);
            self.stats.walked_m += f64::from(walk.length_m());
            self.finish(errand, time_secs, cues, objects);
            return;
        }
        let leave = self.stays.get(self.stay).map_or(f64::INFINITY, |s| s.1);
        if time_secs >= leave {
            self.errands.clear();
            self.errands.push_back((self.config.entrance.vector(), Errand::Leave));
        } else if time_secs >= self.next_check_secs {
            self.check(cues, objects);
            self.next_check_secs = time_secs + self.draw_interval(self.config.check_every_min);
        } else {
            let place = self.random_place();
            self.errands.push_back((place, Errand::Rest));
            self.next_wander_secs = time_secs + self.draw_interval(self.config.wander_every_min);
        }
        self.start_next_errand(time_secs);
    }

    /// Pauses a walk for `dt_secs` if its next stretch would bring them within `clearance_m` of
    /// `obstacle` (the robot): people wait for a robot rather than walk into it. After waiting
    /// 2 s (`REROUTE_AFTER_SECS`) they look for a way around it, as the robot may be waiting for
    /// them too.
    pub fn give_way(&mut self, time_secs: f64, dt_secs: f64, obstacle: Vector, clearance_m: f32) {
        let Some((walk, _)) = &mut self.walk else { return };
        // A path already planned around the robot may pass it closer than they would wait at.
        let clearance_m = self.rerouted_clearance_m.unwrap_or(clearance_m);
        let (now, next) = (walk.position(time_secs), walk.position(time_secs + dt_secs));
        let (d_now, d_next) = ((now - obstacle).length(), (next - obstacle).length());
        if !(d_next < clearance_m && d_next < d_now) {
            self.waiting_secs = 0.0;
            return;
        }
        walk.pause(dt_secs);
        self.stats.waited_secs += dt_secs;
        self.waiting_secs += dt_secs;
        if self.waiting_secs >= REROUTE_AFTER_SECS {
            self.waiting_secs = 0.0;
            let target = walk.points()[walk.points().len() - 1];
            // Keep off the obstacle by a little less than they are from it now, so the start is
            // outside the region the new path must avoid.
            let keep_off_m = clearance_m.min(d_now) - 0.05;
            if let Ok(points) = self.planner.path_avoiding(now, target, obstacle, keep_off_m) {
                self.paths.push((time_secs, points.clone()));
                walk.reroute(points, time_secs);
                self.stats.reroutes += 1;
                self.rerouted_clearance_m = Some(keep_off_m);
            }
        }
    }

    /// Records positions along the current walk up to `time_secs`.
    pub fn sample_track(&mut self, time_secs: f64) {
        let Some((walk, _)) = &self.walk else { return };
        while self.next_sample_secs <= time_secs {
            let t = self.next_sample_secs;
            self.track.times_secs.push(t);
            self.track.positions.push(walk.position(t));
            self.next_sample_secs += TRACK_EVERY_SECS;
        }
    }

    /// Takes the positions recorded since the last call: times \[s\] and points.
    pub fn take_track(&mut self) -> Track {
        std::mem::take(&mut self.track)
    }

    /// Takes the arrivals (true) and departures (false) since the last call.
    pub fn take_presence(&mut self) -> Vec<(f64, bool)> {
        std::mem::take(&mut self.presence)
    }

    /// Takes the walks' paths since the last call, with their start times \[s\].
    pub fn take_paths(&mut self) -> Vec<(f64, Vec<Vector>)> {
        std::mem::take(&mut self.paths)
    }

    fn record_position(&mut self, time_secs: f64) {
        self.track.times_secs.push(time_secs);
        self.track.positions.push(self.position);
    }

    /// A walk ended at the errand's place: do what it was for.
    fn finish(&mut self, errand: Errand, time_secs: f64, cues: &Cues, objects: &mut Objects) {
        let mut resume_secs = time_secs;
        match errand {
            Errand::Change { object, state, regular } => {
                let before = HomeState { cues: *cues, objects: objects.snapshot() };
                let changes = objects.events().len();
                // The stand is within reach by construction; a refusal would be a bug upstream,
                // and the occupant simply gives up on it.
                if objects.change(&object, state, Actor::Occupant, self.position, time_secs).is_ok()
                    && objects.events().len() > changes
                {
                    if regular {
                        let share = self.config.irregular_share;
                        self.irregular_quota += share / (1.0 - share);
                    }
                    self.actions.push(OccupantAction { time_secs, object, new: state, regular, before });
                }
                resume_secs += self.config.act_secs;
            }
            Errand::Rest => {}
            Errand::Leave => {
                self.present = false;
                self.presence.push((time_secs, false));
                self.errands.clear();
                self.stay += 1;
                return;
            }
        }
        self.start_next_errand(resume_secs);
    }

    /// A comfort check: errands for every object not as the habit wants it, perhaps one
    /// irregular change, then back to a place to sit.
    fn check(&mut self, cues: &Cues, objects: &Objects) {
        self.stats.checks += 1;
        let verdict = self.habit.verdict(&HomeState { cues: *cues, objects: objects.snapshot() });
        for (object, state) in &verdict.changes {
            if let Some(&stand) = self.stands.get(object) {
                self.errands
                    .push_back((stand, Errand::Change { object: object.clone(), state: *state, regular: true }));
            }
        }
        if self.irregular_quota >= 0.5 && self.rng.random_bool(0.5) {
            let candidates: Vec<(&String, ObjectState)> = objects
                .states()
                .filter(|(name, _)| self.stands.contains_key(*name) && !verdict.changes.iter().any(|(o, _)| o == *name))
                .collect();
            if let Some(&(name, current)) = candidates.choose(&mut self.rng) {
                let others: Vec<ObjectState> = alternatives(current).into_iter().filter(|s| *s != current).collect();
                if let Some(&state) = others.choose(&mut self.rng) {
                    let stand = self.stands[name];
                    self.errands.push_back((stand, Errand::Change { object: name.clone(), state, regular: false }));
                    self.irregular_quota -= 1.0;
                }
            }
        }
        if !self.errands.is_empty() {
            let place = self.random_place();
            self.errands.push_back((place, Errand::Rest));
        }
    }

    /// Starts walking to the next errand that has a path, at `start_secs`.
    fn start_next_errand(&mut self, start_secs: f64) {
        while let Some((target, errand)) = self.errands.pop_front() {
            match self.planner.path(self.position, target) {
                Ok(points) => {
                    self.stats.walks += 1;
                    self.record_position(start_secs);
                    self.next_sample_secs = start_secs + TRACK_EVERY_SECS;
                    self.paths.push((start_secs, points.clone()));
                    self.walk = Some((Walk::new(points, self.config.walk_speed_mps, start_secs), errand));
                    self.rerouted_clearance_m = None;
                    return;
                }
                Err(_) => {
                    self.stats.failed_walks += 1;
                    if errand == Errand::Leave {
                        // Whatever the way out, they do leave on time.
                        self.present = false;
                        self.presence.push((start_secs, false));
                        self.errands.clear();
                        self.stay += 1;
                    }
                }
            }
        }
    }

    fn random_place(&mut self) -> Vector {
        self.config.places.choose(&mut self.rng).map_or(self.position, |p| Vector::new(p.x, p.y))
    }

    /// A uniform draw in mean ± 50 % \[s\].
    fn draw_interval(&mut self, mean_min: f64) -> f64 {
        mean_min * 60.0 * self.rng.random_range(0.5..1.5)
    }
}

/// Every state an object of the kind of `state` can take (a thermometer: none to choose).
fn alternatives(state: ObjectState) -> Vec<ObjectState> {
    match state.kind() {
        ObjectKind::Door => DoorState::ALL.map(ObjectState::Door).to_vec(),
        ObjectKind::AcSwitch => vec![ObjectState::Switch { on: false }, ObjectState::Switch { on: true }],
        ObjectKind::Thermometer => Vec::new(),
    }
}
