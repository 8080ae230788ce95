//! The robot's forward camera and the conditions of a shot: where it stands relative to the
//! object, the light, the sensor's noise and blur, and whether the occupant is in the way.
//!
//! The camera is a pinhole aimed at the object (the patch is the crop around where the map says
//! the object is), with a focal length per kind of object: a door is large and seen whole, a
//! switch or a thermometer is small and seen close up. Object frame: x along the wall, y up,
//! z out of the wall into the room, origin at the object's centre.

use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::geometry::{Pose, wrap_angle};
use crate::vocab::ObjectKind;

/// Side of a patch \[px\].
pub const PATCH_SIZE: u32 = 96;

/// Focal length for a kind of object \[px\].
pub fn focal_px(kind: ObjectKind) -> f32 {
    match kind {
        // The 2 m doorway stays within the patch from 0.8 m (80 px); the 0.35 m between the
        // thermometer's marks from 0.55 m (83 px).
        ObjectKind::Door => 32.0,
        ObjectKind::AcSwitch => 350.0,
        ObjectKind::Thermometer => 130.0,
    }
}

/// Where the camera is relative to the object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Viewpoint {
    /// Distance from the object's centre \[m\].
    pub distance_m: f32,
    /// Angle between the object's facing direction and the direction to the camera \[rad\]:
    /// 0 straight on, positive with the camera to the object's right (its +x side).
    pub bearing_rad: f32,
    /// Where the object's centre falls off the patch centre (aim error) \[px\]: right, down.
    pub offset_px: [f32; 2],
}

impl Viewpoint {
    /// The viewpoint of a camera at `camera` on an object at `object` whose face looks along
    /// `object.yaw_rad`, the patch centred on the object.
    pub fn from_poses(camera: Pose, object: Pose) -> Self {
        let to_camera: Vector = camera.position() - object.position();
        let bearing_rad = wrap_angle(to_camera.y.atan2(to_camera.x) - object.yaw_rad);
        Self { distance_m: to_camera.length(), bearing_rad, offset_px: [0.0, 0.0] }
    }

    /// The same view with the patch cropped from the camera's wider image where the robot,
    /// believing its camera is at `believed` while it truly is at `camera`, expects the object:
    /// the object then sits off the patch centre by the estimate's error projected,
    /// f·(tan φ_believed − tan φ_true) to the right, φ the object's bearing from the camera's
    /// axis (counter-clockwise). An exact estimate leaves the patch as it was.
    pub fn cropped_at(self, camera: Pose, believed: Pose, object: Pose, focal_px: f32) -> Self {
        let bearing = |from: Pose| {
            let to_object = object.position() - from.position();
            wrap_angle(to_object.y.atan2(to_object.x) - from.yaw_rad)
        };
        let (believed_bearing, true_bearing) = (bearing(believed), bearing(camera));
        // Beyond ±80° the object is out of any camera's view; the offset is then clamped
        // rather than sent to infinity.
        let limit = 80f32.to_radians();
        let shift = focal_px * (believed_bearing.clamp(-limit, limit).tan() - true_bearing.clamp(-limit, limit).tan());
        Self { offset_px: [self.offset_px[0] + shift, self.offset_px[1]], ..self }
    }
}

/// A side band of the patch hidden by the occupant standing in the line of sight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Occlusion {
    /// Whether the band is at the left edge (else the right).
    pub from_left: bool,
    /// Its width as a share of the patch width.
    pub width_share: f32,
}

/// The light and the sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Conditions {
    /// Daylight outdoors, 0 (night) … 1 (clear noon).
    pub daylight: f32,
    /// Whether the room's lamps are on.
    pub lamps_on: bool,
    /// Sensor noise, standard deviation on 0 … 1 intensities.
    pub noise_sigma: f32,
    /// Optical blur, Gaussian standard deviation \[px\] (0: sharp).
    pub blur_px: f32,
    /// The occupant in the way, if they are.
    pub occlusion: Option<Occlusion>,
}

impl Conditions {
    /// Light falling on the object indoors, as a gain on its colours: the robot's own lamp
    /// (always on when it takes a picture), daylight through the windows, the room's lamps.
    pub fn indoor_light(&self) -> f32 {
        0.3 + 0.6 * self.daylight + if self.lamps_on { 0.4 } else { 0.0 }
    }
}

/// The band of the patch a person of `radius_m` at `person` hides when the camera at `camera`
/// looks at an object at `object` with focal length `focal_px`: none if they are not between.
pub fn occlusion_by(camera: Vector, object: Vector, person: Vector, radius_m: f32, focal_px: f32) -> Option<Occlusion> {
    let to_object = object - camera;
    let distance = to_object.length();
    let ahead = to_object / distance.max(1e-6);
    let to_person = person - camera;
    let along = to_person.dot(ahead);
    if along <= 0.1 || along >= distance {
        return None;
    }
    // Left of the line of sight (counter-clockwise) is the left of the image.
    let lateral = ahead.x * to_person.y - ahead.y * to_person.x;
    let half = PATCH_SIZE as f32 / 2.0;
    let (centre, half_width) = (-focal_px * lateral / along, focal_px * radius_m / along);
    let (left, right) = (centre - half_width, centre + half_width);
    if right <= -half || left >= half {
        return None;
    }
    let from_left = centre < 0.0;
    let covered = if from_left { right + half } else { half - left };
    Some(Occlusion { from_left, width_share: (covered / PATCH_SIZE as f32).clamp(0.0, 1.0) })
}

/// Daylight outdoors at a local hour of day, 0 … 1: a smooth day from 05:30 to 20:30 (a July day
/// at New York), dimmed to 40 % when it rains.
pub fn daylight_at(hour_of_day: f64, raining: bool) -> f32 {
    let (rise, set) = (5.5, 20.5);
    if hour_of_day <= rise || hour_of_day >= set {
        return 0.0;
    }
    let phase = (hour_of_day - rise) / (set - rise) * std::f64::consts::PI;
    let light = phase.sin().sqrt() as f32;
    if raining { 0.4 * light } else { light }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_straight_in_front_sees_the_object_head_on_and_centred() {
        let object = Pose::new(0.0, 0.0, 0.0); // facing +x
        let camera = Pose::new(1.2, 0.0, std::f32::consts::PI);
        let view = Viewpoint::from_poses(camera, object);
        assert!((view.distance_m - 1.2).abs() < 1e-6);
        assert!(view.bearing_rad.abs() < 1e-6);
        // For an object facing +x, its own +x (along the wall) is the map's +y: a camera at
        // (1, 1) looking back at it sits at bearing +45°.
        let side = Viewpoint::from_poses(Pose::new(1.0, 1.0, -2.356_194_5), object);
        assert!((side.bearing_rad - std::f32::consts::FRAC_PI_4).abs() < 1e-5, "{side:?}");
    }

    #[test]
    fn daylight_follows_the_sun_and_the_rain() {
        assert_eq!(daylight_at(3.0, false), 0.0);
        assert!((daylight_at(13.0, false) - 1.0).abs() < 1e-6, "noon at the middle of the day");
        assert!((daylight_at(13.0, true) - 0.4).abs() < 1e-6);
        assert!(daylight_at(7.0, false) < daylight_at(10.0, false));
    }
}
