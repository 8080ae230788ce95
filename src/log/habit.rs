//! The learned habit on the recording: ω as a bar chart (one bar per basis function, in the
//! order `habit/basis` lists them), the clusters, and the margin.

use crate::habits::LearnReport;

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// A learning result at the current time.
    pub fn log_learned(&self, report: &LearnReport) -> Result<(), LogError> {
        let base = paths::HABIT;
        if !report.weights.is_empty() {
            self.log(&format!("{base}/weights"), &rerun::BarChart::new(report.weights.clone()))?;
            self.log(&format!("{base}/margin"), &rerun::Scalars::single(report.margin))?;
        }
        let mut clusters = String::from("| cluster | kind | bin edges |\n|---|---|---|\n");
        for c in &report.clusters {
            let edges: Vec<String> = c.edges.iter().map(|e| format!("{e:.2}")).collect();
            clusters.push_str(&format!("| {} | {} | {} |\n", c.name, c.kind, edges.join(", ")));
        }
        let s = &report.samples;
        clusters.push_str(&format!(
            "\n{} footprints, {} agreeable samples; {} kept, {} dropped as irregular. Margin t = {:.4}{}, {}.\n",
            s.footprints,
            s.agreeable,
            s.kept,
            s.dropped,
            report.margin,
            if report.soft_margin { " (soft margin: not separable)" } else { "" },
            report.status
        ));
        self.log(&format!("{base}/clusters"), &rerun::TextDocument::from_markdown(clusters))?;
        let basis: Vec<String> = report
            .basis
            .iter()
            .zip(&report.weights)
            .enumerate()
            .map(|(i, (b, w))| format!("{i}: {w:+.4}  {b}"))
            .collect();
        self.log(&format!("{base}/basis"), &rerun::TextDocument::new(basis.join("\n")))
    }
}
