//! Reading an air-conditioner switch from its patch: two independent cues that must agree.
//!
//! - The indicator: on, a green LED glows — it emits light, so it is bright and green whatever
//!   the room's light. Cue: the number of pixels near the centre that are both clearly green and
//!   bright relative to the patch.
//! - The toggle: the darkest thing on the plate, in the upper half of its slot when on, the lower
//!   half when off. Cue: the toggle's centroid against the centroid of the plate's bright
//!   pixels (the plate is symmetric about the slot's centre), in units of the toggle's own
//!   height so that it does not depend on the distance.
//!
//! Both cues agreeing gives a confident reading; disagreeing, the toggle decides (the LED may be
//! hidden or washed out) at low confidence so the patrol looks again.

use super::pixels::{Planes, greenness, luminance, quantile_unit};

/// A switch's perceived state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchReading {
    /// On.
    pub on: bool,
    /// Confidence, 0 … 1.
    pub confidence: f32,
}

/// Half the width and half the height of the central window searched \[px\]: the toggle's
/// centre may be 6 px off the patch's centre and reach 21 px above or below it from 0.55 m;
/// the sides stay clear of an occupant at the patch's edge.
const WINDOW: (usize, usize) = (22, 34);

/// Reads the switch in `planes`.
pub fn read_switch(planes: &Planes) -> SwitchReading {
    let (w, h) = (planes.width, planes.height);
    let (x0, x1) = ((w / 2).saturating_sub(WINDOW.0), (w / 2 + WINDOW.0).min(w));
    let (y0, y1) = ((h / 2).saturating_sub(WINDOW.1), (h / 2 + WINDOW.1).min(h));
    let window = (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y)));
    let plate = quantile_unit(window.map(|(x, y)| luminance(planes.at(x, y))), 0.9).max(1e-3);

    let (mut glow, mut toggle_y, mut toggle_w, mut toggle_n) = (0usize, 0.0f32, 0.0f32, 0usize);
    let (mut toggle_min, mut toggle_max) = (f32::INFINITY, f32::NEG_INFINITY);
    let (mut plate_y, mut plate_n) = (0.0f32, 0.0f32);
    for y in y0..y1 {
        for x in x0..x1 {
            let p = planes.at(x, y);
            let l = luminance(p);
            // Blur may spread the LED's 2–3 px over a few more, mixed with the plate.
            if greenness(p) > 0.15 && p[1] > 0.6 * plate.min(1.0) {
                glow += 1;
            }
            let yc = y as f32 + 0.5;
            if l < 0.45 * plate && greenness(p) < 0.2 {
                let weight = 0.45 * plate - l;
                toggle_y += weight * yc;
                toggle_w += weight;
                toggle_n += 1;
                toggle_min = toggle_min.min(yc);
                toggle_max = toggle_max.max(yc);
            } else if l > 0.9 * plate {
                plate_y += yc;
                plate_n += 1.0;
            }
        }
    }
    let led_on = glow >= 2;
    if toggle_n < 4 || plate_n < 10.0 {
        // No toggle to be seen: the LED alone, with little trust.
        return SwitchReading { on: led_on, confidence: 0.3 };
    }
    let toggle_height = (toggle_max - toggle_min + 1.0).max(1.0);
    // Positive: the toggle sits above the plate's centre (image rows grow downward).
    let lift = (plate_y / plate_n - toggle_y / toggle_w) / toggle_height;
    let toggle_on = lift > 0.0;
    let certainty = (lift.abs() / 0.25).min(1.0);
    if toggle_on == led_on {
        SwitchReading { on: toggle_on, confidence: certainty }
    } else {
        SwitchReading { on: toggle_on, confidence: 0.3 * certainty }
    }
}
