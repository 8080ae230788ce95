//! The patrol's robot learning and serving: it learns the habit when the plan says, and after
//! each patrol's looks acts on it through [`crate::act`], with this run's world as its body.

use std::sync::atomic::AtomicBool;

use rapier2d::math::Vector;

use super::{LearnPlan, PatrolRun};
use crate::Error;
use crate::act::{Body, Servant, Target, Trip, carry_out};
use crate::eval::HabitSummary;
use crate::habits::Learner;
use crate::household::ChangeError;
use crate::nav::Waypoint;
use crate::obslog::Percept;
use crate::vocab::ObjectState;

/// Which learning of a run this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Learning {
    /// The first: its habit is saved (if the plan says where) and acting starts on it.
    First,
    /// A later one, from every patrol so far.
    Again,
}

impl PatrolRun<'_> {
    /// Learns the habit by `plan` from the patrols so far and records it (and saves it, the
    /// first time); if the plan acts, the robot serves on it from now on.
    pub(super) fn learn(&mut self, plan: &LearnPlan, learning: Learning) -> Result<HabitSummary, Error> {
        let names = self.scenario.object_names();
        let mut learner = Learner::new(&names);
        learner.observe(&self.eyes.records);
        let result = learner.learn(plan.method, &plan.config);
        match &result {
            Ok(report) => {
                if let Some(path) = plan.save_to.as_ref().filter(|_| learning == Learning::First) {
                    crate::write_json(path, report)?;
                }
                if let Some(recorder) = &self.recording.recorder {
                    recorder.set_time(self.now_secs);
                    recorder.log_learned(report)?;
                }
                if plan.act_after_days.is_some() {
                    let (method, patrols) = (plan.method.name(), self.eyes.records.len());
                    let text = match learning {
                        Learning::First => "acting on it from now on",
                        Learning::Again => "acting on the new one",
                    };
                    self.note(&format!("robot: learned the habit ({method}) from {patrols} patrols; {text}"))?;
                    // What it has done so far stays counted.
                    let summary = self.robot.servant.take().map(|s| s.summary()).unwrap_or_default();
                    self.robot.servant =
                        Some(Servant::after(report.model.clone(), &names, &self.eyes.records, summary));
                }
            }
            Err(e) => self.warn(&format!("habit learning: {e}"))?,
        }
        Ok(HabitSummary::of(&result))
    }

    /// Adds the patrol just closed to the belief the robot acts on.
    pub(super) fn believe_last_patrol(&mut self) {
        let names = self.scenario.object_names();
        if let (Some(servant), Some(record)) = (self.robot.servant.as_mut(), self.eyes.records.last()) {
            servant.believe(&names, self.eyes.records.len() - 1, record);
        }
    }

    /// Acts on the habit after the looks of the patrol that started at `patrol_start`. Returns
    /// false if the run was interrupted.
    pub(super) fn serve(&mut self, patrol_start: f64, interrupt: &AtomicBool) -> Result<bool, Error> {
        let Some(mut servant) = self.robot.servant.take() else { return Ok(true) };
        let names = self.scenario.object_names();
        let record = self.eyes.record(patrol_start, &self.scenario.file.objects, self.truth.household.as_ref());
        let mut go_on = true;
        let mut body = Serving { run: self, interrupt };
        for decision in servant.decide(&names, &record) {
            let spec = &body.run.scenario.file.objects[decision.object];
            let target = Target {
                index: decision.object,
                name: &spec.name,
                position: spec.pose.pose().position(),
                view: spec.view.pose(),
            };
            let change = carry_out(&mut body, &target, decision.state)?;
            servant.count(change);
            if change == crate::act::Change::Interrupted {
                go_on = false;
                break;
            }
        }
        self.robot.servant = Some(servant);
        Ok(go_on)
    }
}

/// The run as the serving robot's body, for one patrol's changes.
struct Serving<'r, 'a> {
    run: &'r mut PatrolRun<'a>,
    interrupt: &'r AtomicBool,
}

impl Body for Serving<'_, '_> {
    fn sighting(&self) -> Option<Vector> {
        self.run.eyes.sighting()
    }

    fn note(&mut self, text: &str) -> Result<(), Error> {
        self.run.note(text)
    }

    fn warn(&mut self, text: &str) -> Result<(), Error> {
        self.run.warn(text)
    }

    fn drive(&mut self, waypoint: &Waypoint) -> Result<Trip, Error> {
        self.run.go_to(waypoint, self.interrupt)
    }

    fn set(&mut self, name: &str, state: ObjectState) -> Result<Result<(), ChangeError>, Error> {
        let run = &mut *self.run;
        let robot = run.truth.world.robot_pose().position();
        let Some(household) = run.truth.household.as_mut() else {
            return Ok(Err(ChangeError::Unknown(name.to_string())));
        };
        Ok(household.robot_change(name, state, robot, run.now_secs, &mut run.truth.world))
    }

    fn remember_change(&mut self, name: &str, state: &str) -> Result<(), Error> {
        self.run.eyes.robot_changed(name, state.to_string());
        self.run.log_household()
    }

    fn look_again(&mut self, index: usize) -> Result<Percept, Error> {
        self.run.dwell(self.run.scenario.file.patrol.dwell_secs, self.interrupt)?;
        self.run.look(index, super::LookFor::Confirmation)
    }
}
