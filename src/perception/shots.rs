//! Random shots over the full range of conditions a patrol produces, for fixtures and for
//! measuring the classifiers on patches they were not developed on.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::camera::{Conditions, Occlusion, Viewpoint};
use super::render::Shown;
use crate::vocab::ObjectKind;

/// One shot: what is shown, from where, in what light.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Shot {
    /// The object and its true state.
    pub shown: Shown,
    /// The camera relative to it.
    pub view: Viewpoint,
    /// Light and sensor.
    pub conditions: Conditions,
}

/// The distances \[m\] and the largest bearing off the object's axis \[deg\] that shots of
/// `kind` are drawn from (the classifiers are developed on these): a viewing pose should lie
/// well inside them.
pub fn trained_view(kind: ObjectKind) -> (std::ops::Range<f32>, f32) {
    match kind {
        ObjectKind::Door => (0.8..1.3, 15.0),
        ObjectKind::AcSwitch => (0.55..1.1, 40.0),
        ObjectKind::Thermometer => (0.6..1.15, 20.0),
    }
}

/// Opening angle drawn for a door state: closed 0–3°, half open 45 ± 5°, open 85–90°.
fn door_angle(state: usize, rng: &mut ChaCha8Rng) -> f32 {
    match state {
        0 => rng.random_range(0.0..3.0),
        1 => rng.random_range(40.0..50.0),
        _ => rng.random_range(85.0..90.0),
    }
}

/// A random shot of an object of `kind`, over a range wider than the patrol produces: the
/// small house's viewing poses are 0.76–1.1 m from their objects, within 32° of their axes, and
/// the robot stops within 0.08 m of them; a second look comes from closer in. Door 0.8–1.3 m and
/// ±15°, switch 0.55–1.1 m and ±40°, thermometer 0.6–1.15 m and ±20°; the patch's crop off by
/// up to 6 px (the robot's pose estimate); day or night (lamps on at night seven times in ten);
/// noise σ up to 0.04; blur up to 1.2 px half the time; the occupant hiding a side band of
/// 5–25 % of the width a quarter of the time.
pub fn random_shot(kind: ObjectKind, rng: &mut ChaCha8Rng) -> Shot {
    let shown = match kind {
        ObjectKind::Door => Shown::Door { angle_deg: door_angle(rng.random_range(0..3), rng) },
        ObjectKind::AcSwitch => Shown::Switch { on: rng.random_bool(0.5) },
        ObjectKind::Thermometer => Shown::Thermometer { reading_c: rng.random_range(15.0..38.0) },
    };
    let (distances_m, max_bearing_deg) = trained_view(kind);
    let view = Viewpoint {
        distance_m: rng.random_range(distances_m),
        bearing_rad: rng.random_range(-max_bearing_deg..max_bearing_deg).to_radians(),
        offset_px: [rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0)],
    };
    let day = rng.random_bool(0.5);
    let conditions = Conditions {
        daylight: if day { rng.random_range(0.15..1.0) } else { 0.0 },
        lamps_on: !day && rng.random_bool(0.7),
        noise_sigma: rng.random_range(0.0..0.04),
        blur_px: if rng.random_bool(0.5) { rng.random_range(0.3..1.2) } else { 0.0 },
        occlusion: rng
            .random_bool(0.25)
            .then(|| Occlusion { from_left: rng.random_bool(0.5), width_share: rng.random_range(0.05..0.25) }),
    };
    Shot { shown, view, conditions }
}
