//! Finding the occupant in the lidar: returns the map does not explain, grouped into clusters of
//! a person's size, confirmed over consecutive scans.
//!
//! 1. Unexplained returns: a return is explained when it lies within 1.5 cells plus the lidar's
//!    accuracy of an occupied map cell (the obstacle layer's rule), or within the swing of a
//!    door the robot knows of (a door leaf is not a person).
//! 2. Clusters: consecutive unexplained returns (by beam) less than 0.15 m apart. A person's legs
//!    at lidar height make a cluster 0.1–0.7 m across with at least 3 returns.
//! 3. Tracking: a candidate is confirmed when a candidate was also seen within 0.5 m of it in
//!    the previous 1.5 s — a single noisy scan does not make a person.

use rapier2d::math::Vector;

use crate::map::Map;
use crate::sim::{LidarSpec, Scan};

/// Someone the lidar shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    /// Sim time \[s\].
    pub time_secs: f64,
    /// Where (the cluster's centroid, pushed back by a leg's radius) \[m\].
    pub position: Vector,
}

/// The occupant detector.
#[derive(Debug, Clone, Default)]
pub struct PersonDetector {
    /// Areas that are not people though the map does not show them: centre and radius \[m\].
    known_movers: Vec<(Vector, f32)>,
    /// Candidates of recent scans.
    recent: Vec<Sighting>,
}

const GAP_M: f32 = 0.15;
const MIN_POINTS: usize = 3;
const WIDTH_M: (f32, f32) = (0.1, 0.7);
const CONFIRM_WITHIN_M: f32 = 0.5;
const CONFIRM_WITHIN_SECS: f64 = 1.5;

impl PersonDetector {
    /// A detector that ignores returns within `known_movers` (door swings: centre, radius).
    pub fn new(known_movers: Vec<(Vector, f32)>) -> Self {
        Self { known_movers, recent: Vec::new() }
    }

    /// The people-sized clusters of unexplained returns in `scan`, unconfirmed.
    pub fn candidates(&self, map: &Map, scan: &Scan, lidar: &LidarSpec) -> Vec<Vector> {
        let origin = scan.pose.position();
        let mut clusters: Vec<Vec<Vector>> = Vec::new();
        let mut last: Option<(usize, Vector)> = None;
        for (i, range, point) in scan.returns_world() {
            let explained = map.explains_return(point, lidar.accuracy_m(range)).is_none_or(|(_, on_map)| on_map)
                || self.known_movers.iter().any(|(centre, r)| (point - *centre).length() <= *r);
            if explained {
                continue;
            }
            match (last, clusters.last_mut()) {
                (Some((j, previous)), Some(cluster)) if j + 1 == i && (point - previous).length() < GAP_M => {
                    cluster.push(point);
                }
                _ => clusters.push(vec![point]),
            }
            last = Some((i, point));
        }
        // The scan wraps around: the last cluster may continue the first.
        if clusters.len() > 1
            && let (Some(first), Some(end)) =
                (clusters[0].first().copied(), clusters[clusters.len() - 1].last().copied())
            && (first - end).length() < GAP_M
            && scan.ranges_m.first().is_some_and(|r| r.is_finite())
        {
            let tail = clusters.pop().unwrap_or_default();
            clusters[0].extend(tail);
        }
        clusters
            .into_iter()
            .filter(|points| points.len() >= MIN_POINTS)
            .filter_map(|points| {
                let width =
                    points.iter().flat_map(|p| points.iter().map(move |q| (*p - *q).length())).fold(0.0, f32::max);
                if !(WIDTH_M.0..=WIDTH_M.1).contains(&width) {
                    return None;
                }
                let centroid = points.iter().fold(Vector::ZERO, |a, p| a + *p) / points.len() as f32;
                // The lidar sees the near side of the legs; their centre is a little farther.
                let away = (centroid - origin).normalize_or_zero();
                Some(centroid + away * 0.1)
            })
            .collect()
    }

    /// Feeds a scan; returns the confirmed sighting in it, if any.
    pub fn update(&mut self, map: &Map, scan: &Scan, lidar: &LidarSpec) -> Option<Sighting> {
        let now = scan.time_secs;
        self.recent.retain(|s| now - s.time_secs <= CONFIRM_WITHIN_SECS);
        let candidates = self.candidates(map, scan, lidar);
        let confirmed = candidates
            .iter()
            .find(|c| self.recent.iter().any(|s| (s.position - **c).length() <= CONFIRM_WITHIN_M))
            .map(|&position| Sighting { time_secs: now, position });
        self.recent.extend(candidates.into_iter().map(|position| Sighting { time_secs: now, position }));
        confirmed
    }
}
