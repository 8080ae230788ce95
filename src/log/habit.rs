//! The learned habit on the recording: ω as a bar chart (one bar per basis function, in the
//! order `habit/basis` lists them), the clusters, and the margin.

use crate::habits::LearnReport;

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// A learning result at the current time.
    pub fn log_learned(&self, report: &LearnReport) -> Result<(), LogError> {
        let base = paths::HABIT;
        let irl = report.irl();
        if let Some(irl) = irl.filter(|irl| !irl.weights.is_empty()) {
            self.log(&format!("{base}/weights"), &rerun::BarChart::new(irl.weights.clone()))?;
            self.log(&format!("{base}/margin"), &rerun::Scalars::single(irl.margin))?;
        }
        let mut clusters = String::from("| cluster | kind | bin edges |\n|---|---|---|\n");
        for c in &report.clusters {
            let edges: Vec<String> = c.edges.iter().map(|e| format!("{e:.2}")).collect();
            clusters.push_str(&format!("| {} | {} | {} |\n", c.name, c.kind, edges.join(", ")));
        }
        let s = &report.samples;
        let fitted = match irl {
            Some(irl) => format!(
                "Margin t = {:.4}{}, {}",
                irl.margin,
                if irl.soft_margin { " (soft margin: not separable)" } else { "" },
                irl.status
            ),
            None => report.fitted(),
        };
        clusters.push_str(&format!(
            "\n{} footprints, {} agreeable samples; {} kept, {} dropped as irregular. {fitted}.\n",
            s.footprints, s.agreeable, s.kept, s.dropped,
        ));
        self.log(&format!("{base}/clusters"), &rerun::TextDocument::from_markdown(clusters))?;
        let Some(irl) = irl else { return Ok(()) };
        let basis: Vec<String> =
            irl.basis.iter().zip(&irl.weights).enumerate().map(|(i, (b, w))| format!("{i}: {w:+.4}  {b}")).collect();
        self.log(&format!("{base}/basis"), &rerun::TextDocument::new(basis.join("\n")))
    }
}
