//! A first scenario for any map (`habitbot scenario new`): where to dock, where the objects
//! hang and where the robot looks at them from, and where the occupant spends their time.
//!
//! Every place is chosen in the largest region the robot's centre can move within (the
//! costmap's, as the planner moves) and kept clear of anything not known free, so unknown space
//! in a SLAM map counts as a wall. An object hangs on a straight stretch of wall that faces the
//! region; the robot views it straight on, from a distance inside the range its classifier was
//! developed on, with nothing but free cells between. The first object's wall is drawn by the
//! seed; each next one is the candidate farthest from everything placed so far, so the objects
//! spread over the home. The caller writes the result out and validates it as any run would.

use rand::Rng;
use rand::seq::SliceRandom;
use rapier2d::math::Vector;

use crate::geometry::Pose;
use crate::household::{PersonPlanner, stand_point};
use crate::map::{Cell, DistanceField, Map, OCCUPIED, OccupancyGrid, UNKNOWN, edge_distance_m};
use crate::nav::NavConfig;
use crate::perception::trained_view;
use crate::seed::{Stream, rng_for};
use crate::sim::RobotModel;
use crate::vocab::ObjectKind;

mod walls;

use walls::{RAGGED_M, Wall};

/// Clearance of a viewing pose beyond what the planner keeps \[m\]: room for the navigator's
/// arrival tolerance, the estimate's error and the turn on the spot to face the object.
const VIEW_MARGIN_M: f32 = 0.25;
/// Every place lies in the largest region where the robot's centre keeps this much more than
/// the planner needs \[m\], so that a way there exists wider than the controller's
/// corner-cutting (between a table's legs it touched them).
const ROUTE_MARGIN_M: f32 = 0.1;
/// A viewing distance stays this far inside the classifier's trained range \[m\].
const RANGE_MARGIN_M: f32 = 0.1;
/// Least distance between an occupant's place and a viewing pose or the dock \[m\]: a person
/// standing there would stand in the robot's way.
const PLACE_KEEP_OFF_M: f32 = 0.6;
/// Least distance between two objects \[m\]: a door's half width and a switch's, and room.
const OBJECT_SPACING_M: f32 = 0.6;
/// How many places the occupant gets.
const PLACES: usize = 4;
/// How many candidates for a place are tried before the next best is given up.
const CANDIDATE_TRIES: usize = 64;
/// The radius of the occupant a proposal plans for \[m\] (the scenario's default).
const PERSON_RADIUS_M: f32 = 0.2;

/// An object on a wall and the pose the robot views it from.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedObject {
    /// A unique name: the kind, numbered when there are several.
    pub name: String,
    /// What it is.
    pub kind: ObjectKind,
    /// On the wall's face, heading into the room.
    pub pose: Pose,
    /// Where the robot stands, facing it.
    pub view: Pose,
}

/// A proposed layout of a home.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Where the robot docks (and starts).
    pub dock: Pose,
    /// Its clearance to anything not known free \[m\].
    pub dock_clearance_m: f32,
    /// The objects, in the order asked for.
    pub objects: Vec<PlacedObject>,
    /// Where the occupant spends time.
    pub places: Vec<Vector>,
    /// Where the occupant comes in: in front of the first door, else the first place (the dock,
    /// unused, when no object is a door or switch: then there is no occupant and no place).
    pub entrance: Vector,
}

/// The map as a proposal sees it.
struct Ground<'a> {
    grid: &'a OccupancyGrid,
    /// The largest region the robot moves in with [`ROUTE_MARGIN_M`] to spare, by row-major
    /// index.
    region: Vec<bool>,
    /// Distance to anything occupied or unknown, in cells.
    sealed: DistanceField,
    inscribed_radius_m: f32,
}

impl Ground<'_> {
    fn clearance_m(&self, cell: Cell) -> f32 {
        edge_distance_m(self.sealed.at_index(self.grid.index(cell)), self.grid.resolution_m())
    }

    fn is_free(&self, cell: Cell) -> bool {
        let value = self.grid.value(cell);
        value != UNKNOWN && value != OCCUPIED
    }

    /// The cell `k` steps of `(dc, dr)` from `cell`, if on the map.
    fn step(&self, cell: Cell, (dc, dr): (i32, i32), k: i32) -> Option<Cell> {
        let (col, row) = (i64::from(cell.col) + i64::from(dc * k), i64::from(cell.row) + i64::from(dr * k));
        let inside = col >= 0 && row >= 0 && col < i64::from(self.grid.width()) && row < i64::from(self.grid.height());
        inside.then_some(Cell { col: col as u32, row: row as u32 })
    }

    /// Whether a robot can stand at `point` and get there from the dock's region, with margin.
    fn can_view_from(&self, point: Vector) -> bool {
        self.grid.cell_at(point).is_some_and(|cell| {
            self.region[self.grid.index(cell)] && self.clearance_m(cell) >= self.inscribed_radius_m + VIEW_MARGIN_M
        })
    }

    /// Whether every one of `needed` stays reachable from `from` in the region with a person
    /// standing at `point`, blocking `blocks_m` around them.
    fn leaves_way_open(&self, point: Vector, blocks_m: f32, from: Vector, needed: &[Vector]) -> bool {
        let grid = self.grid;
        let mut open = self.region.clone();
        let reach = (blocks_m / grid.resolution_m()).ceil() as i32;
        if let Some(centre) = grid.cell_at(point) {
            for dr in -reach..=reach {
                for dc in -reach..=reach {
                    let cell = self.step(centre, (dc, dr), 1);
                    if let Some(cell) = cell.filter(|&c| (grid.center_of(c) - point).length() <= blocks_m) {
                        open[grid.index(cell)] = false;
                    }
                }
            }
        }
        let Some(start) = grid.cell_at(from).map(|c| grid.index(c)).filter(|&i| open[i]) else { return false };
        let mut reached = vec![false; open.len()];
        reached[start] = true;
        let mut frontier = vec![grid.cell_of_index(start)];
        while let Some(cell) = frontier.pop() {
            for dr in -1..=1 {
                for dc in -1..=1 {
                    if let Some(next) = self.step(cell, (dc, dr), 1) {
                        let i = grid.index(next);
                        if open[i] && !reached[i] {
                            reached[i] = true;
                            frontier.push(next);
                        }
                    }
                }
            }
        }
        needed.iter().all(|&p| grid.cell_at(p).is_some_and(|c| reached[grid.index(c)]))
    }

    /// The object of `kind` hung on `wall` and the pose to view it from, if there is one: the
    /// distance nearest the middle of the trained range whose pose the robot can reach and
    /// from which only free cells lie between.
    fn object_on(&self, wall: Wall, kind: ObjectKind) -> Option<(Pose, Pose)> {
        let resolution = self.grid.resolution_m();
        let Wall { on_wall, normal } = wall;
        let facing = normal.y.atan2(normal.x);
        let (range, _) = trained_view(kind);
        let (near, far) = (range.start + RANGE_MARGIN_M, range.end - RANGE_MARGIN_M);
        let middle = (near + far) / 2.0;
        // (0.3 m / 2 / 0.05 m is 2.9999988 in f32: the margin keeps the range's ends.)
        let steps = ((far - near) / 2.0 / resolution + 1e-3).floor() as i32;
        let distance = (0..=2 * steps)
            .map(|k| middle + resolution * if k % 2 == 1 { (k + 1) as f32 / 2.0 } else { -(k as f32) / 2.0 })
            .find(|&d| self.can_view_from(on_wall + normal * d) && self.sight_is_free(on_wall, normal, d))?;
        let view = on_wall + normal * distance;
        Some((Pose::new(on_wall.x, on_wall.y, facing), Pose::new(view.x, view.y, facing + std::f32::consts::PI)))
    }

    /// Whether every cell from the wall's face out to `distance_m` along `normal` is free (past
    /// the wall's ragged band, where a cell of wall may stand in front of the fitted line).
    fn sight_is_free(&self, on_wall: Vector, normal: Vector, distance_m: f32) -> bool {
        let step = self.grid.resolution_m() / 2.0;
        let samples = (distance_m / step).ceil() as i32;
        let first = (RAGGED_M / step).ceil() as i32 + 1;
        (first..=samples).all(|k| {
            let point = on_wall + normal * (k as f32 * step).min(distance_m);
            self.grid.cell_at(point).is_some_and(|cell| self.is_free(cell))
        })
    }
}

/// Proposes a layout on `map` for objects of `kinds`, the first object's wall drawn by `seed`.
/// Fails, saying why, if the map has no room for the robot, an object or the occupant.
pub fn propose_layout(map: &Map, kinds: &[ObjectKind], seed: u64) -> Result<Layout, String> {
    let nav = NavConfig::default();
    let inscribed_radius_m = nav.inscribed_radius_m(&RobotModel::default().spec());
    let grid = &map.grid;
    // Unknown space counts as wall: a SLAM map's ragged edge is kept away from as walls are.
    let sealed_cells = grid.values().iter().map(|&v| if v == UNKNOWN { OCCUPIED } else { v }).collect();
    let sealed = OccupancyGrid::new(grid.width(), grid.height(), grid.resolution_m(), grid.origin_m(), sealed_cells);
    let sealed = Map::from_grid(map.source.clone(), map.metadata.clone(), sealed);
    let region = sealed
        .costmap(inscribed_radius_m + ROUTE_MARGIN_M, &nav.inflation)
        .largest_region()
        .ok_or_else(|| {
            format!(
                "no free cell is {:.3} m from every wall (the robot's radius, footprint padding and {ROUTE_MARGIN_M} m)",
                inscribed_radius_m + ROUTE_MARGIN_M
            )
        })?;
    // What the robot's centre can reach, for the errors that say a map has no room.
    let region_m2 = region.iter().filter(|&&r| r).count() as f32 * grid.resolution_m().powi(2);
    let ground = Ground { grid, region, sealed: sealed.distance, inscribed_radius_m };
    let mut rng = rng_for(seed, Stream::Layout);

    let (dock, dock_clearance_m) = propose_dock(&ground);
    let keep_clear_m = RobotModel::default().spec().radius_m + PERSON_RADIUS_M + 0.05;
    let person = PersonPlanner::new(map, &nav, PERSON_RADIUS_M, dock.position(), keep_clear_m);
    // Where a person can walk to from the dock's surroundings (the dock itself they keep clear of).
    let person_region = grid
        .cell_at(dock.position())
        .map(|cell| map.costmap(PERSON_RADIUS_M, &nav.inflation).reachable_from(cell))
        .unwrap_or_else(|| vec![false; grid.len()]);
    let person_can_stand =
        |point: Vector| person.can_stand(point) && grid.cell_at(point).is_some_and(|c| person_region[grid.index(c)]);

    let faces = ground.faces();
    let mut objects: Vec<PlacedObject> = Vec::new();
    for (i, &kind) in kinds.iter().enumerate() {
        let half_width_m = if kind == ObjectKind::Door { 0.45 } else { 0.1 };
        let candidates: Vec<(Pose, Pose)> = faces
            .iter()
            .filter_map(|&face| ground.wall_at(face, half_width_m))
            .filter_map(|wall| ground.object_on(wall, kind))
            .filter(|(pose, _)| {
                kind == ObjectKind::Thermometer
                    || person_can_stand(stand_point(pose.position(), pose.yaw_rad, PERSON_RADIUS_M))
            })
            .filter(|(pose, _)| {
                objects.iter().all(|o| (o.pose.position() - pose.position()).length() >= OBJECT_SPACING_M)
            })
            // The occupant comes in and goes out in front of the first door: no view there (in a
            // 2 × 2 m room one 0.18 m from it was blocked whenever they arrived). The first door
            // placed once views exist keeps its entrance off them in turn.
            .filter(|(pose, view)| match objects.iter().find(|o| o.kind == ObjectKind::Door) {
                Some(door) => (entrance_of(door.pose) - view.position()).length() >= PLACE_KEEP_OFF_M,
                None if kind == ObjectKind::Door => {
                    objects.iter().all(|o| (o.view.position() - entrance_of(*pose)).length() >= PLACE_KEEP_OFF_M)
                }
                None => true,
            })
            .collect();
        let taken: Vec<Vector> = objects.iter().map(|o| o.pose.position()).chain([dock.position()]).collect();
        let chosen = if objects.is_empty() {
            (!candidates.is_empty()).then(|| candidates[rng.random_range(0..candidates.len())])
        } else {
            farthest(&candidates, |(pose, _)| pose.position(), &taken)
        };
        let Some((pose, view)) = chosen else {
            return Err(format!(
                "no straight wall facing the robot's region has room for objects[{i}] (a {kind:?} seen from {:.2}-{:.2} m, {OBJECT_SPACING_M} m from the others); the largest region the robot can reach is {region_m2:.2} m² (its centre {:.2} m from anything not known free)",
                trained_view(kind).0.start + RANGE_MARGIN_M,
                trained_view(kind).0.end - RANGE_MARGIN_M,
                inscribed_radius_m + ROUTE_MARGIN_M,
            ));
        };
        objects.push(PlacedObject { name: object_name(kinds, i), kind, pose, view });
    }

    // The occupant's places: every fourth cell where a person can stand, off the robot's way;
    // none without an object they would change (the scenario then has no occupant).
    if objects.iter().all(|o| o.kind == ObjectKind::Thermometer) {
        return Ok(Layout { dock, dock_clearance_m, objects, places: Vec::new(), entrance: dock.position() });
    }
    let keep_off: Vec<Vector> = objects.iter().map(|o| o.view.position()).chain([dock.position()]).collect();
    let spots: Vec<Vector> = (0..grid.height())
        .step_by(4)
        .flat_map(|row| (0..grid.width()).step_by(4).map(move |col| Cell { col, row }))
        .filter(|&cell| ground.region[grid.index(cell)])
        .map(|cell| grid.center_of(cell))
        .filter(|&point| person_can_stand(point))
        .filter(|&point| keep_off.iter().all(|&k| (k - point).length() >= PLACE_KEEP_OFF_M))
        .collect();
    if spots.is_empty() {
        return Err(format!(
            "no place in the robot's region where a person of radius {PERSON_RADIUS_M} m can stand; the largest region the robot can reach is {region_m2:.2} m²"
        ));
    }
    // A person standing at a place must not cut the dock off from a view (a corridor, a
    // doorway): the robot would wait for them and give up.
    let needed: Vec<Vector> = objects.iter().map(|o| o.view.position()).collect();
    let person_blocks_m = PERSON_RADIUS_M + inscribed_radius_m + 0.05;
    let leaves_way_open = |point: Vector| ground.leaves_way_open(point, person_blocks_m, dock.position(), &needed);
    let mut order: Vec<Vector> = spots.clone();
    order.shuffle(&mut rng);
    let first = order.into_iter().take(CANDIDATE_TRIES).find(|&p| leaves_way_open(p)).ok_or_else(|| {
        "wherever a person stands in the robot's region, they cut the dock off from a view".to_string()
    })?;
    let mut places = vec![first];
    while places.len() < PLACES {
        let taken: Vec<Vector> = places.iter().copied().chain(objects.iter().map(|o| o.pose.position())).collect();
        let away = |p: Vector| taken.iter().map(|&t| (p - t).length()).fold(f32::INFINITY, f32::min);
        let mut ranked: Vec<(f32, Vector)> = spots.iter().map(|&p| (away(p), p)).filter(|&(d, _)| d > 0.0).collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        match ranked.into_iter().take(CANDIDATE_TRIES).find(|&(_, p)| leaves_way_open(p)) {
            Some((_, next)) => places.push(next),
            None => break,
        }
    }
    let entrance = objects.iter().find(|o| o.kind == ObjectKind::Door).map_or(places[0], |door| entrance_of(door.pose));
    Ok(Layout { dock, dock_clearance_m, objects, places, entrance })
}

/// Where the occupant comes in and goes out by a door on the wall at `door`: in front of it.
fn entrance_of(door: Pose) -> Vector {
    stand_point(door.position(), door.yaw_rad, PERSON_RADIUS_M)
}

/// The dock: the cell of the robot's region with the most room nearest the region's centre
/// (most room: clear by the inflation radius, or as clear as any cell is).
fn propose_dock(ground: &Ground) -> (Pose, f32) {
    let grid = ground.grid;
    let cells: Vec<Cell> = (0..grid.len()).filter(|&i| ground.region[i]).map(|i| grid.cell_of_index(i)).collect();
    let best = cells.iter().map(|&c| ground.clearance_m(c)).fold(0.0f32, f32::max);
    let wanted = best.min(NavConfig::default().inflation.inflation_radius_m);
    let roomy: Vec<Vector> =
        cells.iter().filter(|&&c| ground.clearance_m(c) >= wanted).map(|&c| grid.center_of(c)).collect();
    let centre = roomy.iter().fold(Vector::ZERO, |sum, &p| sum + p) / roomy.len().max(1) as f32;
    let dock = roomy
        .iter()
        .copied()
        .min_by(|a, b| (*a - centre).length().total_cmp(&(*b - centre).length()))
        .unwrap_or(centre);
    let clearance = grid.cell_at(dock).map_or(0.0, |c| ground.clearance_m(c));
    (Pose::new(dock.x, dock.y, 0.0), clearance)
}

/// The candidate whose position is farthest from the nearest of `taken` (the first such).
fn farthest<T: Copy>(candidates: &[T], position: impl Fn(&T) -> Vector, taken: &[Vector]) -> Option<T> {
    let distance = |c: &T| taken.iter().map(|&t| (position(c) - t).length()).fold(f32::INFINITY, f32::min);
    candidates.iter().copied().reduce(|best, c| if distance(&c) > distance(&best) { c } else { best })
}

/// The kind's word (`door`, `ac_switch`, `thermometer`), numbered from 1 when the kind is asked
/// for more than once.
fn object_name(kinds: &[ObjectKind], i: usize) -> String {
    let word = kinds[i].word();
    if kinds.iter().filter(|&&k| k == kinds[i]).count() == 1 {
        word.to_string()
    } else {
        format!("{word}_{}", kinds[..=i].iter().filter(|&&k| k == kinds[i]).count())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 2 m room of 0.05 m cells walled all round, one cell thick.
    fn room() -> Map {
        let (w, h) = (60u32, 40u32);
        let cells = (0..h)
            .flat_map(|row| (0..w).map(move |col| (col, row)))
            .map(|(col, row)| if col == 0 || row == 0 || col == w - 1 || row == h - 1 { OCCUPIED } else { 0 })
            .collect();
        let grid = OccupancyGrid::new(w, h, 0.05, Vector::ZERO, cells);
        let metadata = crate::map::MapMetadata::from_yaml_str(
            "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            std::path::Path::new("room.yaml"),
        )
        .unwrap();
        Map::from_grid("room.yaml".into(), metadata, grid)
    }

    #[test]
    fn objects_hang_on_the_walls_and_are_viewed_straight_on_from_their_trained_range() {
        let kinds = [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::AcSwitch, ObjectKind::Thermometer];
        let layout = propose_layout(&room(), &kinds, 5).unwrap();
        // The dock: the room's most open cell is its middle, 1.5 × 1.0 m, 0.95 m from the walls' faces.
        assert!((layout.dock.position() - Vector::new(1.5, 1.0)).length() < 0.06, "{:?}", layout.dock);
        let names: Vec<&str> = layout.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["door", "ac_switch_1", "ac_switch_2", "thermometer"]);
        for object in &layout.objects {
            let p = object.pose.position();
            // On an inner face of the walls: x = 0.05 or 2.95, or y = 0.05 or 1.95.
            let on_face = [p.x - 0.05, 2.95 - p.x, p.y - 0.05, 1.95 - p.y].iter().any(|d| d.abs() < 1e-4);
            assert!(on_face, "{} at {p:?}", object.name);
            // Facing into the room, viewed from straight in front, facing back.
            let ahead = Vector::new(object.pose.yaw_rad.cos(), object.pose.yaw_rad.sin());
            let to_view = object.view.position() - p;
            let distance = to_view.length();
            assert!((to_view / distance - ahead).length() < 1e-4, "{}", object.name);
            let back = crate::geometry::wrap_angle(object.view.yaw_rad - object.pose.yaw_rad - std::f32::consts::PI);
            assert!(back.abs() < 1e-4);
            let (range, _) = trained_view(object.kind);
            assert!(distance >= range.start + RANGE_MARGIN_M - 1e-4 && distance <= range.end - RANGE_MARGIN_M + 1e-4);
        }
        // Spread: no two objects on the same stretch of wall.
        for (i, a) in layout.objects.iter().enumerate() {
            for b in &layout.objects[i + 1..] {
                assert!((a.pose.position() - b.pose.position()).length() > 0.5, "{} and {}", a.name, b.name);
            }
        }
        assert_eq!(layout.places.len(), PLACES);
        // The same seed, the same layout; another seed draws another first wall.
        assert_eq!(propose_layout(&room(), &kinds, 5).unwrap(), layout);
        let others: Vec<Layout> = (6..10).map(|s| propose_layout(&room(), &kinds, s).unwrap()).collect();
        assert!(others.iter().any(|o| o.objects[0].pose != layout.objects[0].pose));
    }

    #[test]
    fn a_room_too_small_for_a_door_says_so() {
        // 1.2 × 1.2 m of floor: the robot fits; a door's view, 0.9-1.2 m out from one wall and
        // 0.375 m clear of the others, does not.
        let (w, h) = (26u32, 26u32);
        let cells = (0..h)
            .flat_map(|row| (0..w).map(move |col| (col, row)))
            .map(|(col, row)| if col == 0 || row == 0 || col == w - 1 || row == h - 1 { OCCUPIED } else { 0 })
            .collect();
        let mut map = room();
        map = Map::from_grid(
            map.source.clone(),
            map.metadata.clone(),
            OccupancyGrid::new(w, h, 0.05, Vector::ZERO, cells),
        );
        let error = propose_layout(&map, &[ObjectKind::Door], 1).unwrap_err();
        assert!(error.contains("objects[0] (a Door"), "{error}");
        // The robot's centre keeps 0.105 + 0.1 m (plus the footprint padding) from the walls'
        // faces at 0.05 and 1.25 m: a square of under 0.8 m a side, at most 0.64 m².
        let area: f32 = error.split("can reach is ").nth(1).and_then(|r| r.split(' ').next()?.parse().ok()).unwrap();
        assert!(area > 0.2 && area <= 0.64, "{error}");
    }

    /// A room of `w` × `h` m turned by `turn_deg` about its centre as a SLAM map draws it: walls
    /// two cells thick in steps, their inner face ragged by a cell at random, one wall cell in
    /// ten along the face missing, unknown outside. Returns the map and the inner face's
    /// corners (counter-clockwise).
    fn slam_room(w: f32, h: f32, turn_deg: f32, seed: u64) -> (Map, [Vector; 4]) {
        let resolution = 0.05;
        let side = ((w.max(h) * 1.5) / resolution) as u32;
        let centre = Vector::splat(side as f32 * resolution / 2.0);
        let (sin, cos) = turn_deg.to_radians().sin_cos();
        // A point in the room's own frame: x along its width, from its centre.
        let local = |p: Vector| {
            let d = p - centre;
            Vector::new(cos * d.x + sin * d.y, -sin * d.x + cos * d.y)
        };
        let world = |q: Vector| centre + Vector::new(cos * q.x - sin * q.y, sin * q.x + cos * q.y);
        let mut rng = rng_for(seed, Stream::Layout);
        let grid = OccupancyGrid::new(side, side, resolution, Vector::ZERO, vec![UNKNOWN; (side * side) as usize]);
        let mut cells = vec![UNKNOWN; (side * side) as usize];
        for row in 0..side {
            for col in 0..side {
                let q = local(grid.center_of(Cell { col, row }));
                // How far inside the inner face: negative in the wall.
                let inside = (w / 2.0 - q.x.abs()).min(h / 2.0 - q.y.abs());
                let ragged = if rng.random_bool(0.3) { resolution } else { 0.0 };
                let i = (row * side + col) as usize;
                if inside > ragged {
                    cells[i] = 0;
                } else if inside > -2.0 * resolution && !rng.random_bool(0.1) {
                    cells[i] = OCCUPIED;
                } else if inside > -2.0 * resolution {
                    cells[i] = 0;
                }
            }
        }
        let grid = OccupancyGrid::new(side, side, resolution, Vector::ZERO, cells);
        let corners = [
            world(Vector::new(-w / 2.0, -h / 2.0)),
            world(Vector::new(w / 2.0, -h / 2.0)),
            world(Vector::new(w / 2.0, h / 2.0)),
            world(Vector::new(-w / 2.0, h / 2.0)),
        ];
        (Map::from_grid("slam_room.yaml".into(), room().metadata, grid), corners)
    }

    #[test]
    fn on_a_slam_maps_slanted_ragged_walls_objects_hang_on_the_fitted_wall_facing_along_its_normal() {
        let kinds = [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::AcSwitch, ObjectKind::Thermometer];
        for (turn_deg, seed) in [(7.0, 1), (-12.0, 2), (23.0, 3)] {
            let (map, corners) = slam_room(4.0, 3.0, turn_deg, seed);
            let layout = propose_layout(&map, &kinds, seed).unwrap_or_else(|e| panic!("turned {turn_deg}°: {e}"));
            for object in &layout.objects {
                let p = object.pose.position();
                // The nearest of the room's four inner faces, as drawn before the steps and the
                // ragging: the object lies within the ragged band of it, faces along its inward
                // normal, and is viewed from in front.
                let (gap, inward) = (0..4)
                    .map(|k| {
                        let (a, b) = (corners[k], corners[(k + 1) % 4]);
                        let along = (b - a).normalize();
                        let inward = Vector::new(-along.y, along.x);
                        ((p - a).dot(inward).abs(), inward)
                    })
                    .min_by(|x, y| x.0.total_cmp(&y.0))
                    .unwrap();
                assert!(gap <= RAGGED_M + 0.03, "turned {turn_deg}°: {} is {gap:.3} m off its wall", object.name);
                let facing = Vector::new(object.pose.yaw_rad.cos(), object.pose.yaw_rad.sin());
                let off_deg = facing.dot(inward).clamp(-1.0, 1.0).acos().to_degrees();
                // One cell of raggedness (0.05 m) across the shortest base a fit keeps (half
                // of 2 × 0.4 m) turns a line by atan(0.05 / 0.4) = 7.1°.
                assert!(
                    off_deg <= 7.1,
                    "turned {turn_deg}°: {} faces {off_deg:.1}° off its wall's normal",
                    object.name
                );
                let to_view = object.view.position() - p;
                assert!((to_view.normalize() - facing).length() < 1e-3);
            }
        }
    }
}
