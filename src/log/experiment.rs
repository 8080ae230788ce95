//! The experiment on a recording: every curve of the figures as a time series over the
//! `days_observed` timeline — `experiment/<habit>/<objects>/<split>/<r_a|r_d>/<method>`, three
//! lines each (the mean and the ends of its 95 % interval) — and the claims as a table.

use crate::run::{ClaimRow, METHOD_COLOURS, SummaryRow};

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// The experiment's summary and claims.
    pub fn log_experiment(&self, summary: &[SummaryRow], claims: &[ClaimRow]) -> Result<(), LogError> {
        let base = paths::EXPERIMENT;
        let mut styled = std::collections::BTreeSet::new();
        for row in summary {
            self.stream.set_time_sequence("days_observed", row.days as i64);
            let group = format!("{base}/{}/{}/{}", row.habit, row.objects, row.split);
            for (metric, mean, ci) in [("r_a", row.r_a, row.r_a_ci95), ("r_d", row.r_d, row.r_d_ci95)] {
                // No decision point on any seed leaves r_D undefined: a gap, not a zero.
                if !mean.is_finite() {
                    continue;
                }
                let path = format!("{group}/{metric}/{}", row.method);
                if styled.insert(path.clone()) {
                    let rgb = METHOD_COLOURS.iter().find(|(m, _)| *m == row.method).map_or([90, 90, 90], |c| c.1);
                    let faint = [rgb[0], rgb[1], rgb[2], 110];
                    let style = rerun::SeriesLines::new()
                        .with_names([
                            row.method.clone(),
                            format!("{} 95 % low", row.method),
                            format!("{} 95 % high", row.method),
                        ])
                        .with_colors([[rgb[0], rgb[1], rgb[2], 255], faint, faint])
                        .with_widths([2.0, 1.0, 1.0]);
                    self.stream.log_static(path.as_str(), &style).map_err(|e| self.fail(e))?;
                }
                let ci = if ci.is_finite() { ci } else { 0.0 };
                self.log(&path, &rerun::Scalars::new([mean, mean - ci, mean + ci]))?;
            }
        }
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
        self.stream
            .log_static(format!("{base}/claims"), &rerun::TextDocument::from_markdown(table))
            .map_err(|e| self.fail(e))
    }
}
