//! The household advanced through time as one: the occupant's events in order, the objects they
//! change (doors turned in the physics world too), and the indoor climate between events with
//! the inputs those changes set.

use std::collections::BTreeMap;

use rapier2d::math::Vector;

use super::habit::{Cues, HomeState};
use super::home::{Home, HomeInputs};
use super::objects::{Actor, ChangeError, Objects};
use super::occupant::Occupant;
use crate::sim::World;
use crate::vocab::ObjectState;

/// The simulated household (ground truth): weather and climate, objects, and the occupant.
pub struct Household {
    home: Home,
    objects: Objects,
    occupant: Option<Occupant>,
    /// Doors that are bodies in the world: object name → the world's door index.
    door_bodies: BTreeMap<String, usize>,
    /// The occupant's comfort, sampled (ground truth, for scoring).
    comfort: Comfort,
}

/// How often the occupant's comfort is sampled \[s\].
pub const COMFORT_EVERY_SECS: f64 = 300.0;

/// The occupant's comfort: at every [`COMFORT_EVERY_SECS`] while they are home, whether their
/// habit finds the home agreeable — counted per simulated day.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Comfort {
    /// Per day from the start: (samples with the occupant home, of them agreeable).
    pub by_day: Vec<(usize, usize)>,
    next_secs: f64,
}

impl Comfort {
    /// The share of samples agreeable on days `from_day..to_day` (none: no sample).
    pub fn share(&self, from_day: usize, to_day: usize) -> Option<f64> {
        agreeable_share(&self.by_day, from_day, to_day)
    }
}

/// The agreeable share of per-day (home, agreeable) sample counts over days `from_day..to_day`.
pub fn agreeable_share(by_day: &[(usize, usize)], from_day: usize, to_day: usize) -> Option<f64> {
    let days = &by_day[from_day.min(by_day.len())..to_day.min(by_day.len())];
    let (home, agreeable) = days.iter().fold((0, 0), |(h, a), (dh, da)| (h + dh, a + da));
    (home > 0).then(|| agreeable as f64 / home as f64)
}

impl Household {
    /// A household; `door_bodies` maps door objects to their bodies in the world.
    pub fn new(home: Home, objects: Objects, occupant: Option<Occupant>, door_bodies: BTreeMap<String, usize>) -> Self {
        Self { home, objects, occupant, door_bodies, comfort: Comfort::default() }
    }

    /// Weather and indoor climate.
    pub fn home(&self) -> &Home {
        &self.home
    }

    /// The objects and their change log.
    pub fn objects(&self) -> &Objects {
        &self.objects
    }

    /// The occupant, if the home has one.
    pub fn occupant(&self) -> Option<&Occupant> {
        self.occupant.as_ref()
    }

    /// The occupant, to take their recorded track.
    pub fn occupant_mut(&mut self) -> Option<&mut Occupant> {
        self.occupant.as_mut()
    }

    /// What the occupant would feel now: the weather, the indoor temperature, the hour, and
    /// whether they are home.
    pub fn cues(&self, sim_secs: f64) -> Cues {
        cues_at(&self.home, self.occupant.as_ref().is_some_and(Occupant::is_present), sim_secs)
    }

    /// Where the occupant is at `sim_secs`, if home.
    pub fn occupant_position(&self, sim_secs: f64) -> Option<Vector> {
        self.occupant.as_ref().and_then(|o| o.position(sim_secs))
    }

    /// Lets the occupant wait if the robot at `robot` is in their way over the next `dt_secs`.
    pub fn give_way(&mut self, sim_secs: f64, dt_secs: f64, robot: Vector, clearance_m: f32) {
        if let Some(occupant) = &mut self.occupant {
            occupant.give_way(sim_secs, dt_secs, robot, clearance_m);
        }
    }

    /// Advances the occupant to `sim_secs`: each of their events at its own time, with the
    /// climate brought up to it first; door changes are applied to `world`, and so are arrivals
    /// and departures. The climate itself is only brought up to `sim_secs` by
    /// [`Self::update_climate`] (its inputs change only at events, so nothing is lost by waiting).
    pub fn advance_to(&mut self, sim_secs: f64, world: &mut World) {
        let Self { home, objects, occupant, door_bodies, comfort } = self;
        if let Some(occupant) = occupant {
            loop {
                let event_secs = occupant.next_event_secs();
                if event_secs > sim_secs {
                    break;
                }
                sample_comfort(comfort, home, objects, occupant, event_secs);
                advance_climate(home, objects, occupant.is_present(), event_secs);
                let cues = cues_at(home, occupant.is_present(), event_secs);
                let (was_present, changes) = (occupant.is_present(), objects.events().len());
                occupant.handle(event_secs, &cues, objects);
                for event in &objects.events()[changes..] {
                    if let (Some(&index), ObjectState::Door(state)) = (door_bodies.get(&event.object), event.new) {
                        world.set_door(index, state);
                    }
                }
                if occupant.is_present() != was_present {
                    world.place_occupant(occupant.position(event_secs));
                }
            }
            sample_comfort(comfort, home, objects, occupant, sim_secs);
            occupant.sample_track(sim_secs);
        }
    }

    /// The occupant's comfort so far.
    pub fn comfort(&self) -> &Comfort {
        &self.comfort
    }

    /// The robot, standing at `robot`, sets `object` to `state` at `sim_secs`: by contact, so
    /// only within reach; a door's leaf moves in `world`. The climate is brought up to
    /// `sim_secs` first, under the settings that held until then. The occupant must have been
    /// advanced to `sim_secs` already.
    pub fn robot_change(
        &mut self,
        object: &str,
        state: ObjectState,
        robot: Vector,
        sim_secs: f64,
        world: &mut World,
    ) -> Result<(), ChangeError> {
        self.advance_to(sim_secs, world);
        self.update_climate(sim_secs);
        self.objects.change(object, state, Actor::Robot, robot, sim_secs)?;
        if let (Some(&index), ObjectState::Door(door)) = (self.door_bodies.get(object), state) {
            world.set_door(index, door);
        }
        Ok(())
    }

    /// Brings the indoor climate and the thermometers up to `sim_secs` (no earlier than the last
    /// occupant event).
    pub fn update_climate(&mut self, sim_secs: f64) {
        let present = self.occupant.as_ref().is_some_and(Occupant::is_present);
        advance_climate(&mut self.home, &mut self.objects, present, sim_secs);
    }
}

/// The cues of the home at `sim_secs`, the occupant `present` or not.
fn cues_at(home: &Home, present: bool, sim_secs: f64) -> Cues {
    let hour = crate::vocab::hour_of_day(home.local_time(sim_secs));
    Cues {
        outdoor: home.outdoor(sim_secs),
        indoor_c: home.indoor().temperature_c,
        hour: Some(hour),
        home: Some(present),
    }
}

/// Samples the occupant's comfort at every due time up to `until_secs` (the occupant's presence
/// and the objects hold until then; the climate is brought to each sample's time).
fn sample_comfort(comfort: &mut Comfort, home: &mut Home, objects: &mut Objects, occupant: &Occupant, until_secs: f64) {
    while comfort.next_secs <= until_secs {
        let t = comfort.next_secs;
        comfort.next_secs += COMFORT_EVERY_SECS;
        if !occupant.is_present() {
            continue;
        }
        advance_climate(home, objects, true, t);
        let cues = cues_at(home, true, t);
        let agreeable = occupant.habit().verdict(&HomeState { cues, objects: objects.snapshot() }).agreeable();
        let day = (t / 86_400.0) as usize;
        if comfort.by_day.len() <= day {
            comfort.by_day.resize(day + 1, (0, 0));
        }
        comfort.by_day[day].0 += 1;
        comfort.by_day[day].1 += usize::from(agreeable);
    }
}

/// Brings the climate to `sim_secs` with the objects' current states, and the thermometers with
/// it.
fn advance_climate(home: &mut Home, objects: &mut Objects, occupant_home: bool, sim_secs: f64) {
    let inputs =
        HomeInputs { door_openness: f64::from(objects.max_door_openness()), ac_on: objects.any_ac_on(), occupant_home };
    home.advance_to(sim_secs, inputs);
    objects.set_thermometer_readings(home.indoor().temperature_c);
}
