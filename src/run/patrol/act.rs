//! The robot serving the occupant: after a patrol's looks it asks the learned habit what the
//! occupant would change in the home as it perceives it, and for each change drives to the
//! object, sets it by contact (a door's leaf really moves) and goes back to its viewing pose to
//! confirm the new state with the camera. It leaves alone an object the occupant is at.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::{LearnPlan, Outcome, PatrolRun, Waypoint};
use crate::Error;
use crate::geometry::Pose;
use crate::habits::Learner;
use crate::habits::state::Belief;
use crate::habits::{HabitModel, Learned};
use crate::household::ObjectState;
use crate::perception::{object_state_text, state_text};
use crate::run::summary::HabitSummary;

/// How far from an object the robot stands to set it \[m\] (within `household.reach_m`, clear of
/// the wall it is on).
const ACTUATE_FROM_M: f32 = 0.45;

/// An occupant seen this close to an object is using it \[m\]: the robot leaves it alone.
const IN_USE_WITHIN_M: f32 = 1.0;

/// What the robot did by itself over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ActionSummary {
    /// Patrols on which the habit was asked.
    pub patrols_judged: usize,
    /// Changes the habit asked for.
    pub decided: usize,
    /// Of those, left alone because the occupant was at the object.
    pub left_to_occupant: usize,
    /// Of those, not made because the robot could not get there.
    pub unreachable: usize,
    /// Changes made.
    pub made: usize,
    /// Changes the camera confirmed afterwards.
    pub confirmed: usize,
}

/// The learned habit the robot acts on, and its belief of the home between patrols.
pub(super) struct Servant {
    pub model: Learned,
    pub belief: Belief,
    pub summary: ActionSummary,
}

impl Servant {
    /// A robot that acts on `model`, believing nothing yet.
    pub fn new(model: Learned) -> Self {
        Self { model, belief: Belief::default(), summary: ActionSummary::default() }
    }
}

impl PatrolRun<'_> {
    /// Learns the habit by `plan` from the patrols so far and records it (and saves it, if
    /// `first`); if the plan acts, the robot serves on it from now on.
    pub(super) fn learn(&mut self, plan: &LearnPlan, first: bool) -> Result<HabitSummary, Error> {
        let names = self.scenario.object_names();
        let mut learner = Learner::new(&names);
        learner.observe(&self.eyes.records);
        let result = learner.learn(plan.method, &plan.config);
        match &result {
            Ok(report) => {
                if let Some(path) = plan.save_to.as_ref().filter(|_| first) {
                    let json = serde_json::to_string_pretty(report).unwrap_or_default();
                    crate::run::write_text(path, &json)?;
                }
                if let Some(recorder) = &self.recorder {
                    recorder.set_time(self.now_secs);
                    recorder.log_learned(report)?;
                }
                if plan.act_after_days.is_some() {
                    let mut belief = Belief::default();
                    for (row, record) in self.eyes.records.iter().enumerate() {
                        belief.update(report.model.dims(), &names, row, record);
                    }
                    let (method, patrols) = (plan.method.name(), self.eyes.records.len());
                    let text = if first { "acting on it from now on" } else { "acting on the new one" };
                    self.event(false, &format!("robot: learned the habit ({method}) from {patrols} patrols; {text}"))?;
                    // What it has done so far stays counted.
                    let summary = self.servant.take().map(|s| s.summary).unwrap_or_default();
                    self.servant = Some(Servant { belief, summary, model: report.model.clone() });
                }
            }
            Err(e) => self.event(true, &format!("habit learning: {e}"))?,
        }
        Ok(HabitSummary::of(&result))
    }

    /// Adds the patrol just closed to the belief the robot acts on.
    pub(super) fn believe_last_patrol(&mut self) {
        let names = self.scenario.object_names();
        if let (Some(servant), Some(record)) = (self.servant.as_mut(), self.eyes.records.last()) {
            let row = self.eyes.records.len() - 1;
            servant.belief.update(servant.model.dims(), &names, row, record);
        }
    }

    /// Acts on the habit after the looks of the patrol that started at `patrol_start`. Returns
    /// false if the run was interrupted.
    pub(super) fn serve(&mut self, patrol_start: f64, interrupt: &AtomicBool) -> Result<bool, Error> {
        let Some(mut servant) = self.servant.take() else { return Ok(true) };
        let names = self.scenario.object_names();
        let record = self.eyes.record(patrol_start, &self.scenario.file.objects, self.household.as_ref());
        let mut belief = servant.belief.clone();
        belief.update(servant.model.dims(), &names, 0, &record);
        // What it has never seen (a room it could not get into) it takes to be as usual.
        let values = belief.values_or(&servant.model.abstraction().scale.median);
        let mut go_on = true;
        servant.summary.patrols_judged += 1;
        let dims = servant.model.dims();
        for (d, level) in servant.model.best_action(&values) {
            servant.summary.decided += 1;
            let Some(index) = names.iter().position(|n| *n == dims[d].name) else { continue };
            let Some(target) = dims[d].kind.object_state(level) else { continue };
            match self.make_change(index, target, interrupt)? {
                Change::Interrupted => {
                    go_on = false;
                    break;
                }
                Change::InUse => servant.summary.left_to_occupant += 1,
                Change::Unreachable => servant.summary.unreachable += 1,
                Change::Made { confirmed } => {
                    servant.summary.made += 1;
                    servant.summary.confirmed += usize::from(confirmed);
                }
            }
        }
        self.servant = Some(servant);
        Ok(go_on)
    }

    /// Sets object `index` to `target`: drive there, set it, look again from the viewing pose.
    fn make_change(&mut self, index: usize, target: ObjectState, interrupt: &AtomicBool) -> Result<Change, Error> {
        let spec = &self.scenario.file.objects[index];
        let (name, object, view) = (spec.name.clone(), spec.pose.pose().position(), spec.view.pose());
        let wanted = object_state_text(target);
        if let Some(person) = self.eyes.sighting()
            && (person - object).length() <= IN_USE_WITHIN_M
        {
            self.event(false, &format!("robot: leaves {name} as it is, the occupant is at it"))?;
            return Ok(Change::InUse);
        }
        self.event(false, &format!("robot: to set {name} {wanted}"))?;
        let toward_view = (view.position() - object).normalize_or_zero();
        let stand = object + toward_view * ACTUATE_FROM_M;
        let yaw = (-toward_view.y).atan2(-toward_view.x);
        let at_object =
            Waypoint { name: format!("{name} (to set)"), pose: Pose::new(stand.x, stand.y, yaw), dwell: false };
        match self.go_to(&at_object, interrupt)? {
            Outcome::Arrived => {}
            Outcome::Failed(failure) => {
                self.event(true, &format!("robot: cannot reach {name}: {failure}"))?;
                return Ok(Change::Unreachable);
            }
            Outcome::Interrupted => return Ok(Change::Interrupted),
        }
        let robot = self.world.robot_pose().position();
        let Some(household) = self.household.as_mut() else { return Ok(Change::Unreachable) };
        if let Err(refused) = household.robot_change(&name, target, robot, self.now_secs, &mut self.world) {
            self.event(true, &format!("robot: could not set {name}: {refused}"))?;
            return Ok(Change::Unreachable);
        }
        self.event(false, &format!("robot: set {name} {wanted}"))?;
        self.eyes.robot_changed(&name, wanted.clone());
        self.log_household()?;
        let back = Waypoint { name: format!("{name} (to confirm)"), pose: view, dwell: true };
        match self.go_to(&back, interrupt)? {
            Outcome::Arrived => {}
            Outcome::Failed(failure) => {
                self.event(true, &format!("robot: cannot look at {name} again: {failure}"))?;
                return Ok(Change::Made { confirmed: false });
            }
            Outcome::Interrupted => return Ok(Change::Interrupted),
        }
        self.dwell(self.scenario.file.patrol.dwell_secs, interrupt)?;
        let percept = self.look(index, false)?;
        let confirmed = object_state_text(target) == state_text(&percept);
        let text = if confirmed {
            format!("robot: confirmed {name} is {wanted}")
        } else {
            format!("robot: {name} reads {} after setting it {wanted}", state_text(&percept))
        };
        self.event(!confirmed, &text)?;
        Ok(Change::Made { confirmed })
    }
}

/// How one change went.
enum Change {
    InUse,
    Unreachable,
    Made { confirmed: bool },
    Interrupted,
}
