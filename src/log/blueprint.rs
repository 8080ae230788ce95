//! The layouts the recordings open with: rerun blueprints sent from Rust and stored in the
//! `.rrd` beside the recording, so a viewer that opens the file gets them. Without one
//! (`--no-blueprint`) the viewer lays the entities out by itself.

use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Grid, Horizontal, Spatial2DView, Spatial3DView, Tabs,
    TextDocumentView, TextLogView, TimeSeriesView, Vertical,
};

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// Sends the layout of a patrol or the demo in a home with `objects`: the home in 3-D over
    /// the event log; beside them the camera's patch of each object and the readings, the time
    /// series (weather, indoor climate, object states) and the learned habit.
    pub fn send_patrol_blueprint(&self, objects: &[String]) -> Result<(), LogError> {
        self.send(patrol_layout(objects))
    }

    /// Sends the layout of an experiment whose curves are the entities `plots` (each
    /// `experiment/<habit>/<objects>/<split>/<metric>`): a tab per metric with its plots in a
    /// grid, and the claims.
    pub fn send_experiment_blueprint(&self, plots: &[String]) -> Result<(), LogError> {
        self.send(experiment_layout(plots))
    }

    fn send(&self, blueprint: Blueprint) -> Result<(), LogError> {
        blueprint.send(&self.stream, BlueprintActivation::default()).map_err(|e| self.fail(e))
    }
}

fn patrol_layout(objects: &[String]) -> Blueprint {
    let home = Spatial3DView::new("Home").with_origin(paths::WORLD);
    let events = TextLogView::new("Events").with_origin(paths::EVENTS);
    let patches: Vec<ContainerLike> = objects
        .iter()
        .map(|o| Spatial2DView::new(o.as_str()).with_origin(format!("{}/{o}/patch", paths::PERCEPTION)).into())
        .collect();
    let camera = Vertical::new([
        Grid::new(patches).with_name("Camera").into(),
        TextLogView::new("Readings").with_origin(paths::PERCEPTION).into(),
    ]);
    let series = Tabs::new([
        TimeSeriesView::new("Weather").with_origin(paths::OUTDOOR).into(),
        TimeSeriesView::new("Indoor climate").with_origin(paths::INDOOR).into(),
        TimeSeriesView::new("Object states").with_origin(paths::OBJECT_STATES).into(),
    ]);
    let habit = Tabs::new([
        BarChartView::new("Habit weights").with_origin(format!("{}/weights", paths::HABIT)).into(),
        TimeSeriesView::new("Margin").with_origin(format!("{}/margin", paths::HABIT)).into(),
        TextDocumentView::new("Clusters").with_origin(format!("{}/clusters", paths::HABIT)).into(),
        TextDocumentView::new("Basis").with_origin(format!("{}/basis", paths::HABIT)).into(),
    ]);
    Blueprint::new(
        Horizontal::new([
            Vertical::new([home.into(), events.into()]).with_row_shares([3.0, 1.0]).into(),
            Vertical::new([camera.into(), series.into(), habit.into()]).into(),
        ])
        .with_column_shares([3.0, 2.0]),
    )
}

fn experiment_layout(plots: &[String]) -> Blueprint {
    let mut tabs: Vec<ContainerLike> = Vec::new();
    for metric in ["r_a", "r_d", "balanced_a"] {
        let views: Vec<ContainerLike> = plots
            .iter()
            .filter(|p| p.rsplit('/').next() == Some(metric))
            .map(|p| {
                // The plot's name: habit / objects / split.
                let name = p.trim_start_matches(paths::EXPERIMENT).trim_matches('/');
                let name = name.strip_suffix(metric).unwrap_or(name).trim_end_matches('/');
                TimeSeriesView::new(name).with_origin(p.as_str()).into()
            })
            .collect();
        if !views.is_empty() {
            tabs.push(Grid::new(views).with_name(metric).into());
        }
    }
    tabs.push(TextDocumentView::new("Claims").with_origin(format!("{}/claims", paths::EXPERIMENT)).into());
    Blueprint::new(Tabs::new(tabs))
}
