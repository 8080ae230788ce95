//! The experiment's curves as PNGs (plotters): r_A and r_D against the days observed, one line
//! per method with its 95 % interval as error bars, one figure per habit, object set and split.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use super::statistics::{Split, SummaryRow, Variant};

/// A figure that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot draw: {problem}", path.display())]
pub struct PlotError {
    /// The figure's file.
    pub path: PathBuf,
    /// What went wrong, as plotters says it.
    pub problem: String,
}

/// The font the figures are lettered in, shipped with the project (assets/fonts, its licence
/// beside it), so that no system font is needed.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// The methods the figures draw — the paper's comparison, the supervised peer and, as a
/// reference, the oracle on the perceived home (the recording has the ablations too).
const FIGURE_METHODS: [Variant; 5] = [
    Variant::Irl,
    Variant::BaselineExact,
    Variant::BaselineNearest,
    Variant::DecisionTree,
    Variant::AnalysisOraclePerceived,
];

/// Registers the shipped font once.
fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are the shipped font; a failure would leave the figures without text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The demo's figure: the occupant's comfort on each day, one line per robot (none, baseline,
/// IRL), the day the robots start acting marked.
pub fn plot_comfort(series: &[(&str, Vec<Option<f64>>)], acting_from_day: usize, path: &Path) -> Result<(), PlotError> {
    register_font();
    draw_comfort(series, acting_from_day, path)
        .map_err(|e| PlotError { path: path.to_path_buf(), problem: e.to_string() })
}

fn draw_comfort(
    series: &[(&str, Vec<Option<f64>>)],
    acting_from_day: usize,
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (900, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let days = series.iter().map(|(_, v)| v.len()).max().unwrap_or(1).max(2);
    let mut chart = ChartBuilder::on(&root)
        .caption("the occupant's comfort: share of their time at home in agreeable states", ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.5f64..days as f64 + 0.5, 0.5f64..1.0)?;
    chart.configure_mesh().x_desc("day").x_labels(days).y_labels(6).draw()?;
    let start = acting_from_day as f64 + 0.5;
    chart.draw_series(std::iter::once(PathElement::new(vec![(start, 0.5), (start, 1.0)], BLACK.mix(0.5))))?;
    let colours = [RGBColor(120, 120, 120), RGBColor(40, 90, 200), RGBColor(200, 40, 40)];
    for ((name, values), colour) in series.iter().zip(colours) {
        let points: Vec<(f64, f64)> =
            values.iter().enumerate().filter_map(|(d, v)| v.map(|v| (d as f64 + 1.0, v))).collect();
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}

/// Draws every figure of `summary` into `folder`; returns the files written.
pub fn plot_curves(summary: &[SummaryRow], folder: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_font();
    let mut keys: Vec<(String, String, Split)> =
        summary.iter().map(|r| (r.habit.clone(), r.objects.clone(), r.split)).collect();
    keys.sort();
    keys.dedup();
    let mut written = Vec::new();
    for (habit, objects, split) in keys {
        let path = folder.join(format!("curves_{habit}_{objects}_{split}.png"));
        let rows: Vec<&SummaryRow> =
            summary.iter().filter(|r| r.habit == habit && r.objects == objects && r.split == split).collect();
        draw(&rows, &format!("{habit}, {objects}, {split}"), &path)
            .map_err(|e| PlotError { path: path.clone(), problem: e.to_string() })?;
        written.push(path);
    }
    Ok(written)
}

/// The figures' panels: a title and the mean and interval each row gives.
type Panel = (&'static str, fn(&SummaryRow) -> (f64, f64));

const PANELS: [Panel; 3] = [
    ("r_A: states judged as the occupant would", |r| (r.r_a, r.r_a_ci95)),
    ("balanced accuracy of the judgement", |r| (r.balanced_a, r.balanced_a_ci95)),
    ("r_D: decisions made otherwise (lower is better)", |r| (r.r_d, r.r_d_ci95)),
];

/// One figure: r_A, balanced accuracy and r_D side by side; the r_D legend counts each method's
/// decisions at the last day observed.
fn draw(rows: &[&SummaryRow], title: &str, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1500, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 20))?;
    let days = rows.iter().map(|r| r.days).max().unwrap_or(1).max(2);
    let panels = root.split_evenly((1, PANELS.len()));
    for (k, (panel, (name, pick))) in panels.iter().zip(PANELS).enumerate() {
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(0.5f64..days as f64 + 0.5, 0.0f64..1.0)?;
        chart.configure_mesh().x_desc("days observed").x_labels(days).y_labels(6).draw()?;
        for method in FIGURE_METHODS {
            let [r, g, b] = method.colour();
            let colour = RGBColor(r, g, b);
            let points: Vec<(f64, f64, f64)> = rows
                .iter()
                .filter(|r| r.method == method)
                .map(|r| {
                    let (mean, ci) = pick(r);
                    (r.days as f64, mean, ci)
                })
                .collect();
            let last = rows.iter().filter(|r| r.method == method).max_by_key(|r| r.days);
            let label = match last {
                Some(r) if k == PANELS.len() - 1 => {
                    format!("{method}: {} of {} decisions right (day {})", r.decisions_right, r.decision_points, r.days)
                }
                _ => method.name().to_string(),
            };
            chart
                .draw_series(LineSeries::new(points.iter().map(|&(x, y, _)| (x, y)), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            chart.draw_series(points.iter().map(|&(x, y, ci)| {
                ErrorBar::new_vertical(x, (y - ci).max(0.0), y, (y + ci).min(1.0), colour.filled(), 6)
            }))?;
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    }
    root.present()?;
    Ok(())
}
