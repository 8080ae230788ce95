//! The renderer: what the camera would see of an object in a given state — the only code of the
//! perception stage that is given the true state.
//!
//! Each pixel is 3 × 3 rays from the pinhole through the patch, intersected with the object's
//! wall (and, for a door, with its leaf), coloured by the object's appearance and the light; then
//! the optics blur, the sensor adds noise and quantises to 8 bits. The occupant, when in the
//! way, hides a band at one side of the patch.
//!
//! Appearance, in the object frame (metres; x along the wall, y up):
//! - door: a 0.9 × 2.0 m doorway with a white trim 7 cm wide, a red leaf hinged on its −x side
//!   that swings outward by the opening angle, and the outdoors seen through the gap (sky above,
//!   garden below, dark at night);
//! - switch: a cream plate 8 × 12 cm with a slot; the dark toggle in the slot's upper half when
//!   on, lower half when off; a green LED that glows when on (a pale lens when off);
//! - thermometer: a white board 12 × 42 cm (a large wall thermometer, legible across a room)
//!   with a glass tube 24 mm wide from y = −0.16 (10 °C) to y = +0.16 (40 °C), a red bulb below
//!   it, red liquid up to the reading, a blue mark left of each end of the scale and black
//!   ticks every degree on the right.

use image::{Rgb, RgbImage};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::camera::{Conditions, PATCH_SIZE, Viewpoint, focal_px};
use crate::vocab::ObjectKind;

/// What is shown (ground truth, given to the renderer only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shown {
    /// A door open by this angle \[deg\] (0 closed, 45 half open, 90 open).
    Door {
        /// Opening angle \[deg\].
        angle_deg: f32,
    },
    /// A switch.
    Switch {
        /// On.
        on: bool,
    },
    /// A thermometer showing a temperature \[°C\] (10 … 40 on its scale).
    Thermometer {
        /// The reading \[°C\].
        reading_c: f32,
    },
}

impl Shown {
    /// The kind of object.
    pub fn kind(&self) -> ObjectKind {
        match self {
            Self::Door { .. } => ObjectKind::Door,
            Self::Switch { .. } => ObjectKind::AcSwitch,
            Self::Thermometer { .. } => ObjectKind::Thermometer,
        }
    }
}

type Rgbf = [f32; 3];
type V3 = [f32; 3];

const WALL: Rgbf = [0.80, 0.76, 0.68];
const TRIM: Rgbf = [0.96, 0.96, 0.94];
const LEAF: Rgbf = [0.60, 0.12, 0.10];
const SKY: Rgbf = [0.55, 0.72, 0.95];
const GARDEN: Rgbf = [0.30, 0.50, 0.22];
const NIGHT: Rgbf = [0.02, 0.03, 0.07];
const PLATE: Rgbf = [0.93, 0.92, 0.88];
const SLOT: Rgbf = [0.55, 0.55, 0.56];
const TOGGLE: Rgbf = [0.22, 0.22, 0.24];
const LED_OFF: Rgbf = [0.55, 0.62, 0.55];
const LED_GLOW: Rgbf = [0.15, 0.95, 0.25];
const BOARD: Rgbf = [0.95, 0.95, 0.95];
const GLASS: Rgbf = [0.80, 0.82, 0.85];
const LIQUID: Rgbf = [0.85, 0.08, 0.08];
const INK: Rgbf = [0.08, 0.08, 0.08];
const SCALE_MARK: Rgbf = [0.10, 0.22, 0.80];
/// The occupant's clothes.
const CLOTHES: Rgbf = [0.45, 0.22, 0.55];

/// Door geometry \[m\].
pub const DOOR_HALF_WIDTH_M: f32 = 0.45;
/// Half the doorway's height \[m\].
pub const DOOR_HALF_HEIGHT_M: f32 = 1.0;
const TRIM_M: f32 = 0.07;
/// Thermometer scale: the tube's ends \[m\] and the temperatures there \[°C\].
pub const TUBE_BOTTOM_M: f32 = -0.16;
/// Top of the tube \[m\].
pub const TUBE_TOP_M: f32 = 0.16;
/// Temperature at the tube's bottom \[°C\].
pub const SCALE_LOW_C: f32 = 10.0;
/// Temperature at the tube's top \[°C\].
pub const SCALE_HIGH_C: f32 = 40.0;
/// The bulb: centre height and radius \[m\].
pub const BULB_Y_M: f32 = -0.182;
/// Bulb radius \[m\].
pub const BULB_R_M: f32 = 0.02;
/// Half the width of the tube \[m\].
pub const TUBE_HALF_WIDTH_M: f32 = 0.012;
/// The blue scale marks left of the tube, centred on its ends: half their height \[m\] and
/// their extent from the tube's axis \[m\].
pub const MARK_HALF_HEIGHT_M: f32 = 0.01;
/// Where the marks start and end, leftward from the tube's axis \[m\].
pub const MARK_X_M: (f32, f32) = (0.025, 0.06);

fn scale(c: Rgbf, k: f32) -> Rgbf {
    [c[0] * k, c[1] * k, c[2] * k]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn normalized(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The colour seen along the ray `origin + t·dir` (object frame).
fn shade(shown: &Shown, origin: V3, dir: V3, conditions: &Conditions) -> Rgbf {
    let light = conditions.indoor_light();
    // Every ray meets the wall plane z = 0 (the camera is in front of it, looking at it).
    let t_wall = -origin[2] / dir[2];
    let (x, y) = (origin[0] + t_wall * dir[0], origin[1] + t_wall * dir[1]);
    match *shown {
        Shown::Door { angle_deg } => door(angle_deg.to_radians(), origin, dir, t_wall, x, y, conditions),
        Shown::Switch { on } => scale_or_glow(switch(on, x, y), light),
        Shown::Thermometer { reading_c } => scale(thermometer(reading_c, x, y), light),
    }
}

/// A surface colour under the light, or a glowing one that shines by itself.
fn scale_or_glow(surface: (Rgbf, bool), light: f32) -> Rgbf {
    match surface {
        (colour, true) => colour,
        (colour, false) => scale(colour, light),
    }
}

fn door(angle: f32, origin: V3, dir: V3, t_wall: f32, x: f32, y: f32, conditions: &Conditions) -> Rgbf {
    let light = conditions.indoor_light();
    let (hw, hh) = (DOOR_HALF_WIDTH_M, DOOR_HALF_HEIGHT_M);
    if x.abs() > hw || y.abs() > hh {
        let trim = x.abs() <= hw + TRIM_M && y <= hh + TRIM_M && y >= -hh;
        return scale(if trim { TRIM } else { WALL }, light);
    }
    // Through the doorway: the leaf turns about the hinge line x = −hw, z = 0, outward (−z).
    // Along the leaf a = (cos θ, 0, −sin θ); its normal n = (sin θ, 0, cos θ).
    let (s, c) = angle.sin_cos();
    let normal = [s, 0.0, c];
    let denom = dot(normal, dir);
    if denom.abs() > 1e-6 {
        let to_hinge = [-hw - origin[0], -origin[1], -origin[2]];
        let t = dot(normal, to_hinge) / denom;
        if t >= t_wall - 1e-4 {
            let p = add(origin, scale(dir, t));
            let along = (p[0] + hw) * c - p[2] * s;
            if (0.0..=2.0 * hw).contains(&along) && p[1].abs() <= hh {
                // Swung out, the leaf is lit more by the day and less by the room.
                let leaf_light = light * (1.0 - 0.5 * s) + 0.5 * s * (0.1 + conditions.daylight);
                return scale(LEAF, leaf_light);
            }
        }
    }
    let outdoors = if y > 0.1 { SKY } else { GARDEN };
    add(scale(outdoors, conditions.daylight), NIGHT)
}

/// A switch's colour at (x, y) and whether it glows.
fn switch(on: bool, x: f32, y: f32) -> (Rgbf, bool) {
    let led = (x * x + (y - 0.048).powi(2)).sqrt() <= 0.005;
    if led {
        return if on { (LED_GLOW, true) } else { (LED_OFF, false) };
    }
    if x.abs() > 0.04 || y.abs() > 0.06 {
        return (WALL, false);
    }
    let toggle_y = if on { 0.002..=0.033 } else { -0.033..=-0.002 };
    if x.abs() <= 0.011 && toggle_y.contains(&y) {
        return (TOGGLE, false);
    }
    if x.abs() <= 0.014 && y.abs() <= 0.035 {
        return (SLOT, false);
    }
    (PLATE, false)
}

/// The height the liquid reaches for a reading \[m\].
pub fn liquid_top_m(reading_c: f32) -> f32 {
    let share = ((reading_c - SCALE_LOW_C) / (SCALE_HIGH_C - SCALE_LOW_C)).clamp(0.0, 1.0);
    TUBE_BOTTOM_M + share * (TUBE_TOP_M - TUBE_BOTTOM_M)
}

fn thermometer(reading_c: f32, x: f32, y: f32) -> Rgbf {
    if x.abs() > 0.06 || y.abs() > 0.21 {
        return WALL;
    }
    if (x * x + (y - BULB_Y_M).powi(2)).sqrt() <= BULB_R_M {
        return LIQUID;
    }
    let on_mark = |h: f32| (y - h).abs() <= MARK_HALF_HEIGHT_M && (-MARK_X_M.1..=-MARK_X_M.0).contains(&x);
    if on_mark(TUBE_BOTTOM_M) || on_mark(TUBE_TOP_M) {
        return SCALE_MARK;
    }
    if x.abs() <= TUBE_HALF_WIDTH_M && (TUBE_BOTTOM_M..=TUBE_TOP_M).contains(&y) {
        return if y <= liquid_top_m(reading_c) { LIQUID } else { GLASS };
    }
    // A tick every degree, on the right of the tube.
    let per_degree = (TUBE_TOP_M - TUBE_BOTTOM_M) / (SCALE_HIGH_C - SCALE_LOW_C);
    let k = ((y - TUBE_BOTTOM_M) / per_degree).round();
    if (0.017..=0.034).contains(&x) && (0.0..=30.0).contains(&k) && (y - TUBE_BOTTOM_M - k * per_degree).abs() < 0.0008
    {
        return INK;
    }
    BOARD
}

/// Where in a pixel its rays pass: a 3 × 3 grid, so edges are anti-aliased in ninths.
const SUBPIXELS: [(f32, f32); 9] = [
    (1.0 / 6.0, 1.0 / 6.0),
    (0.5, 1.0 / 6.0),
    (5.0 / 6.0, 1.0 / 6.0),
    (1.0 / 6.0, 0.5),
    (0.5, 0.5),
    (5.0 / 6.0, 0.5),
    (1.0 / 6.0, 5.0 / 6.0),
    (0.5, 5.0 / 6.0),
    (5.0 / 6.0, 5.0 / 6.0),
];

/// Renders the patch a camera at `view` sees of `shown` under `conditions`, drawing noise from
/// `rng`.
pub fn render(shown: &Shown, view: &Viewpoint, conditions: &Conditions, rng: &mut ChaCha8Rng) -> RgbImage {
    let size = PATCH_SIZE as usize;
    let focal = focal_px(shown.kind());
    let (sb, cb) = view.bearing_rad.sin_cos();
    let origin = [view.distance_m * sb, 0.0, view.distance_m * cb];
    let forward = normalized([-origin[0], -origin[1], -origin[2]]);
    let right = normalized(cross(forward, [0.0, 1.0, 0.0]));
    let up = cross(right, forward);
    let (cx, cy) = (size as f32 / 2.0 + view.offset_px[0], size as f32 / 2.0 + view.offset_px[1]);

    let mut pixels = vec![[0.0f32; 3]; size * size];
    for row in 0..size {
        for col in 0..size {
            let mut sum = [0.0; 3];
            for (dx, dy) in SUBPIXELS {
                let (px, py) = ((col as f32 + dx - cx) / focal, (row as f32 + dy - cy) / focal);
                let dir = add(forward, add(scale(right, px), scale(up, -py)));
                sum = add(sum, shade(shown, origin, dir, conditions));
            }
            pixels[row * size + col] = scale(sum, 1.0 / SUBPIXELS.len() as f32);
        }
    }
    if let Some(occlusion) = conditions.occlusion {
        let band = (occlusion.width_share * size as f32).round() as usize;
        let cols = if occlusion.from_left { 0..band.min(size) } else { size - band.min(size)..size };
        let light = conditions.indoor_light();
        for row in 0..size {
            // Shirt above, a little darker below: a person, not a flat card.
            let shade_k = if row < size / 2 { 1.0 } else { 0.8 };
            for col in cols.clone() {
                pixels[row * size + col] = scale(CLOTHES, light * shade_k);
            }
        }
    }
    let mut image = RgbImage::new(PATCH_SIZE, PATCH_SIZE);
    for (i, p) in pixels.iter().enumerate() {
        image.put_pixel((i % size) as u32, (i / size) as u32, Rgb(p.map(to_u8)));
    }
    if conditions.blur_px > 0.05 {
        image = imageproc::filter::gaussian_blur_f32(&image, conditions.blur_px);
    }
    if conditions.noise_sigma > 0.0 {
        for pixel in image.pixels_mut() {
            for channel in pixel.0.iter_mut() {
                let z: f32 = rng.sample(StandardNormal);
                *channel = to_u8(f32::from(*channel) / 255.0 + z * conditions.noise_sigma);
            }
        }
    }
    image
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}
