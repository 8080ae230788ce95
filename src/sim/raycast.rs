//! Ray casting against the map's walls, a whole lidar scan at once.
//!
//! The walls are the map's merged rectangles — the same ones physics uses — bucketed in a coarse
//! grid. For a scan from origin O only the rectangles within range are looked at, and of each only
//! the edges facing O. An edge seen from O covers an arc of beams: its end points' bearings give
//! the first and last beam, and each beam in between is intersected with the edge, an
//! axis-aligned segment (one division, one comparison). The nearest hit per beam is its range.
//! The work grows with the wall edges in view and the beams they cover, not with how far beams
//! travel; and ranges end exactly where physics' walls begin.

use std::f32::consts::TAU;

use rapier2d::math::Vector;

use crate::map::Map;

/// Edge length of a bucket of the wall index \[m\].
const BUCKET_M: f32 = 1.0;
/// Slack on an edge's extent, so a beam through a corner that two rectangles share hits one \[m\].
const EDGE_SLACK_M: f32 = 1e-5;

/// Casts rays against a map's wall rectangles.
#[derive(Debug, Clone)]
pub struct WallCaster {
    /// Lower-left and upper-right corner of each wall rectangle \[m\].
    rects: Vec<(Vector, Vector)>,
    /// Indices of the rectangles overlapping each bucket, row-major.
    buckets: Vec<Vec<u32>>,
    bucket_cols: usize,
    bucket_rows: usize,
    /// Lower-left corner of bucket (0, 0) \[m\].
    origin_m: Vector,
}

impl WallCaster {
    /// Indexes a map's walls (once per map; scans then read only this).
    pub fn new(map: &Map) -> Self {
        let grid = &map.grid;
        let rects: Vec<(Vector, Vector)> = map
            .walls
            .iter()
            .map(|w| {
                let (centre, half) = (w.center_m(grid), w.half_extents_m(grid));
                (centre - half, centre + half)
            })
            .collect();
        let (lo, hi) = grid.bounds_m();
        let bucket_cols = (((hi.x - lo.x) / BUCKET_M).ceil() as usize).max(1);
        let bucket_rows = (((hi.y - lo.y) / BUCKET_M).ceil() as usize).max(1);
        let mut caster = Self {
            rects,
            buckets: vec![Vec::new(); bucket_cols * bucket_rows],
            bucket_cols,
            bucket_rows,
            origin_m: lo,
        };
        for i in 0..caster.rects.len() {
            let (min, max) = caster.rects[i];
            let ((c0, r0), (c1, r1)) = (caster.bucket_of(min), caster.bucket_of(max));
            for r in r0..=r1 {
                for c in c0..=c1 {
                    caster.buckets[r * bucket_cols + c].push(i as u32);
                }
            }
        }
        caster
    }

    /// Distance \[m\] along the unit vector `direction` from `origin_m` to the first wall, or
    /// `None` if there is none within `max_range_m`.
    pub fn cast(&self, origin_m: Vector, direction: Vector, max_range_m: f32) -> Option<f32> {
        let mut nearest: Option<f32> = None;
        for i in self.rects_within(origin_m, max_range_m) {
            if let Some(t) = slab_hit(self.rects[i as usize], origin_m, direction, max_range_m)
                && nearest.is_none_or(|n| t < n)
            {
                nearest = Some(t);
            }
        }
        nearest
    }

    /// A whole scan from `origin_m`: `directions\[i\]` must point at `yaw_rad + i·2π/n` (n beams
    /// evenly spaced round the circle); `out\[i\]` becomes beam i's range \[m\], or `None`.
    pub fn cast_scan(
        &self,
        origin_m: Vector,
        yaw_rad: f32,
        directions: &[Vector],
        max_range_m: f32,
        out: &mut Vec<Option<f32>>,
    ) {
        let beams = directions.len();
        out.clear();
        if beams == 0 {
            return;
        }
        let mut nearest = vec![f32::INFINITY; beams];
        let arcs = Arcs { origin: origin_m, yaw_rad, beams, per_radian: beams as f32 / TAU };
        for i in self.rects_within(origin_m, max_range_m) {
            let (min, max) = self.rects[i as usize];
            let o = origin_m;
            if o.x >= min.x && o.x <= max.x && o.y >= min.y && o.y <= max.y {
                // Inside a wall: every beam is blocked at once.
                out.resize(beams, Some(0.0));
                return;
            }
            if o.x < min.x {
                arcs.edge(Across::X, min.x, min.y, max.y, directions, &mut nearest);
            }
            if o.x > max.x {
                arcs.edge(Across::X, max.x, min.y, max.y, directions, &mut nearest);
            }
            if o.y < min.y {
                arcs.edge(Across::Y, min.y, min.x, max.x, directions, &mut nearest);
            }
            if o.y > max.y {
                arcs.edge(Across::Y, max.y, min.x, max.x, directions, &mut nearest);
            }
        }
        out.extend(nearest.into_iter().map(|t| (t <= max_range_m).then_some(t)));
    }

    fn bucket_of(&self, point: Vector) -> (usize, usize) {
        let offset = (point - self.origin_m) / BUCKET_M;
        ((offset.x.max(0.0) as usize).min(self.bucket_cols - 1), (offset.y.max(0.0) as usize).min(self.bucket_rows - 1))
    }

    /// Rectangles with any point within `range_m` of `origin_m`, each once, in index order.
    fn rects_within(&self, origin_m: Vector, range_m: f32) -> Vec<u32> {
        let reach = Vector::splat(range_m);
        let ((c0, r0), (c1, r1)) = (self.bucket_of(origin_m - reach), self.bucket_of(origin_m + reach));
        let mut found: Vec<u32> = (r0..=r1)
            .flat_map(|r| (c0..=c1).flat_map(move |c| self.buckets[r * self.bucket_cols + c].iter().copied()))
            .collect();
        found.sort_unstable();
        found.dedup();
        found.retain(|&i| {
            let (min, max) = self.rects[i as usize];
            let nearest = origin_m.clamp(min, max);
            (nearest - origin_m).length_squared() <= range_m * range_m
        });
        found
    }
}

/// Beam arcs of one scan.
struct Arcs {
    origin: Vector,
    yaw_rad: f32,
    beams: usize,
    /// Beams per radian.
    per_radian: f32,
}

impl Arcs {
    /// Where a point's bearing falls among the beams, in beam units, in [0, beams).
    fn beam_coordinate(&self, point: Vector) -> f32 {
        let d = point - self.origin;
        (d.y.atan2(d.x) - self.yaw_rad).rem_euclid(TAU) * self.per_radian
    }

    /// The beams whose bearings lie between those of `a` and `b` (the short way round), with one
    /// more at each end against rounding; the caller's exact test rejects any that miss.
    fn beams_between(&self, a: Vector, b: Vector) -> impl Iterator<Item = usize> + use<> {
        let (ua, ub) = (self.beam_coordinate(a), self.beam_coordinate(b));
        let n = self.beams as f32;
        let (mut lo, mut hi) = if ua <= ub { (ua, ub) } else { (ub, ua) };
        if hi - lo > n / 2.0 {
            (lo, hi) = (hi, lo + n); // the arc wraps through beam 0
        }
        let beams = self.beams as i64;
        (lo.floor() as i64 - 1..=hi.ceil() as i64 + 1).map(move |k| k.rem_euclid(beams) as usize)
    }

    /// The edge where the coordinate across it (x for [`Across::X`]) equals `at`, the other
    /// coordinate running from `from` to `to`: each beam of its arc that points toward it meets it
    /// at t = (at − o_across)/d_across, a hit if the other coordinate there lies on the edge.
    fn edge(&self, across: Across, at: f32, from: f32, to: f32, directions: &[Vector], nearest: &mut [f32]) {
        let split = |v: Vector| match across {
            Across::X => (v.x, v.y),
            Across::Y => (v.y, v.x),
        };
        let point = |along: f32| match across {
            Across::X => Vector::new(at, along),
            Across::Y => Vector::new(along, at),
        };
        let (origin_across, origin_along) = split(self.origin);
        let gap = at - origin_across;
        for k in self.beams_between(point(from), point(to)) {
            let (d_across, d_along) = split(directions[k]);
            if d_across * gap <= 0.0 {
                continue;
            }
            let t = gap / d_across;
            let along = origin_along + t * d_along;
            if t < nearest[k] && along >= from - EDGE_SLACK_M && along <= to + EDGE_SLACK_M {
                nearest[k] = t;
            }
        }
    }
}

/// Which coordinate is constant along an edge.
#[derive(Clone, Copy)]
enum Across {
    /// A vertical edge, x constant.
    X,
    /// A horizontal edge, y constant.
    Y,
}

/// Entry distance of a ray into an axis-aligned rectangle (slab test), if within `max_t`.
fn slab_hit((min, max): (Vector, Vector), origin: Vector, direction: Vector, max_t: f32) -> Option<f32> {
    let mut t_enter = 0.0f32;
    let mut t_exit = max_t;
    for (o, d, lo, hi) in [(origin.x, direction.x, min.x, max.x), (origin.y, direction.y, min.y, max.y)] {
        if d == 0.0 {
            if o < lo || o > hi {
                return None;
            }
        } else {
            let (a, b) = ((lo - o) / d, (hi - o) / d);
            t_enter = t_enter.max(a.min(b));
            t_exit = t_exit.min(a.max(b));
        }
    }
    (t_enter <= t_exit).then_some(t_enter)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::OccupancyGrid;

    /// A 40×40 map at 0.1 m with a wall column at x = 3.0–3.1 m.
    fn wall_map() -> Map {
        let mut cells = vec![0i8; 1600];
        for row in 0..40 {
            cells[row * 40 + 30] = 100;
        }
        Map::of_grid(OccupancyGrid::new(40, 40, 0.1, Vector::ZERO, cells))
    }

    #[test]
    fn ranges_to_a_wall_by_hand() {
        let map = wall_map();
        let caster = WallCaster::new(&map);
        // From x = 0.55 m straight at the wall's face at x = 3.0 m: 2.45 m.
        let straight = caster.cast(Vector::new(0.55, 2.0), Vector::new(1.0, 0.0), 3.5).unwrap();
        assert!((straight - 2.45).abs() < 1e-4, "{straight}");
        // At 60° from the wall's normal the beam travels 2.45 / cos 60° = 4.9 m: out of range.
        let (s, c) = 60f32.to_radians().sin_cos();
        assert_eq!(caster.cast(Vector::new(0.55, 0.2), Vector::new(c, s), 3.5), None);
        // At 45°: 2.45·√2 = 3.4648 m.
        let d = Vector::new(1.0, 1.0).normalize();
        let slanted = caster.cast(Vector::new(0.55, 0.2), d, 3.5).unwrap();
        assert!((slanted - 3.4648).abs() < 1e-3, "{slanted}");
        // Away from the wall: nothing.
        assert_eq!(caster.cast(Vector::new(0.55, 2.0), Vector::new(-1.0, 0.0), 3.5), None);
    }

    #[test]
    fn a_scan_equals_its_beams_cast_one_by_one() {
        let map = wall_map();
        let caster = WallCaster::new(&map);
        let origin = Vector::new(1.23, 1.87);
        let yaw = 0.4f32;
        let directions: Vec<Vector> =
            (0..360).map(|i| (yaw + i as f32 * TAU / 360.0).sin_cos()).map(|(s, c)| Vector::new(c, s)).collect();
        let mut scan = Vec::new();
        caster.cast_scan(origin, yaw, &directions, 3.5, &mut scan);
        let mut hits = 0;
        for (range, &direction) in scan.iter().zip(&directions) {
            let single = caster.cast(origin, direction, 3.5);
            match (*range, single) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() < 1e-4, "{a} vs {b}");
                    hits += 1;
                }
                (a, b) => assert_eq!(a, b),
            }
        }
        // The wall's face is 1.77 m away and spans y = 0..4 m: in range up to cos⁻¹(1.77/3.5) =
        // 59.6° off +x, but it ends at atan(2.13/1.77) = 50.3° above and atan(1.87/1.77) = 46.6°
        // below. Beams at whole degrees from yaw 0.4 rad (22.9°): −46° … +50° of +x, 97 beams.
        assert_eq!(hits, 97);
    }

    #[test]
    fn a_beam_from_inside_a_wall_is_blocked_at_once() {
        let map = wall_map();
        let caster = WallCaster::new(&map);
        let mut scan = Vec::new();
        caster.cast_scan(Vector::new(3.05, 2.0), 0.0, &[Vector::new(1.0, 0.0), Vector::new(-1.0, 0.0)], 3.5, &mut scan);
        assert_eq!(scan, vec![Some(0.0), Some(0.0)]);
    }
}
