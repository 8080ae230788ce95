//! Reading a liquid thermometer from its patch.
//!
//! The camera looks horizontally at the board, so along the (vertical) tube image rows are a
//! linear function of height: y = c − F·h/Z with Z the same for every point of the tube. Shares
//! of lengths along the tube in the image are therefore shares of lengths on the board, whatever
//! the distance and bearing. The scale's ends are marked in blue beside the tube: 10 °C at the
//! lower mark, 40 °C at the upper.
//!
//! 1. The column: the patch column of greatest summed redness above 0.1 (liquid and bulb), and
//!    the tube's axis through it — upright, unless the red rows' centroids lean by more than 1.5°
//!    (a camera not level), when every band below follows the axis row by row. Per row, the red summed
//!    over 4 px either side of the axis, and the blue over the 2–13 px left of it (where the
//!    marks are). Both measures are linear in the channels (over brightness), so sensor noise
//!    averages out and blur only spreads them; the red one is zero on the blue marks
//!    (`red_not_blue`), so a blurred upper mark does not eat into the liquid's top near 40 °C
//!    (it read 0.7 °C low there under 2 px of blur). (A blue measure blind to the liquid in
//!    turn, blue over green, moved the marks less under blur but made dark noisy patches read up
//!    to 2.5 °C off.)
//! 2. The marks: per row the blue beside the tube less its level around the row (a 7-row
//!    top-hat, which takes away the steps JPEG leaves from one 8-row block to the next and the
//!    level of a person's shirt across the band: the marks stand out of both by their few rows).
//!    The two strongest runs of blue rows give a first scale; with it, their centres
//!    y_lo, y_hi are the centroids of the background-free blueness over just the columns a mark
//!    covers and a window 2 rows wider than each run (on a leaning board, moved along the mark to
//!    the axis). Where two are not seen by their blue — JPEG's 4:2:0 chroma averages a 2-px mark
//!    into a 16-px block and, beside the red bulb, cancels it — the lower mark is placed from the
//!    upper one and the bulb's bottom edge in the luma (0.042 m below the mark); failing that,
//!    the same two searches run on the marks' ink (darkness against the board, less what warmth
//!    explains, `mark_ink`), which survives in the full-resolution luma.
//! 3. The liquid's top: per row a share of liquid, 0 at the bare board's level and 1 at the
//!    column's (the median of the red rows above the bulb), measured by a matched filter (the
//!    row's red weighted by the column's mean profile across it, so board pixels add no noise);
//!    where the run of such rows begins is the coarse top. The fine top is the same edge in the
//!    luma of the tube's core (3 px): each row's share of the way from the glass's level (rows
//!    above the top, below the upper mark) to the liquid's; starting 3 rows above the coarse top,
//!    each of 7 rows adds what it lacks of the liquid — exact for an anti-aliased edge, unbiased
//!    under noise, unchanged by blur: y_top. (Luma keeps the edge where compression smears the
//!    colour, and it halved the error everywhere: 0.17 → 0.10 °C on clean renders.) With no glass
//!    rows to measure (a reading at the scale's top) the red edge is used.
//! 4. Reading = 10 + 30·(y_lo − y_top)/(y_lo − y_hi) °C.
//!
//! Confidence falls when the marks or the liquid are faint or the geometry is implausible.

use super::pixels::{Planes, blueness_linear, quantile, red_not_blue, redness};
use super::render::{BULB_R_M, BULB_Y_M, MARK_X_M, SCALE_HIGH_C, SCALE_LOW_C, TUBE_BOTTOM_M, TUBE_TOP_M};

/// The columns `from`…`to` px off the tube's axis at a row: `cols(y, from, to)`.
type Cols<'a> = &'a dyn Fn(usize, isize, isize) -> std::ops::RangeInclusive<usize>;

/// A thermometer reading and how much to trust it (0 … 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermometerReading {
    /// The temperature shown \[°C\] (NaN when nothing could be read).
    pub reading_c: f32,
    /// Confidence, 0 … 1.
    pub confidence: f32,
}

/// Below this redness nowhere, there is no liquid to be seen.
const MIN_RED: f32 = 0.15;

/// Reads the thermometer in `planes`.
pub fn read_thermometer(planes: &Planes) -> ThermometerReading {
    let (w, h) = (planes.width, planes.height);
    let none = ThermometerReading { reading_c: f32::NAN, confidence: 0.0 };
    // 1. The column, and the per-row profiles beside it.
    // Only redness above 0.1 is summed (the liquid's is 0.6, blurred 0.3): with all of it summed,
    // the beige wall's (0.02) over a whole column, or its blurred edge against a person's purple
    // shirt, outweighed a short blurred column, and so did a dark patch's chroma noise.
    let column_red: Vec<f32> =
        (0..w).map(|x| (0..h).map(|y| (redness(planes.at(x, y)) - 0.1).max(0.0)).sum::<f32>()).collect();
    let Some(centre) = (0..w).max_by(|&a, &b| column_red[a].total_cmp(&column_red[b])) else { return none };
    // The tube's axis, x = a + b·y: upright unless the red column leans by more than 1.5°
    // (a camera that is not level), and then followed row by row so that the band beside it
    // still holds the tube and the marks.
    let (axis_a, axis_b) = tube_axis(planes, centre);
    let axis_x = |y: usize| (axis_a + axis_b * y as f32).round() as isize;
    let cols = |y: usize, from: isize, to: isize| {
        (axis_x(y) + from).clamp(0, w as isize - 1) as usize..=(axis_x(y) + to).clamp(0, w as isize - 1) as usize
    };
    let row_red: Vec<f32> = (0..h).map(|y| cols(y, -4, 4).map(|x| red_not_blue(planes.at(x, y))).sum()).collect();
    // 2. The marks: by their blue; where a compressed stream has smeared that away (4:2:0
    // chroma at JPEG quality 30 leaves a 2-px mark beside the red bulb grey), by their ink.
    // Either way, both marks if they are seen, else the upper one and the bulb.
    let marks = |measure: &dyn Fn([f32; 3]) -> f32| {
        find_marks(planes, &cols, measure, axis_b).or_else(|| upper_mark_and_bulb(planes, &cols, measure, &row_red))
    };
    let Some((y_hi, y_lo, blue_peak)) = marks(&blueness_linear).or_else(|| {
        let mut band: Vec<f32> = (0..h).flat_map(|y| cols(y, -13, -2).map(move |x| luma(planes.at(x, y)))).collect();
        let board_luma = quantile(&mut band, 0.9);
        marks(&|p| mark_ink(p, board_luma))
    }) else {
        return none;
    };
    let span_px = y_lo - y_hi;

    // 3. The liquid's top.
    // The column's rows: the red rows above the bulb (0.04 m tall, at the scale the marks give).
    // Their median is the column's level, and their mean profile across the column a matched
    // filter that weighs each pixel of a row by how much liquid it shows, so the board's pixels
    // add no noise.
    let Some((base, red_top, red_bottom)) = red_run(&row_red) else { return none };
    let bulb_rows = (2.0 * BULB_R_M * span_px / (TUBE_TOP_M - TUBE_BOTTOM_M)).ceil() as usize + 1;
    let column_end = red_bottom.saturating_sub(bulb_rows).max(red_top + 1).min(h - 1);
    let mut column_rows: Vec<f32> = row_red[red_top..=column_end].iter().map(|r| r - base).collect();
    let level = quantile(&mut column_rows, 0.5).max(1e-3);
    let share: Vec<f32> = row_red.iter().map(|r| (r - base) / level).collect();
    let smoothed: Vec<f32> =
        (0..h).map(|y| (y.saturating_sub(1)..=(y + 1).min(h - 1)).map(|k| share[k]).sum::<f32>() / 3.0).collect();
    let Some(&(first, _)) = runs_above(&smoothed, 0.5).iter().max_by_key(|(a, b)| b - a) else { return none };
    // The band across the column, as offsets from the axis row by row.
    let band: Vec<isize> = (-4..=4).collect();
    let band_x = |y: usize, k: isize| (axis_x(y) + k).clamp(0, w as isize - 1) as usize;
    let (m0, m1) = ((red_top + 1).min(column_end), column_end);
    let profile: Vec<f32> = band
        .iter()
        .map(|&k| (m0..=m1).map(|y| red_not_blue(planes.at(band_x(y, k), y))).sum::<f32>() / (m1 - m0 + 1) as f32)
        .map(|p| p.max(0.0))
        .collect();
    let norm: f32 = profile.iter().map(|p| p * p).sum::<f32>().max(1e-6);
    let matched = |y: usize| -> f32 {
        band.iter()
            .zip(&profile)
            .map(|(&k, p)| p * (red_not_blue(planes.at(band_x(y, k), y)) - base / band.len() as f32))
            .sum::<f32>()
            / norm
    };
    let (t0, t1) = (first.saturating_sub(3), (first + 3).min(h - 1));
    let y_top_colour = t0 as f32 + (t0..=t1).map(|y| 1.0 - matched(y)).sum::<f32>();
    // The same edge in the luma along the tube's core (the liquid dark, the glass light): where a
    // stream has kept the luma sharp and smeared the colour.
    let core = |y: usize| core_luma(planes, &cols, y);
    let mut liquid_rows: Vec<f32> = (m0..=m1).map(core).collect();
    let liquid = quantile(&mut liquid_rows, 0.5);
    let glass_from = (y_hi.ceil() as usize + 2).min(h - 1);
    let glass_to = first.saturating_sub(3);
    let y_top = if glass_to >= glass_from + 2 {
        let mut glass_rows: Vec<f32> = (glass_from..=glass_to).map(core).collect();
        let glass = quantile(&mut glass_rows, 0.5);
        if glass - liquid > 0.05 {
            t0 as f32 + (t0..=t1).map(|y| 1.0 - ((glass - core(y)) / (glass - liquid)).clamp(0.0, 1.0)).sum::<f32>()
        } else {
            y_top_colour
        }
    } else {
        y_top_colour
    };

    // 4. The reading.
    let reading_c = SCALE_LOW_C + (SCALE_HIGH_C - SCALE_LOW_C) * (y_lo - y_top) / span_px;
    let plausible = (SCALE_LOW_C - 1.0..=SCALE_HIGH_C + 1.0).contains(&reading_c);
    let confidence = if plausible { (blue_peak / 1.0).min(1.0) * (level / 0.6).min(1.0) } else { 0.1 };
    ThermometerReading { reading_c: reading_c.clamp(SCALE_LOW_C, SCALE_HIGH_C), confidence }
}

/// The tube's axis through column `centre`, as x = a + b·y \[px\]: the least-squares line through
/// the red rows' centroids (within 6 px of `centre`, weighted by their redness) if it leans by
/// more than 1.5°, else the column itself (`b` = 0: noise on an upright tube moves nothing).
fn tube_axis(planes: &Planes, centre: usize) -> (f32, f32) {
    let upright = (centre as f32, 0.0);
    let (w, h) = (planes.width, planes.height);
    let xs = centre.saturating_sub(6)..=(centre + 6).min(w - 1);
    let rows: Vec<(f32, f32, f32)> = (0..h)
        .map(|y| {
            let (sum, moment) = xs.clone().fold((0.0, 0.0), |(sum, moment), x| {
                let red = redness(planes.at(x, y)).max(0.0);
                (sum + red, moment + x as f32 * red)
            });
            (y as f32, moment / sum.max(1e-6), sum)
        })
        .collect();
    let peak = rows.iter().map(|r| r.2).fold(0.0, f32::max);
    let red: Vec<&(f32, f32, f32)> = rows.iter().filter(|r| r.2 >= 0.5 * peak && peak > 0.0).collect();
    if red.len() < 10 {
        return upright;
    }
    let total: f32 = red.iter().map(|r| r.2).sum();
    let (my, mx) =
        (red.iter().map(|r| r.0 * r.2).sum::<f32>() / total, red.iter().map(|r| r.1 * r.2).sum::<f32>() / total);
    let var: f32 = red.iter().map(|r| r.2 * (r.0 - my).powi(2)).sum();
    let cov: f32 = red.iter().map(|r| r.2 * (r.0 - my) * (r.1 - mx)).sum();
    let slope = cov / var.max(1e-6);
    // A lean counts only if it is clear of the centroids' scatter too (three standard errors):
    // on a dark, noisy patch the fit can lean by chance.
    let residual: f32 = red.iter().map(|r| r.2 * (r.1 - mx - slope * (r.0 - my)).powi(2)).sum::<f32>() / total;
    let standard_error = (residual / var.max(1e-6) * total / (red.len() as f32 - 2.0)).sqrt();
    if slope.abs() <= 1.5f32.to_radians().tan() || slope.abs() < 3.0 * standard_error {
        upright
    } else {
        (mx - slope * my, slope)
    }
}

/// The rows of the scale's marks on the tube's axis (upper, lower) and the strongest row of
/// `measure`, the marks' colour, beside the tube; none if two marks are not seen a plausible
/// distance apart. `cols(y, from, to)` are the columns `from`…`to` px off the axis at row `y`;
/// `axis_b` is its lean (x per row).
fn find_marks(planes: &Planes, cols: Cols, measure: &dyn Fn([f32; 3]) -> f32, axis_b: f32) -> Option<(f32, f32, f32)> {
    let h = planes.height;
    let (row_blue, blue3) = blue_rows(planes, cols, measure);
    // Whether any are seen at all is judged on sums of five rows, which blur spreads a mark
    // within but does not weaken (a single row's peak fell below the bar under 2 px of blur).
    let blue_peak = row_blue.iter().copied().fold(0.0, f32::max);
    let blue5_peak =
        (0..h).map(|y| row_blue[y.saturating_sub(2)..=(y + 2).min(h - 1)].iter().sum::<f32>()).fold(0.0, f32::max);
    if blue5_peak < 0.8 {
        return None;
    }
    // Runs of blue rows, found on sums of three rows (a mark may straddle two at half strength
    // each); noise may split a mark's run, so runs a row or two apart are one.
    let blue3_peak = blue3.iter().copied().fold(0.0, f32::max);
    let mut runs: Vec<(usize, usize)> = Vec::new();
    // (Blur spreads the upper mark more than the lower, by up to 2.6 times in its peak.)
    for run in runs_above(&blue3, 0.3 * blue3_peak) {
        match runs.last_mut() {
            Some(last) if run.0 <= last.1 + 3 => last.1 = run.1,
            _ => runs.push(run),
        }
    }
    if runs.len() < 2 {
        return None;
    }
    // The two strongest runs, in image order, give a first scale; with it, each mark's centre is
    // the centroid of the unclipped, background-free blueness over the columns the mark covers
    // (not the bulb's, not the wall's) and a window 2 rows wider than its run — which noise does
    // not pull either way.
    let mut strongest: Vec<(f32, (usize, usize))> =
        runs.iter().map(|&(a, b)| (row_blue[a..=b].iter().sum::<f32>(), (a, b))).collect();
    strongest.sort_by(|p, q| q.0.total_cmp(&p.0));
    let (upper, lower) = {
        let (a, b) = (strongest[0].1, strongest[1].1);
        if a.0 < b.0 { (a, b) } else { (b, a) }
    };
    let mid = |(a, b): (usize, usize)| (a + b) as f32 / 2.0 + 0.5;
    let px_per_m = (mid(lower) - mid(upper)) / (TUBE_TOP_M - TUBE_BOTTOM_M);
    let (near, far) = ((MARK_X_M.0 + 0.003) * px_per_m, (MARK_X_M.1 - 0.003) * px_per_m);
    let (far_col, near_col) = (-(far.round() as isize), -(near.round().max(1.0) as isize));
    let row_mark: Vec<f32> = top_hat(
        &(0..h).map(|y| cols(y, far_col, near_col).map(|x| measure(planes.at(x, y))).sum::<f32>()).collect::<Vec<_>>(),
    );
    let mut off_marks: Vec<f32> = (0..h)
        .filter(|y| ![upper, lower].iter().any(|&(a, b)| *y + 4 >= a && *y <= b + 4))
        .map(|y| row_mark[y])
        .collect();
    let background = quantile(&mut off_marks, 0.5);
    let centre_of = |(a, b): (usize, usize)| {
        let window = a.saturating_sub(2)..=(b + 2).min(h - 1);
        let weight: f32 = window.clone().map(|y| row_mark[y] - background).sum();
        window.map(|y| (row_mark[y] - background) * (y as f32 + 0.5)).sum::<f32>() / weight.max(1e-6)
    };
    // A mark stands beside the tube, d px left of its axis: on a leaning board its centre sits
    // d·b rows off the axis point level with it.
    let beside = (MARK_X_M.0 + MARK_X_M.1) / 2.0 * px_per_m * axis_b;
    let (y_hi, y_lo) = (centre_of(upper) - beside, centre_of(lower) - beside);
    // The 0.32 m scale seen from 0.5–2 m spans 20–85 px.
    (15.0..=95.0).contains(&(y_lo - y_hi)).then_some((y_hi, y_lo, blue_peak))
}

/// The scale from the upper mark (seen by `measure`) and the bulb's bottom edge in the luma, for
/// when the lower mark is gone (beside the bulb, 4:2:0 chroma cancels its blue): the bulb's bottom
/// lies 0.042 m below the lower mark, 0.131 of the scale's span. None unless the strongest run of
/// `measure` lies above the liquid.
fn upper_mark_and_bulb(
    planes: &Planes,
    cols: Cols,
    measure: &dyn Fn([f32; 3]) -> f32,
    row_red: &[f32],
) -> Option<(f32, f32, f32)> {
    let h = planes.height;
    let (row_blue, blue3) = blue_rows(planes, cols, measure);
    let peak = blue3.iter().copied().fold(0.0, f32::max);
    let &(a, b) = runs_above(&blue3, 0.5 * peak)
        .iter()
        .max_by(|p, q| blue3[p.0..=p.1].iter().sum::<f32>().total_cmp(&blue3[q.0..=q.1].iter().sum::<f32>()))?;
    let window = a.saturating_sub(2)..=(b + 2).min(h - 1);
    let weight: f32 = window.clone().map(|y| row_blue[y]).sum();
    let y_hi = window.map(|y| row_blue[y] * (y as f32 + 0.5)).sum::<f32>() / weight.max(1e-6);
    // The red run: the liquid and the bulb, below the mark.
    let (_, red_top, red_bottom) = red_run(row_red)?;
    if peak < 0.8 || y_hi >= red_top as f32 {
        return None;
    }
    // The bulb's bottom: each row around the run's end adds its share of liquid in the core's
    // luma (liquid dark, board light).
    let core = |y: usize| core_luma(planes, cols, y);
    let (r0, r1) = (red_bottom.saturating_sub(3), (red_bottom + 3).min(h - 1));
    let liquid = core(r0.saturating_sub(2));
    let board = core((r1 + 2).min(h - 1));
    if board - liquid < 0.05 {
        return None;
    }
    let y_bottom = r0 as f32 + (r0..=r1).map(|y| ((board - core(y)) / (board - liquid)).clamp(0.0, 1.0)).sum::<f32>();
    let k = (TUBE_BOTTOM_M - (BULB_Y_M - BULB_R_M)) / (TUBE_TOP_M - TUBE_BOTTOM_M);
    let y_lo = (y_bottom + k * y_hi) / (1.0 + k);
    (15.0..=95.0).contains(&(y_lo - y_hi)).then_some((y_hi, y_lo, row_blue.iter().copied().fold(0.0, f32::max)))
}

/// Ink on the thermometer's board: how much darker than the board (`board_luma`) a pixel is,
/// less what its warmth explains, relative to the board. Zero on the board and on the beige wall
/// beside it ([0.80, 0.76, 0.68]: 1.56 × (red − blue) is its darkness), below zero on the red
/// liquid, about 0.7 on the dark blue marks — also when a stream has smeared their colour away:
/// their darkness survives in the luma.
fn mark_ink(p: [f32; 3], board_luma: f32) -> f32 {
    ((board_luma - luma(p)) - 1.56 * (p[0] - p[2]).max(0.0)) / board_luma.max(0.02)
}

/// Per row, `measure` summed over the 2–13 px left of the axis (where the marks are), clipped at
/// zero so that the red bulb beside the lower mark does not cancel it, less its level around the
/// row (`top_hat`); and the same summed over three rows.
fn blue_rows(planes: &Planes, cols: Cols, measure: &dyn Fn([f32; 3]) -> f32) -> (Vec<f32>, Vec<f32>) {
    let h = planes.height;
    let row_blue = top_hat(
        &(0..h).map(|y| cols(y, -13, -2).map(|x| measure(planes.at(x, y)).max(0.0)).sum::<f32>()).collect::<Vec<_>>(),
    );
    let blue3 = (0..h).map(|y| row_blue[y.saturating_sub(1)..=(y + 1).min(h - 1)].iter().sum()).collect();
    (row_blue, blue3)
}

/// `values` less their morphological opening over 7 rows (the white top-hat): what stands above
/// its surroundings over fewer rows than that — a mark, whose 2.4 rows 2 px of blur spread to
/// about 7 — with every wider level and step taken away. Such steps are JPEG's: each 8-row block
/// has its mean luma off by its own quantisation error, which in a dark patch matches a mark's
/// ink; and a blue shirt across the band has a level of its own.
fn top_hat(values: &[f32]) -> Vec<f32> {
    let n = values.len();
    let window = |i: usize| i.saturating_sub(3)..=(i + 3).min(n - 1);
    let eroded: Vec<f32> = (0..n).map(|i| values[window(i)].iter().copied().fold(f32::INFINITY, f32::min)).collect();
    (0..n).map(|i| values[i] - eroded[window(i)].iter().copied().fold(f32::NEG_INFINITY, f32::max)).collect()
}

/// The red run down the column (liquid and bulb): the board's level of `row_red` (its 20 %
/// quantile) and the first and last row of the longest run above 30 % of the peak over it; none
/// if the peak is below [`MIN_RED`].
fn red_run(row_red: &[f32]) -> Option<(f32, usize, usize)> {
    let mut sorted = row_red.to_vec();
    let base = quantile(&mut sorted, 0.2);
    let peak = row_red.iter().copied().fold(0.0, f32::max) - base;
    if peak < MIN_RED {
        return None;
    }
    let above: Vec<f32> = row_red.iter().map(|r| r - base).collect();
    let &(top, bottom) = runs_above(&above, 0.3 * peak).iter().max_by_key(|(a, b)| b - a)?;
    Some((base, top, bottom))
}

/// The mean luma of the tube's core (the axis and a pixel either side) at row `y`.
fn core_luma(planes: &Planes, cols: Cols, y: usize) -> f32 {
    let xs = cols(y, -1, 1);
    let n = xs.clone().count().max(1) as f32;
    xs.map(|x| luma(planes.at(x, y))).sum::<f32>() / n
}

/// Luma, as JPEG computes it (ITU-R BT.601).
fn luma(p: [f32; 3]) -> f32 {
    0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]
}

/// The runs of consecutive entries above `threshold`: first and last index of each.
fn runs_above(values: &[f32], threshold: f32) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &v) in values.iter().enumerate() {
        match (v > threshold, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, values.len() - 1));
    }
    runs
}
