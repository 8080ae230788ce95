//! The layouts the recordings open with: rerun blueprints sent from Rust and stored in the
//! `.rrd` beside the recording, so a viewer that opens the file gets them. Without one
//! (`--no-blueprint`) the viewer lays the entities out by itself.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel,
    Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimeSeriesView, Vertical,
};

use rerun::RecordingStreamBuilder;
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
use rerun::external::re_sdk_types::blueprint::components::Eye3DKind;
use rerun::log::LogMsg;

use super::LogError;
use super::recorder::{Recorder, paths};

impl Recorder {
    /// Sends the layout of a patrol or the demo in a home with `objects`: the home in 3-D over
    /// the event log; beside them the camera's patch of each object and the readings, the time
    /// series (weather, indoor climate, comfort, object states) and the learned habit.
    ///
    /// The home is seen from above, `extent_m` (the map's lower-left and upper-right corners)
    /// filling the view.
    pub fn send_patrol_blueprint(&self, objects: &[String], extent_m: [[f32; 2]; 2]) -> Result<(), LogError> {
        let home: ContainerLike = Spatial3DView::new("Home").with_origin(paths::WORLD).into();
        let eye_path = match &home {
            ContainerLike::View(view) => Some(format!("{}/EyeControls3D", view.blueprint_path())),
            _ => None,
        };
        let blueprint = patrol_layout(home, objects);
        let [[x0, y0], [x1, y1]] = extent_m;
        let centre = [(x0 + x1) / 2.0, (y0 + y1) / 2.0];
        // Straight down, from where the map fills the view: rerun's default eye sees 55° up the
        // screen, and the view is about 1.6 times as wide as it is high. A little behind, so that
        // the map's y axis points up the screen.
        let fill = ((x1 - x0) / 1.6).max(y1 - y0);
        let height = 1.1 * fill / (2.0 * 27.5_f32.to_radians().tan());
        let eye = EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position([centre[0], centre[1] - 0.01 * fill, height])
            .with_look_target([centre[0], centre[1], 0.0])
            .with_eye_up([0.0, 0.0, 1.0]);
        match eye_path {
            Some(path) => self.send_with_property(&blueprint, &path, &eye),
            None => self.send(blueprint),
        }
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

    /// Sends `blueprint` with a view property rerun's Rust API does not set (0.36.3 has no eye
    /// for a 3-D view): the blueprint goes to a stream in memory first, the property is logged
    /// into the same blueprint store at `path`, and both go to the recording as one blueprint.
    fn send_with_property(
        &self,
        blueprint: &Blueprint,
        path: &str,
        property: &impl rerun::AsComponents,
    ) -> Result<(), LogError> {
        let fail = |e: &dyn std::fmt::Display| self.fail(e);
        let app = self.stream.store_info().map_or_else(|| "habitbot".into(), |info| info.application_id().clone());
        let (memory, storage) = RecordingStreamBuilder::new(app.clone()).memory().map_err(|e| fail(&e))?;
        blueprint.send(&memory, BlueprintActivation::default()).map_err(|e| fail(&e))?;
        memory.flush_blocking().map_err(|e| fail(&e))?;
        let messages = storage.take();
        let Some(activation) = messages.iter().find_map(|m| match m {
            LogMsg::BlueprintActivationCommand(command) => Some(command.clone()),
            _ => None,
        }) else {
            return Err(fail(&"the blueprint sent no activation"));
        };
        let store = activation.blueprint_id.clone();
        let (extra, extra_storage) = RecordingStreamBuilder::new(app)
            .recording_id(store.recording_id().clone())
            .blueprint()
            .memory()
            .map_err(|e| fail(&e))?;
        extra.set_time_sequence("blueprint", 0);
        extra.log(path, property).map_err(|e| fail(&e))?;
        extra.flush_blocking().map_err(|e| fail(&e))?;
        let blueprint_messages = messages
            .into_iter()
            .filter(|m| m.store_id() == &store && !matches!(m, LogMsg::BlueprintActivationCommand(_)));
        let property_messages = extra_storage.take().into_iter().filter(|m| matches!(m, LogMsg::ArrowMsg(..)));
        self.stream.send_blueprint(blueprint_messages.chain(property_messages).collect(), activation);
        Ok(())
    }
}

fn patrol_layout(home: ContainerLike, objects: &[String]) -> Blueprint {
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
        TimeSeriesView::new("Comfort").with_origin(paths::COMFORT).into(),
        TimeSeriesView::new("Object states").with_origin(paths::OBJECT_STATES).into(),
    ]);
    let habit = Tabs::new([
        BarChartView::new("Habit weights").with_origin(format!("{}/weights", paths::HABIT)).into(),
        TimeSeriesView::new("Margin").with_origin(format!("{}/margin", paths::HABIT)).into(),
        TextDocumentView::new("Clusters").with_origin(format!("{}/clusters", paths::HABIT)).into(),
        TextDocumentView::new("Basis").with_origin(format!("{}/basis", paths::HABIT)).into(),
    ]);
    // The side panels start folded, leaving the window to the views.
    Blueprint::new(
        Horizontal::new([
            Vertical::new([home, events.into()]).with_row_shares([3.0, 1.0]).into(),
            Vertical::new([camera.into(), series.into(), habit.into()]).into(),
        ])
        .with_column_shares([1.0, 1.0]),
    )
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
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
