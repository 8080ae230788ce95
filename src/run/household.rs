//! Builds the simulated household of a scenario and puts the occupant's body in the world.

use std::collections::BTreeMap;

use crate::household::{Home, Household, Objects, Occupant, stand_point};
use crate::scenario::Scenario;
use crate::seed::{Stream, rng_for};
use crate::sim::World;
use crate::vocab::{ObjectKind, ObjectState};

/// The scenario's household for a run of `duration_secs`, if it has one. `door_bodies` maps door
/// objects to their bodies already in `world`; the occupant's body is added to it.
pub fn build_household(
    scenario: &Scenario,
    world: &mut World,
    door_bodies: BTreeMap<String, usize>,
    duration_secs: f64,
) -> Option<Household> {
    let file = &scenario.file;
    let ((trace, offset_secs), config) = scenario.weather.as_ref().zip(file.household.as_ref())?;
    let home = Home::new(trace.clone(), *offset_secs, config.initial_indoor_c, config.climate);
    let occupant = config.occupant.as_ref().zip(scenario.habit.as_ref()).map(|(occupant, habit)| {
        let mut rng = rng_for(file.seed, Stream::Occupant);
        let stays = occupant.schedule.home_intervals(home.local_time(0.0), duration_secs, &mut rng);
        let stands = file
            .objects
            .iter()
            .filter(|o| o.kind != ObjectKind::Thermometer)
            .map(|o| {
                let pose = o.pose.pose();
                (o.name.clone(), stand_point(pose.position(), pose.yaw_rad, occupant.radius_m))
            })
            .collect();
        world.add_occupant(occupant.radius_m);
        Occupant::new(occupant.clone(), habit.clone(), scenario.person_planner(occupant), stands, stays, rng)
    });
    Some(Household::new(home, household_objects(scenario), occupant, door_bodies))
}

/// The scenario's objects in their initial states: doors as their geometry says (closed without
/// one), switches off, thermometers showing 0 until the first climate update.
fn household_objects(scenario: &Scenario) -> Objects {
    let reach_m = scenario.file.household.as_ref().map_or(0.6, |h| h.reach_m);
    let mut objects = Objects::new(reach_m);
    for object in &scenario.file.objects {
        let state = match (object.kind, object.door) {
            (ObjectKind::Door, Some(door)) => ObjectState::Door(door.state),
            (kind, _) => ObjectState::initial(kind),
        };
        objects.add(&object.name, object.pose.pose().position(), state);
    }
    objects
}
