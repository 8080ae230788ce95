//! Checks a parsed scenario against its map, once, naming the field of anything wrong.

use std::collections::BTreeSet;
use std::path::Path;

use rapier2d::math::Vector;

use crate::checks::FieldProblem;
use crate::household::{OccupantConfig, stand_point};
use crate::map::INSCRIBED;

use super::{ObjectKind, PoseSpec, Scenario, ScenarioError, ScenarioFile};

pub(super) fn validate(scenario: &Scenario) -> Result<(), ScenarioError> {
    validate_numbers(scenario)?;
    validate_places(scenario)?;
    if let Some(household) = &scenario.file.household
        && let Some(occupant) = &household.occupant
    {
        validate_occupant(scenario, household.reach_m, occupant)?;
    }
    Ok(())
}

/// Every number in the file is finite: TOML reads `nan` and `inf`, which no field means.
pub(super) fn finite_numbers(raw: &toml::Table, file: &Path) -> Result<(), ScenarioError> {
    fn first(value: &toml::Value, path: String) -> Option<(String, f64)> {
        match value {
            toml::Value::Float(x) if !x.is_finite() => Some((path, *x)),
            toml::Value::Array(items) => {
                items.iter().enumerate().find_map(|(i, item)| first(item, format!("{path}[{i}]")))
            }
            toml::Value::Table(table) => table.iter().find_map(|(key, item)| {
                first(item, if path.is_empty() { key.clone() } else { format!("{path}.{key}") })
            }),
            _ => None,
        }
    }
    match first(&toml::Value::Table(raw.clone()), String::new()) {
        Some((field, x)) => Err(ScenarioError::Field {
            file: file.to_path_buf(),
            field,
            problem: format!("{x} is not a finite number"),
        }),
        None => Ok(()),
    }
}

/// Object and door names: not empty, none twice, none "dock".
pub(super) fn object_names(file: &ScenarioFile, path: &Path) -> Result<(), ScenarioError> {
    let bad = |i: usize, problem: String| ScenarioError::Field {
        file: path.to_path_buf(),
        field: format!("objects[{i}].name"),
        problem,
    };
    let mut names = BTreeSet::new();
    for (i, object) in file.objects.iter().enumerate() {
        if object.name.trim().is_empty() {
            return Err(bad(i, "must not be empty".into()));
        }
        if !names.insert(object.name.as_str()) {
            return Err(bad(i, format!("\"{}\" is used twice", object.name)));
        }
        if object.name == "dock" {
            return Err(bad(i, "\"dock\" is reserved for the dock".into()));
        }
    }
    for (i, door) in file.doors.iter().enumerate() {
        if door.name.trim().is_empty() || door.name == "dock" || !names.insert(door.name.as_str()) {
            return Err(ScenarioError::Field {
                file: path.to_path_buf(),
                field: format!("doors[{i}].name"),
                problem: format!("\"{}\" is empty, \"dock\", or the name of another object or door", door.name),
            });
        }
    }
    Ok(())
}

/// An error about `field` of the scenario.
fn field_error(scenario: &Scenario, field: &str, problem: String) -> ScenarioError {
    ScenarioError::Field { file: scenario.source.clone(), field: field.to_string(), problem }
}

/// The step, each stage's own section (checked by the stage), and the recording's cadence.
fn validate_numbers(scenario: &Scenario) -> Result<(), ScenarioError> {
    let file = &scenario.file;
    let bad = |field: &str, problem: String| field_error(scenario, field, problem);
    if !(file.dt_secs > 0.0 && file.dt_secs <= 0.2) {
        return Err(bad("dt_secs", format!("must be in (0, 0.2] s, got {}", file.dt_secs)));
    }
    // Each stage checks its own section.
    let section = |result: Result<(), FieldProblem>, name: &str| {
        result.map_err(|p| p.within(name)).map_err(|p| bad(&p.field, p.problem))
    };
    section(file.lidar.validate(), "lidar")?;
    section(file.robot.odometry.validate(), "robot.odometry")?;
    section(file.localisation.validate(), "localisation")?;
    section(file.patrol.validate(), "patrol")?;
    section(file.nav.validate(), "nav")?;
    if let Some(household) = &file.household {
        section(household.climate.validate(), "household.climate")?;
    }
    if !(file.log.pose_every_secs > 0.0 && file.log.lidar_every_secs > 0.0 && file.log.particles_every_secs > 0.0) {
        return Err(bad("log", "pose_every_secs, lidar_every_secs and particles_every_secs must be > 0".into()));
    }
    Ok(())
}

/// Where the robot starts, docks and looks, and the objects, doors and obstacles: on the map,
/// free for the robot where it must stand, names unique.
fn validate_places(scenario: &Scenario) -> Result<(), ScenarioError> {
    let file = &scenario.file;
    let bad = |field: &str, problem: String| field_error(scenario, field, problem);
    let spec = file.robot.model.spec();
    let grid = &scenario.map.grid;
    let (lo, hi) = grid.bounds_m();
    if (hi - lo).min_element() < 2.0 * spec.radius_m {
        return Err(bad(
            "map",
            format!(
                "{} spans {:.3} × {:.3} m, smaller than the robot ({} m across)",
                scenario.map.source.display(),
                hi.x - lo.x,
                hi.y - lo.y,
                2.0 * spec.radius_m
            ),
        ));
    }
    let check_leaf = |field: &str, door: &crate::sim::DoorGeometry| -> Result<(), ScenarioError> {
        // A door is at most 3 m wide and cut through at most 0.6 m of wall: a typo would
        // otherwise clear every wall near the leaf.
        let sizes_ok = door.length_m > 0.0
            && door.length_m <= 3.0
            && door.thickness_m > 0.0
            && door.thickness_m <= 0.2
            && (0.0..=0.6).contains(&door.wall_depth_m);
        if !sizes_ok {
            return Err(bad(
                field,
                format!(
                    "length_m must be in (0, 3], thickness_m in (0, 0.2] and wall_depth_m in [0, 0.6] m, got {}, {} and {}",
                    door.length_m, door.thickness_m, door.wall_depth_m
                ),
            ));
        }
        if grid.cell_at(door.hinge()).is_none() {
            return Err(bad(&format!("{field}.hinge_m"), format!("{:?} is off the map", door.hinge_m)));
        }
        Ok(())
    };
    for (i, object) in file.objects.iter().enumerate() {
        if let Some(door) = &object.door {
            if object.kind != super::ObjectKind::Door {
                return Err(bad(
                    &format!("objects[{i}].door"),
                    format!("is only for kind door, not {:?}", object.kind),
                ));
            }
            check_leaf(&format!("objects[{i}].door"), door)?;
        }
    }
    for (i, door) in file.doors.iter().enumerate() {
        check_leaf(&format!("doors[{i}].leaf"), &door.leaf)?;
    }
    let costmap = scenario.map.costmap(file.nav.inscribed_radius_m(&spec), &file.nav.inflation);
    let check_robot_pose = |field: &str, pose: &PoseSpec| -> Result<(), ScenarioError> {
        let Some(cell) = grid.cell_at(pose.pose().position()) else {
            let (lo, hi) = grid.bounds_m();
            return Err(bad(
                field,
                format!(
                    "({}, {}) is off the map, which spans x {}..{} and y {}..{}",
                    pose.x, pose.y, lo.x, hi.x, lo.y, hi.y
                ),
            ));
        };
        let cost = costmap.at_index(grid.index(cell));
        if cost >= INSCRIBED {
            let what = match cost {
                255 => "in unknown space",
                254 => "inside a wall",
                _ => "too close to a wall for the robot",
            };
            return Err(bad(field, format!("({}, {}) lies {what} (cell cost {cost})", pose.x, pose.y)));
        }
        Ok(())
    };
    // No leaf, as it starts, may stand where the robot must: the costmap knows the doorway it
    // was cut from as free.
    let clear_of_leaves = |field: &str, pose: &PoseSpec| -> Result<(), ScenarioError> {
        for (name, leaf) in file.door_leaves() {
            let gap = leaf.distance_m(pose.pose().position(), leaf.state) - leaf.thickness_m / 2.0;
            if gap < spec.radius_m + 0.02 {
                return Err(bad(
                    field,
                    format!(
                        "({}, {}) is {gap:.2} m from the leaf of door {name}, closer than the robot's radius",
                        pose.x, pose.y
                    ),
                ));
            }
        }
        Ok(())
    };
    check_robot_pose("robot.start", &file.robot.start)?;
    clear_of_leaves("robot.start", &file.robot.start)?;
    clear_of_leaves("dock", &file.dock)?;
    for (i, object) in file.objects.iter().enumerate() {
        clear_of_leaves(&format!("objects[{i}].view"), &object.view)?;
    }
    // Every other place the robot must stand is reachable from the start, as the planner moves.
    let start = file.robot.start.pose().position();
    let reach = grid.cell_at(start).map(|cell| costmap.reachable_from(cell)).unwrap_or_default();
    let check_robot_place = |field: &str, pose: &PoseSpec| -> Result<(), ScenarioError> {
        check_robot_pose(field, pose)?;
        let reachable = grid.cell_at(pose.pose().position()).is_some_and(|c| reach[grid.index(c)]);
        if reachable {
            Ok(())
        } else {
            Err(bad(
                field,
                format!(
                    "({}, {}) is free but cannot be reached from robot.start ({}, {}): no way between them is wide enough for the robot",
                    pose.x, pose.y, start.x, start.y
                ),
            ))
        }
    };
    check_robot_place("dock", &file.dock)?;

    for (i, object) in file.objects.iter().enumerate() {
        if grid.cell_at(object.pose.pose().position()).is_none() {
            return Err(bad(
                &format!("objects[{i}].pose"),
                format!("({}, {}) is off the map", object.pose.x, object.pose.y),
            ));
        }
        check_robot_place(&format!("objects[{i}].view"), &object.view)?;
    }
    for (i, obstacle) in file.obstacles.iter().enumerate() {
        if !obstacle.size_m.iter().all(|&s| s > 0.0) {
            return Err(bad(&format!("obstacles[{i}].size_m"), format!("must be > 0, got {:?}", obstacle.size_m)));
        }
    }
    Ok(())
}

/// The occupant's numbers make sense, and every place they go is somewhere a person can stand.
fn validate_occupant(scenario: &Scenario, reach_m: f32, occupant: &OccupantConfig) -> Result<(), ScenarioError> {
    let bad = |field: &str, problem: String| field_error(scenario, &format!("household.occupant.{field}"), problem);
    occupant.validate().map_err(|p| bad(&p.field, p.problem))?;
    let planner = scenario.person_planner(occupant);
    let check = |field: String, point: Vector| {
        if planner.can_stand(point) {
            Ok(())
        } else {
            Err(bad(
                &field,
                format!(
                    "({:.2}, {:.2}) is not where a person of radius {} m can stand",
                    point.x, point.y, occupant.radius_m
                ),
            ))
        }
    };
    check("entrance".into(), occupant.entrance.vector())?;
    for (i, place) in occupant.places.iter().enumerate() {
        check(format!("places[{i}] ({})", place.name), Vector::new(place.x, place.y))?;
    }
    let stand_m = occupant.radius_m + 0.15;
    if stand_m > reach_m {
        return Err(bad(
            "radius_m",
            format!("{} m + 0.15 m to the object is beyond household.reach_m {reach_m}", occupant.radius_m),
        ));
    }
    for (i, object) in scenario.file.objects.iter().enumerate() {
        if object.kind != ObjectKind::Thermometer {
            let pose = object.pose.pose();
            check(
                format!("(stand for objects[{i}] {})", object.name),
                stand_point(pose.position(), pose.yaw_rad, occupant.radius_m),
            )?;
        }
    }
    Ok(())
}
