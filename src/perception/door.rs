//! Reading a door's opening from its patch.
//!
//! Inside the doorway the camera sees either the red leaf or, where the leaf has swung out of the
//! way, the outdoors (sky, garden, or darkness at night) — never the wall. So the doorway's
//! silhouette is the set of leaf-or-outdoors pixels, and the leaf's share s of the silhouette's
//! columns measures the opening. How much depends on where the camera stands, and the silhouette
//! says that too: it is the image of a 0.9 × 2.0 m rectangle.
//!
//! 1. Pose from the silhouette. Column heights of the image of a plane rectangle vary linearly
//!    across it; a least-squares line through them gives the heights h_L, h_R at its left and
//!    right edges. A camera at distance D and bearing β, looking at the door's centre, sees the
//!    edges x = ∓0.45 m at depths D ± 0.45·sin β, so h = 2F/(D ± 0.45·sin β), which gives
//!    D = F·(1/h_L + 1/h_R) and sin β = 2F·(1/h_L − 1/h_R)/0.9.
//! 2. The angle. For each opening θ the leaf's free edge E = (−0.45 + 0.9·cos θ, −0.9·sin θ) (it
//!    swings outward, away from the room) hides the doorway up to where the line from the camera
//!    through E meets the wall; projected into the image that gives the predicted share s(θ).
//!    θ̂ is the angle in 0 … 90° whose s(θ) is nearest the measured share.
//! 3. The state: closed below 22.5°, open above 67.5°, half open between. The confidence is how
//!    far the measured share is from the share at the boundary angles, against how much the share
//!    changes between states from this viewpoint (from some viewpoints an open and a half-open
//!    door look much alike: then the patrol looks again from closer in).

use image::RgbImage;

use super::render::DOOR_HALF_WIDTH_M;
use crate::vocab::DoorState;

/// A door's perceived state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoorReading {
    /// Closed, half open or open.
    pub state: DoorState,
    /// Estimated opening angle \[deg\].
    pub angle_deg: f32,
    /// The leaf's share of the doorway's columns (a little over 1 where blur spreads a closed
    /// leaf past them).
    pub leaf_share: f32,
    /// The camera's distance \[m\] and bearing \[deg\] as the doorway's outline gives them.
    pub camera: [f32; 2],
    /// Confidence, 0 … 1.
    pub confidence: f32,
}

/// Reads the door in `image`, seen with focal length `focal_px`.
pub fn read_door(image: &RgbImage, focal_px: f32) -> DoorReading {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let unread = DoorReading {
        state: DoorState::Closed,
        angle_deg: f32::NAN,
        leaf_share: f32::NAN,
        camera: [f32::NAN; 2],
        confidence: 0.0,
    };
    // Pixel classes on 3 × 3 means (sensor noise at night would scatter single pixels).
    let classes = PixelClasses::of(image);
    // Per column: how many pixels are not wall, and the mean row of those (the doorway's middle
    // in that column), counted on every third row (each standing for three: the 3 × 3 means
    // cover them), which is a third of the work; the heights are fitted across many columns.
    let (mut seen, mut row_sum) = (vec![0usize; w], vec![0usize; w]);
    for y in (1..h).step_by(3) {
        for x in 0..w {
            // Without a branch: which pixels are wall is as unpredictable as the noise.
            let not_wall = 3 * usize::from(classes.at(x, y) != WALL);
            seen[x] += not_wall;
            row_sum[x] += not_wall * y;
        }
    }
    // The doorway: of the runs of columns that are mostly not wall, the one nearest the patch's
    // centre (the camera aims at the door; the occupant at the patch's side is another run).
    let tall = |x: usize| seen[x] >= 12;
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for x in 0..w {
        match runs.last_mut() {
            Some((_, last)) if tall(x) && *last + 1 == x => *last = x,
            _ if tall(x) => runs.push((x, x)),
            _ => {}
        }
    }
    let centre = w as f32 / 2.0;
    let off_centre = |&(a, b): &(usize, usize)| {
        if (a as f32) <= centre && centre <= b as f32 + 1.0 {
            0.0
        } else {
            (a as f32 - centre).abs().min((b as f32 + 1.0 - centre).abs())
        }
    };
    let Some(&(first, last)) = runs.iter().min_by(|p, q| off_centre(p).total_cmp(&off_centre(q))) else {
        return unread;
    };
    if last - first + 1 < 8 {
        return unread;
    }
    // Its outermost columns mix the doorway with the trim (blur, partial pixels): the heights
    // are fitted without them.
    let doorway: Vec<usize> = (first + 1..last).collect();
    // The leaf's share, read along the doorway's middle rows: the camera is at the door's
    // middle height, so wherever the leaf hides a column it hides the middle of it (it may not
    // hide the ends: swung out, it is farther away and looks shorter than the doorway).
    // (Columns beyond the doorway take the middle row of its edge: a wall column has none.)
    let middle_row = |x: usize| row_sum[x.clamp(first, last)] / seen[x.clamp(first, last)].max(1);
    let band = |x: usize| {
        let m = middle_row(x);
        m.saturating_sub(3)..=(m + 3).min(h - 1)
    };
    // Inside, a pixel counts if it is clearly leaf. Within 3 columns of the doorway's ends, where
    // the leaf meets the neutral trim, it counts by how much leaf it holds: its red excess
    // (r − max(g, b): nearly linear in a blend of leaf and trim, the trim being neutral) over the
    // leaf's own (the median of the pixels clearly leaf), and 2 columns beyond the doorway add
    // what blur spread past it. Counting only pixels clearly leaf there lost the blend on both
    // sides and read a closed door under 2 px of blur as opened 24–29°; inside, JPEG's chroma
    // bleeds the leaf's red into the sky beside it, which clear leaf does not count.
    let mut leaf_excess: Vec<i32> = (first..=last)
        .flat_map(|x| band(x).map(move |y| (x, y)))
        .filter(|&(x, y)| classes.at(x, y) == LEAF)
        .map(|(x, y)| classes.red_excess(x, y))
        .collect();
    let leaf_level = if leaf_excess.is_empty() {
        f32::INFINITY
    } else {
        let k = leaf_excess.len() / 2;
        *leaf_excess.select_nth_unstable(k).1 as f32
    };
    let leaf_in = |x: usize, y: usize| {
        if x < first + 3 || x + 3 > last {
            (classes.red_excess(x, y) as f32 / leaf_level).clamp(0.0, 1.0)
        } else {
            f32::from(u8::from(classes.at(x, y) == LEAF))
        }
    };
    let leaf_share = (first.saturating_sub(2)..=(last + 2).min(w - 1))
        .map(|x| band(x).map(|y| leaf_in(x, y)).sum::<f32>() / band(x).count() as f32)
        .sum::<f32>()
        / (last - first + 1) as f32;

    // 1. The silhouette's edges (half a column out from the outermost doorway columns) and the
    //    heights there, from a line fitted to the column heights.
    let (left, right) = (first as f32 + 0.5, last as f32 + 0.5);
    let Some((a, b)) = fit_line(doorway.iter().map(|&x| (x as f32 + 0.5, seen[x] as f32))) else { return unread };
    let (h_left, h_right) = (a + b * left, a + b * right);
    if h_left <= 1.0 || h_right <= 1.0 {
        return unread;
    }
    let distance_m = focal_px * (1.0 / h_left + 1.0 / h_right);
    let sin_bearing = (2.0 * focal_px * (1.0 / h_left - 1.0 / h_right) / (2.0 * DOOR_HALF_WIDTH_M)).clamp(-0.95, 0.95);
    let camera = [distance_m * sin_bearing, distance_m * (1.0 - sin_bearing * sin_bearing).sqrt()];

    // 2. The angle whose predicted share is nearest.
    let predicted = |deg: f32| predicted_share(deg.to_radians(), camera);
    let table: Vec<(f32, f32)> = (0..=90).map(|k| k as f32).map(|deg| (deg, predicted(deg))).collect();
    let nearest = table.iter().min_by(|p, q| (p.1 - leaf_share).abs().total_cmp(&(q.1 - leaf_share).abs()));
    let Some(&(angle_deg, _)) = nearest else { return unread };

    // 3. State and confidence.
    let state = if angle_deg < 22.5 {
        DoorState::Closed
    } else if angle_deg < 67.5 {
        DoorState::HalfOpen
    } else {
        DoorState::Open
    };
    let (s0, s45, s90) = (predicted(0.0), predicted(45.0), predicted(90.0));
    let (b1, b2) = (predicted(22.5), predicted(67.5));
    let spread = ((s0 - s45).abs()).min((s45 - s90).abs()).max(1e-3);
    let margin = (leaf_share - b1).abs().min((leaf_share - b2).abs());
    // Sure when the share is a quarter of the between-state change away from either boundary;
    // a silhouette cut by the patch's border is not a whole doorway.
    let whole = left > 0.5 && right < w as f32 - 0.5;
    let confidence = (margin / (0.25 * spread)).min(1.0) * (spread / 0.15).min(1.0) * if whole { 1.0 } else { 0.3 };
    let camera = [distance_m, sin_bearing.asin().to_degrees()];
    DoorReading { state, angle_deg, leaf_share, camera, confidence }
}

/// The share of the doorway's image width the leaf hides when open by `theta` \[rad\], seen
/// from a camera at `camera` = (x, z) in the door's frame looking at the door's centre.
fn predicted_share(theta: f32, camera: [f32; 2]) -> f32 {
    let hw = DOOR_HALF_WIDTH_M;
    let edge = [-hw + 2.0 * hw * theta.cos(), -2.0 * hw * theta.sin()];
    // Where the line from the camera through the free edge meets the wall plane z = 0.
    let t = camera[1] / (camera[1] - edge[1]);
    let hidden_to = camera[0] + t * (edge[0] - camera[0]);
    // Image x of a wall point (u, 0): the camera looks along −camera/|camera|, with its right
    // vector along (cos β, −sin β)-ish; the projection u ↦ F·x/z is monotonic, so compare in
    // normalised image coordinates.
    let norm = (camera[0] * camera[0] + camera[1] * camera[1]).sqrt();
    let (forward, right) = ([-camera[0] / norm, -camera[1] / norm], [camera[1] / norm, -camera[0] / norm]);
    let image_x = |u: f32| {
        let d = [u - camera[0], -camera[1]];
        (d[0] * right[0] + d[1] * right[1]) / (d[0] * forward[0] + d[1] * forward[1])
    };
    let (l, r) = (image_x(-hw), image_x(hw));
    ((image_x(hidden_to.clamp(-hw, hw)) - l) / (r - l)).clamp(0.0, 1.0)
}

/// Least-squares line y = a + b·x through `points`.
fn fit_line(points: impl Iterator<Item = (f32, f32)>) -> Option<(f32, f32)> {
    let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0f32, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in points {
        n += 1.0;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let det = n * sxx - sx * sx;
    if n < 2.0 || det.abs() < 1e-6 {
        return None;
    }
    let b = (n * sxy - sx * sy) / det;
    Some(((sy - b * sx) / n, b))
}

/// Pixel class: wall or trim, bright and of the wall's neutral beige.
const WALL: u8 = 1;
/// Pixel class: the red leaf. Anything else (0) is the outdoors seen through the doorway (sky,
/// garden, night) or someone in the way.
const LEAF: u8 = 2;

/// Pixel classes from the 3 × 3 sum about each pixel (the border replicated), given the patch's
/// bright level: row sums are kept for the whole patch (a flat loop the compiler vectorises),
/// the column sums and the class are computed for the pixels asked about.
struct PixelClasses {
    width: usize,
    height: usize,
    /// Sums of 3 pixels along each row, channel by channel (interleaved, stride 3).
    across: Vec<u16>,
    /// The 75th percentile of r + g + b (0 … 765).
    bright: i32,
}

impl PixelClasses {
    fn of(image: &RgbImage) -> Self {
        let (w, h) = (image.width() as usize, image.height() as usize);
        let raw = image.as_raw();
        // The bright level from every fourth pixel: plenty for a percentile of 9,216.
        let mut histogram = [0u32; 766];
        let mut sampled = 0u32;
        for p in raw.chunks_exact(3).step_by(4) {
            histogram[usize::from(p[0]) + usize::from(p[1]) + usize::from(p[2])] += 1;
            sampled += 1;
        }
        let (target, mut count, mut bright) = (sampled * 3 / 4, 0u32, 765i32);
        for (level, &n) in histogram.iter().enumerate() {
            count += n;
            if count >= target {
                bright = level as i32;
                break;
            }
        }
        let stride = 3 * w;
        let mut across = vec![0u16; stride * h];
        for y in 0..h {
            let row = &raw[y * stride..(y + 1) * stride];
            let out = &mut across[y * stride..(y + 1) * stride];
            for i in 3..stride - 3 {
                out[i] = u16::from(row[i - 3]) + u16::from(row[i]) + u16::from(row[i + 3]);
            }
            for c in 0..3 {
                out[c] = 2 * u16::from(row[c]) + u16::from(row[c + 3]);
                let last = stride - 3 + c;
                out[last] = 2 * u16::from(row[last]) + u16::from(row[last - 3]);
            }
        }
        Self { width: w, height: h, across, bright }
    }

    /// Red less the larger of green and blue, summed over the 3 × 3 pixels about (`x`, `y`).
    fn red_excess(&self, x: usize, y: usize) -> i32 {
        let (r, g, b) = self.sums(x, y);
        r - g.max(b)
    }

    /// The channels summed over the 3 × 3 pixels about (`x`, `y`).
    fn sums(&self, x: usize, y: usize) -> (i32, i32, i32) {
        let stride = 3 * self.width;
        let (up, down) = (y.saturating_sub(1), (y + 1).min(self.height - 1));
        let sum3 = |c: usize| {
            let i = 3 * x + c;
            i32::from(self.across[up * stride + i])
                + i32::from(self.across[y * stride + i])
                + i32::from(self.across[down * stride + i])
        };
        (sum3(0), sum3(1), sum3(2))
    }

    /// The class of the pixel at column `x`, row `y`. The tests are combined without
    /// branches, as noise makes them unpredictable.
    fn at(&self, x: usize, y: usize) -> u8 {
        let (r, g, b) = self.sums(x, y);
        let sum = r + g + b;
        // redness > 0.25, as in `pixels::redness` (its 0.05 is 115 in sums of 9 × 255).
        let leaf = 4 * (r - g.max(b)) > sum + 115;
        // The wall's chromaticity is (0.36, 0.34, 0.30), the trim's (0.34, 0.34, 0.33): red share
        // 0.31–0.40 and blue share 0.26–0.36 of the sum; and bright.
        let neutral = (100 * r >= 31 * sum) & (100 * r <= 40 * sum) & (100 * b >= 26 * sum) & (100 * b <= 36 * sum);
        let wall = neutral & (2 * sum > 9 * self.bright);
        LEAF * u8::from(leaf) + WALL * u8::from(wall & !leaf)
    }
}
