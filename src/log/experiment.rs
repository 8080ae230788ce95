//! The experiment on a recording: its curves as time series over the `days_observed` timeline,
//! one plot each — `experiment/<habit>/<objects>/<split>/<r_a|r_d|balanced_a>`, every method's mean over
//! the seeds a line in its colour (the intervals are in summary.csv and the figures) — and the
//! claims as a table.

use std::collections::BTreeMap;

use crate::eval::{ClaimRow, SummaryRow, Variant};

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// The experiment's summary and claims, and (if `blueprint`) the layout that shows them.
    pub fn log_experiment(&self, summary: &[SummaryRow], claims: &[ClaimRow], blueprint: bool) -> Result<(), LogError> {
        let base = paths::EXPERIMENT;
        // Per plot and day, each method's mean r_A, r_D and balanced accuracy.
        let mut plots: BTreeMap<(String, usize), Vec<[f64; 3]>> = BTreeMap::new();
        for row in summary {
            let m = row.method.index();
            let group = format!("{base}/{}/{}/{}", row.habit, row.objects, row.split);
            let slots = plots.entry((group, row.days)).or_insert_with(|| vec![[f64::NAN; 3]; Variant::ALL.len()]);
            slots[m] = [row.r_a, row.r_d, row.balanced_a];
        }
        // Each row is cut into a chunk of its own: the batcher flushes what is pending in an
        // order of its own choosing, which made two recordings of the same curves differ.
        let mut styled = std::collections::BTreeSet::new();
        for ((group, days), slots) in &plots {
            self.stream.set_time_sequence("days_observed", *days as i64);
            for (k, metric) in ["r_a", "r_d", "balanced_a"].into_iter().enumerate() {
                let path = format!("{group}/{metric}");
                if styled.insert(path.clone()) {
                    self.stream.log_static(path.as_str(), &series_style()).map_err(|e| self.fail(e))?;
                    self.cut()?;
                }
                // One series per method, in `series_style`'s order; a value no seed had (r_D
                // without decision points, a method missing) is NaN, a gap in the line.
                let values: Vec<f64> = slots.iter().map(|slot| slot[k]).collect();
                self.log(&path, &rerun::Scalars::new(values))?;
                self.cut()?;
            }
        }
        self.stream
            .log_static(format!("{base}/claims"), &rerun::TextDocument::from_markdown(claims_table(claims)))
            .map_err(|e| self.fail(e))?;
        if blueprint {
            self.send_experiment_blueprint(&styled.into_iter().collect::<Vec<_>>())?;
        }
        Ok(())
    }
}

/// Each method's line in its colour, in [`Variant::ALL`]'s order.
fn series_style() -> rerun::SeriesLines {
    rerun::SeriesLines::new()
        .with_names(Variant::ALL.map(|v| v.name().to_string()))
        .with_colors(Variant::ALL.map(|v| {
            let [r, g, b] = v.colour();
            [r, g, b, 255]
        }))
        .with_widths(Variant::ALL.map(|_| 2.0f32))
}

/// The claims as a Markdown table.
fn claims_table(claims: &[ClaimRow]) -> String {
    let mut table = String::from(
        "| habit | objects | vs | days | seeds | r_A seen cues (IRL − baseline) | | r_D new cues (IRL − baseline) | |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for c in claims {
        table.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:+.3} ± {:.3} | {} | {:+.3} ± {:.3} | {} |\n",
            c.habit,
            c.objects,
            c.baseline,
            c.days,
            c.seeds,
            c.same_weather_r_a_diff.0,
            c.same_weather_r_a_diff.1,
            c.r_a_on_seen_cues,
            c.new_cues_r_d_diff.0,
            c.new_cues_r_d_diff.1,
            c.r_d_on_new_cues
        ));
    }
    table
}
