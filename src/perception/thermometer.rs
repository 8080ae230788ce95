//! Reading a liquid thermometer from its patch.
//!
//! The camera looks horizontally at the board, so along the (vertical) tube image rows are a
//! linear function of height: y = c − F·h/Z with Z the same for every point of the tube. Shares
//! of lengths along the tube in the image are therefore shares of lengths on the board, whatever
//! the distance and bearing. The scale's ends are marked in blue beside the tube: 10 °C at the
//! lower mark, 40 °C at the upper.
//!
//! 1. The column: the patch column of greatest summed redness (liquid and bulb). Per row, the
//!    redness summed over 4 px either side of it, and the blueness summed over the 2–13 px left of
//!    it (where the marks are). Both measures are linear in the pixels, so sensor noise averages
//!    out and blur only spreads them (it tolerates a slightly rotated patch too).
//! 2. The marks: the two strongest runs of blue rows give a first scale; with it, their centres
//!    y_lo, y_hi are the centroids of the background-free blueness over just the columns a mark
//!    covers and a window 2 rows wider than each run.
//! 3. The liquid's top: per row a share of liquid, 0 at the bare board's level and 1 at the
//!    column's (the median of the red rows above the bulb), measured by a matched filter (the row's redness weighted by the column's mean
//!    profile across it, so board pixels add no noise). Starting 3 rows above where the run of
//!    red rows begins, each of 7 rows adds what it lacks of the column — exact for an
//!    anti-aliased edge, unbiased under noise, unchanged by blur: y_top.
//! 4. Reading = 10 + 30·(y_lo − y_top)/(y_lo − y_hi) °C.
//!
//! Confidence falls when the marks or the liquid are faint or the geometry is implausible.

use super::pixels::{Planes, blueness_linear, quantile, redness, redness_linear};
use super::render::{BULB_R_M, MARK_X_M, SCALE_HIGH_C, SCALE_LOW_C, TUBE_BOTTOM_M, TUBE_TOP_M};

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
    let column_red: Vec<f32> = (0..w).map(|x| (0..h).map(|y| redness(planes.at(x, y)).max(0.0)).sum::<f32>()).collect();
    let Some(centre) = (0..w).max_by(|&a, &b| column_red[a].total_cmp(&column_red[b])) else { return none };
    let cols = |from: isize, to: isize| {
        (centre as isize + from).clamp(0, w as isize - 1) as usize
            ..=(centre as isize + to).clamp(0, w as isize - 1) as usize
    };
    let row_red: Vec<f32> = (0..h).map(|y| cols(-4, 4).map(|x| redness_linear(planes.at(x, y))).sum()).collect();
    // (For finding the marks clipped at zero, so that the red bulb beside the lower mark does
    // not cancel it.)
    let row_blue: Vec<f32> =
        (0..h).map(|y| cols(-13, -2).map(|x| blueness_linear(planes.at(x, y)).max(0.0)).sum()).collect();

    // 2. The marks.
    let blue_peak = row_blue.iter().copied().fold(0.0, f32::max);
    if blue_peak < 0.3 {
        return none;
    }
    // Runs of blue rows, found on sums of three rows (a mark may straddle two at half strength
    // each); noise may split a mark's run, so runs a row or two apart are one.
    let blue3: Vec<f32> = (0..h).map(|y| row_blue[y.saturating_sub(1)..=(y + 1).min(h - 1)].iter().sum()).collect();
    let blue3_peak = blue3.iter().copied().fold(0.0, f32::max);
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for run in runs_above(&blue3, 0.4 * blue3_peak) {
        match runs.last_mut() {
            Some(last) if run.0 <= last.1 + 3 => last.1 = run.1,
            _ => runs.push(run),
        }
    }
    if runs.len() < 2 {
        return none;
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
    let mark_cols = cols(-(far.round() as isize), -(near.round().max(1.0) as isize));
    let row_mark: Vec<f32> =
        (0..h).map(|y| mark_cols.clone().map(|x| blueness_linear(planes.at(x, y))).sum()).collect();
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
    let (y_hi, y_lo) = (centre_of(upper), centre_of(lower));
    let span_px = y_lo - y_hi;
    // The 0.32 m scale seen from 0.5–2 m spans 20–85 px.
    if !(15.0..=95.0).contains(&span_px) {
        return none;
    }

    // 3. The liquid's top.
    let mut sorted = row_red.clone();
    let base = quantile(&mut sorted, 0.2);
    let peak = row_red.iter().copied().fold(0.0, f32::max) - base;
    if peak < MIN_RED {
        return none;
    }
    // The column's rows: the red rows above the bulb (0.04 m tall, at the scale the marks give).
    // Their median is the column's level, and their mean profile across the column a matched
    // filter that weighs each pixel of a row by how much liquid it shows, so the board's pixels
    // add no noise.
    let Some(&(red_top, red_bottom)) =
        runs_above(&row_red.iter().map(|r| r - base).collect::<Vec<_>>(), 0.3 * peak).iter().max_by_key(|(a, b)| b - a)
    else {
        return none;
    };
    let bulb_rows = (2.0 * BULB_R_M * span_px / (TUBE_TOP_M - TUBE_BOTTOM_M)).ceil() as usize + 1;
    let column_end = red_bottom.saturating_sub(bulb_rows).max(red_top + 1).min(h - 1);
    let mut column_rows: Vec<f32> = row_red[red_top..=column_end].iter().map(|r| r - base).collect();
    let level = quantile(&mut column_rows, 0.5).max(1e-3);
    let share: Vec<f32> = row_red.iter().map(|r| (r - base) / level).collect();
    let smoothed: Vec<f32> =
        (0..h).map(|y| (y.saturating_sub(1)..=(y + 1).min(h - 1)).map(|k| share[k]).sum::<f32>() / 3.0).collect();
    let Some(&(first, _)) = runs_above(&smoothed, 0.5).iter().max_by_key(|(a, b)| b - a) else { return none };
    let band: Vec<usize> = cols(-4, 4).collect();
    let (m0, m1) = ((red_top + 1).min(column_end), column_end);
    let profile: Vec<f32> = band
        .iter()
        .map(|&x| (m0..=m1).map(|y| redness_linear(planes.at(x, y))).sum::<f32>() / (m1 - m0 + 1) as f32)
        .map(|p| p.max(0.0))
        .collect();
    let norm: f32 = profile.iter().map(|p| p * p).sum::<f32>().max(1e-6);
    let matched = |y: usize| -> f32 {
        band.iter()
            .zip(&profile)
            .map(|(&x, p)| p * (redness_linear(planes.at(x, y)) - base / band.len() as f32))
            .sum::<f32>()
            / norm
    };
    let (t0, t1) = (first.saturating_sub(3), (first + 3).min(h - 1));
    let y_top = t0 as f32 + (t0..=t1).map(|y| 1.0 - matched(y)).sum::<f32>();

    // 4. The reading.
    let reading_c = SCALE_LOW_C + (SCALE_HIGH_C - SCALE_LOW_C) * (y_lo - y_top) / span_px;
    let plausible = (SCALE_LOW_C - 1.0..=SCALE_HIGH_C + 1.0).contains(&reading_c);
    let confidence = if plausible { (blue_peak / 1.0).min(1.0) * (level / 0.6).min(1.0) } else { 0.1 };
    ThermometerReading { reading_c: reading_c.clamp(SCALE_LOW_C, SCALE_HIGH_C), confidence }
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
