//! The rerun recording stream and what is logged on it.

use std::path::PathBuf;
use std::time::Duration;

use rapier2d::math::Vector;
use rerun::components::{Colormap, ImageFormat};
use rerun::{ChannelDatatype, ColorModel, RecordingStream, RecordingStreamBuilder};

use crate::geometry::Pose;
use crate::localisation::{Estimate, Particle};
use crate::map::Map;
use crate::scenario::ObjectSpec;
use crate::sim::Scan;

use super::{EventLevel, LogError};

/// Entity paths, hierarchical: `world/...` in the map frame (metres, z up).
pub mod paths {
    /// The map frame's coordinate convention.
    pub const WORLD: &str = "world";
    /// The occupancy grid (static).
    pub const MAP_GRID: &str = "world/map/grid";
    /// Wall rectangles as used by physics (static).
    pub const MAP_WALLS: &str = "world/map/walls";
    /// Boxes the map does not show (static).
    pub const OBSTACLES: &str = "world/obstacles";
    /// The robot's true pose (a transform; children are in the robot frame).
    pub const ROBOT: &str = "world/robot";
    /// The robot's body (static, robot frame).
    pub const ROBOT_BODY: &str = "world/robot/body";
    /// Lidar returns in the map frame, placed by the estimate at the scan's time: a bad estimate
    /// shows as scans that miss the walls. (In the estimate's frame a scan would be drawn under
    /// the estimate of the time cursor, which moves on five times a second while the scan stays
    /// for one.)
    pub const LIDAR: &str = "world/lidar";
    /// Where the robot has been on the current leg.
    pub const TRAIL: &str = "world/trail";
    /// Where wheel odometry thinks the robot is (a transform, like the robot's).
    pub const ODOMETRY: &str = "world/odometry";
    /// The odometry estimate's heading arrow (static, odometry frame).
    pub const ODOMETRY_ARROW: &str = "world/odometry/heading";
    /// Where the robot believes it is: the localiser's estimate (a transform, like the robot's).
    pub const ESTIMATE: &str = "world/estimate";
    /// The estimate's heading arrow (static, estimate frame).
    pub const ESTIMATE_ARROW: &str = "world/estimate/heading";
    /// The estimate's 2σ position ellipse at each filter update (map frame).
    pub const COVARIANCE: &str = "world/localisation/covariance";
    /// A subsample of the particles at each filter update (map frame).
    pub const PARTICLES: &str = "world/localisation/particles";
    /// The planned path.
    pub const PATH: &str = "world/nav/path";
    /// Household objects, one child per object (static).
    pub const OBJECTS: &str = "world/objects";
    /// The dock (static).
    pub const DOCK: &str = "world/dock";
    /// Patrol and navigation events as a text log.
    pub const EVENTS: &str = "events";
    /// Outdoor weather time series: `…/temperature_c`, `humidity_pct`, `wind_mps`, `rain_mm`.
    pub const OUTDOOR: &str = "household/outdoor";
    /// Indoor climate time series: `…/temperature_c`, `humidity_pct`.
    pub const INDOOR: &str = "household/indoor";
    /// Each object's state as a number, one child per object: door openness 0 / 0.5 / 1,
    /// switch 0 off / 1 on, thermometer reading \[°C\].
    pub const OBJECT_STATES: &str = "household/objects";
    /// The occupant's comfort: the share of the day's samples so far (one every few minutes
    /// while they are home) at which their habit found the home agreeable (ground truth, for
    /// inspection).
    pub const COMFORT: &str = "household/comfort";
    /// The occupant's position (a transform; ground truth).
    pub const OCCUPANT: &str = "world/occupant";
    /// The occupant's body while they are home (occupant frame).
    pub const OCCUPANT_BODY: &str = "world/occupant/body";
    /// The path of the occupant's current walk.
    pub const OCCUPANT_PATH: &str = "world/occupant_path";
    /// What the camera saw, one child per object: `…/<name>/patch` (the image) and `…/<name>`
    /// (the reading and the truth, as text).
    pub const PERCEPTION: &str = "perception";
    /// The learned habit: `…/weights` (ω as a bar chart), `…/clusters` and `…/basis` (text),
    /// `…/margin` (t).
    pub const HABIT: &str = "habit";
    /// The experiment's curves, `…/<habit>/<objects>/<split>/<r_a|r_d>` (a series per method) on the
    /// `days_observed` timeline, and `…/claims` (a table).
    pub const EXPERIMENT: &str = "experiment";
}

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RecordingTarget {
    /// An `.rrd` file.
    File(PathBuf),
    /// A viewer spawned for this run.
    Spawn,
    /// A running viewer at a gRPC address (`rerun+http://127.0.0.1:9876/proxy`).
    Connect(String),
}

impl std::fmt::Display for RecordingTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::File(path) => write!(f, "{}", path.display()),
            Self::Spawn => write!(f, "(spawned viewer)"),
            Self::Connect(url) => write!(f, "{url}"),
        }
    }
}

/// Height of the lidar plane above the floor in the 3-D view \[m\].
const LIDAR_HEIGHT_M: f32 = 0.17;

/// The most particles a filter update puts on the recording.
const PARTICLES_LOGGED: usize = 100;

/// The open recording.
pub struct Recorder {
    pub(super) stream: RecordingStream,
    target: String,
    live: bool,
}

impl Recorder {
    /// Opens a recording for scenario `name` run with `seed`, its world in the map frame.
    pub fn open(target: &RecordingTarget, name: &str, seed: u64) -> Result<Self, LogError> {
        let recorder = Self::open_for("habitbot", target, name, seed)?;
        recorder.log_static(paths::WORLD, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        Ok(recorder)
    }

    /// Opens an empty recording of application `app`: the viewer keeps one layout per
    /// application, so a kind of recording with other entities (an experiment's curves) gets
    /// its own.
    pub fn open_for(app: &'static str, target: &RecordingTarget, name: &str, seed: u64) -> Result<Self, LogError> {
        let target_text = target.to_string();
        let fail =
            |e: &dyn std::fmt::Display| LogError::Recording { target: target_text.clone(), message: e.to_string() };
        // Batches flush only when the run says so (every 6 simulated hours to a file, after every
        // patrol to a viewer, and at the end), never on wall-clock ticks or byte counts, so chunk
        // boundaries are the same on every run.
        let batcher = rerun::log::ChunkBatcherConfig {
            flush_tick: Duration::MAX,
            flush_num_bytes: u64::MAX,
            flush_num_rows: u64::MAX,
            ..rerun::log::ChunkBatcherConfig::DEFAULT
        };
        let builder = RecordingStreamBuilder::new(app)
            .recording_id(format!("{name}-seed-{seed}"))
            .recording_name(format!("{name} (seed {seed})"))
            .recording_started(rerun::components::Timestamp(rerun::datatypes::TimeInt(0)))
            .batcher_config(batcher);
        let stream = match target {
            RecordingTarget::File(path) => {
                if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
                    std::fs::create_dir_all(parent).map_err(|e| fail(&e))?;
                }
                builder.save(path).map_err(|e| fail(&e))?
            }
            RecordingTarget::Spawn => builder.spawn().map_err(|e| fail(&e))?,
            RecordingTarget::Connect(url) => builder.connect_grpc_opts(url.clone()).map_err(|e| fail(&e))?,
        };
        stream.set_log_time_enabled(false);
        Ok(Self { stream, target: target_text, live: !matches!(target, RecordingTarget::File(_)) })
    }

    /// Whether a viewer is being streamed to (rather than a file written).
    pub fn is_live(&self) -> bool {
        self.live
    }

    pub(super) fn fail(&self, e: impl std::fmt::Display) -> LogError {
        LogError::Recording { target: self.target.clone(), message: e.to_string() }
    }

    pub(super) fn log(&self, path: &str, what: &impl rerun::AsComponents) -> Result<(), LogError> {
        self.stream.log(path, what).map_err(|e| self.fail(e))
    }

    fn log_static(&self, path: &str, what: &impl rerun::AsComponents) -> Result<(), LogError> {
        self.stream.log_static(path, what).map_err(|e| self.fail(e))
    }

    /// Sets the `sim_time` of what is logged next \[s\].
    pub fn set_time(&self, sim_secs: f64) {
        self.stream.set_duration_secs("sim_time", sim_secs);
    }

    /// The map as an occupancy grid in the world and its walls as physics sees them (static).
    pub fn log_map(&self, map: &Map) -> Result<(), LogError> {
        let grid = &map.grid;
        // ROS convention, as GridMap expects: −1 → 255 (unknown), 0..100 occupancy, row 0 at the origin.
        let data: Vec<u8> = grid.values().iter().map(|&v| v as u8).collect();
        let format = ImageFormat::from_color_model([grid.width(), grid.height()], ColorModel::L, ChannelDatatype::U8);
        let origin = grid.origin_m();
        self.log_static(
            paths::MAP_GRID,
            &rerun::GridMap::new(data, format, grid.resolution_m())
                .with_translation([origin.x, origin.y, 0.0])
                .with_colormap(Colormap::RvizMap),
        )?;
        let (centres, half_sizes): (Vec<_>, Vec<_>) = map
            .walls
            .iter()
            .map(|rect| {
                let c = rect.center_m(grid);
                let h = rect.half_extents_m(grid);
                ([c.x, c.y, 0.25], [h.x, h.y, 0.25])
            })
            .unzip();
        self.log_static(
            paths::MAP_WALLS,
            &rerun::Boxes3D::from_centers_and_half_sizes(centres, half_sizes)
                .with_colors([rerun::Color::from_rgb(120, 120, 130)])
                .with_fill_mode(rerun::components::FillMode::Solid),
        )
    }

    /// Boxes the map does not show (static).
    pub fn log_obstacles(&self, boxes: &[(Pose, Vector)]) -> Result<(), LogError> {
        if boxes.is_empty() {
            return Ok(());
        }
        let centres: Vec<_> = boxes.iter().map(|(p, _)| [p.x, p.y, 0.2]).collect();
        let half_sizes: Vec<_> = boxes.iter().map(|(_, h)| [h.x, h.y, 0.2]).collect();
        let rotations: Vec<_> = boxes
            .iter()
            .map(|(p, _)| rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(p.yaw_rad)))
            .collect();
        self.log_static(
            paths::OBSTACLES,
            &rerun::Boxes3D::from_centers_and_half_sizes(centres, half_sizes)
                .with_rotation_axis_angles(rotations)
                .with_colors([rerun::Color::from_rgb(200, 120, 40)])
                .with_fill_mode(rerun::components::FillMode::Solid),
        )
    }

    /// Objects with their names and viewing poses, the dock, and the robot's body (static).
    pub fn log_layout(&self, objects: &[ObjectSpec], dock: Pose, robot_radius_m: f32) -> Result<(), LogError> {
        for object in objects {
            let pose = object.pose.pose();
            let view = object.view.pose();
            let path = format!("{}/{}", paths::OBJECTS, object.name);
            self.log_static(
                &path,
                &rerun::Points3D::new([[pose.x, pose.y, 0.5]])
                    .with_labels([format!("{} ({:?})", object.name, object.kind)])
                    .with_radii([0.08])
                    .with_colors([rerun::Color::from_rgb(230, 80, 60)]),
            )?;
            self.log_static(&format!("{path}/view"), &pose_arrow(view, 0.3, [60, 160, 230]))?;
        }
        self.log_static(paths::DOCK, &pose_arrow(dock, 0.3, [80, 200, 120]).with_labels(["dock"]))?;
        self.log_static(
            paths::ROBOT_BODY,
            &rerun::Ellipsoids3D::from_half_sizes([[robot_radius_m, robot_radius_m, 0.07]])
                .with_centers([[0.0, 0.0, 0.07]])
                .with_colors([rerun::Color::from_rgb(40, 40, 40)])
                .with_fill_mode(rerun::components::FillMode::Solid),
        )?;
        self.log_static(
            &format!("{}/heading", paths::ROBOT),
            &rerun::Arrows3D::from_vectors([[robot_radius_m * 1.5, 0.0, 0.0]]).with_origins([[0.0, 0.0, 0.15]]),
        )?;
        self.log_static(
            paths::LIDAR,
            &rerun::Points3D::update_fields().with_radii([0.02]).with_colors([rerun::Color::from_rgb(240, 40, 40)]),
        )?;
        self.log_static(
            paths::ODOMETRY_ARROW,
            &rerun::Arrows3D::from_vectors([[0.2, 0.0, 0.0]])
                .with_origins([[0.0, 0.0, 0.05]])
                .with_colors([rerun::Color::from_rgb(200, 80, 200)]),
        )?;
        self.log_static(
            paths::ESTIMATE_ARROW,
            &rerun::Arrows3D::from_vectors([[0.25, 0.0, 0.0]])
                .with_origins([[0.0, 0.0, 0.1]])
                .with_colors([rerun::Color::from_rgb(40, 170, 230)]),
        )
    }

    /// The localiser's state at a filter update: the estimate's 2σ position ellipse and up to
    /// `PARTICLES_LOGGED` of its particles (every k-th), in the map frame.
    pub fn log_localisation(&self, estimate: &Estimate, particles: &[Particle]) -> Result<(), LogError> {
        let c = &estimate.covariance;
        // The ellipse's axes: the eigen-decomposition of the 2 × 2 position covariance.
        let (a, b, d) = (c[0][0], c[0][1], c[1][1]);
        let mean = (a + d) / 2.0;
        let spread = (((a - d) / 2.0).powi(2) + b * b).sqrt();
        let (major, minor) = ((mean + spread).max(0.0).sqrt() * 2.0, (mean - spread).max(0.0).sqrt() * 2.0);
        let angle = 0.5 * (2.0 * b).atan2(a - d);
        let (sa, ca) = angle.sin_cos();
        let ellipse: Vec<[f32; 3]> = (0..=36)
            .map(|k| {
                let t = k as f32 * std::f32::consts::TAU / 36.0;
                let (u, v) = (major * t.cos(), minor * t.sin());
                [estimate.pose.x + ca * u - sa * v, estimate.pose.y + sa * u + ca * v, 0.04]
            })
            .collect();
        self.log(
            paths::COVARIANCE,
            &rerun::LineStrips3D::new([ellipse]).with_colors([rerun::Color::from_rgb(40, 170, 230)]).with_radii([0.01]),
        )?;
        let every = particles.len().div_ceil(PARTICLES_LOGGED).max(1);
        let points: Vec<[f32; 3]> = particles.iter().step_by(every).map(|p| [p.pose.x, p.pose.y, 0.03]).collect();
        self.log(
            paths::PARTICLES,
            &rerun::Points3D::new(points).with_radii([0.012]).with_colors([rerun::Color::from_rgb(250, 170, 30)]),
        )
    }

    /// The robot's true pose.
    pub fn log_robot_pose(&self, pose: Pose) -> Result<(), LogError> {
        self.log(
            paths::ROBOT,
            &rerun::Transform3D::from_translation_rotation(
                [pose.x, pose.y, 0.0],
                rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(pose.yaw_rad)),
            ),
        )
    }

    /// A stretch of poses of one entity at once, as columns: one chunk instead of a log call
    /// per pose (`path` is [`paths::ROBOT`] or [`paths::ODOMETRY`]).
    pub fn log_pose_track(&self, path: &str, times_secs: &[f64], poses: &[Pose]) -> Result<(), LogError> {
        if times_secs.is_empty() {
            return Ok(());
        }
        let time = rerun::TimeColumn::new_duration_secs("sim_time", times_secs.iter().copied());
        let transforms = rerun::Transform3D::update_fields()
            .with_many_translation(poses.iter().map(|p| [p.x, p.y, 0.0]))
            .with_many_rotation_axis_angle(
                poses
                    .iter()
                    .map(|p| rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(p.yaw_rad))),
            )
            .columns_of_unit_batches()
            .map_err(|e| self.fail(e))?;
        self.stream.send_columns(path, [time], transforms).map_err(|e| self.fail(e))
    }

    /// The trail of the current leg.
    pub fn log_trail(&self, trail: &[Vector]) -> Result<(), LogError> {
        let strip: Vec<[f32; 3]> = trail.iter().map(|p| [p.x, p.y, 0.02]).collect();
        self.log(
            paths::TRAIL,
            &rerun::LineStrips3D::new([strip]).with_colors([rerun::Color::from_rgb(90, 90, 220)]).with_radii([0.015]),
        )
    }

    /// Lidar scans at once, as columns: `points` holds every scan's returns one after another,
    /// `lengths` how many belong to each scan.
    pub fn log_scan_track(&self, times_secs: &[f64], points: &[[f32; 3]], lengths: &[usize]) -> Result<(), LogError> {
        if times_secs.is_empty() {
            return Ok(());
        }
        let time = rerun::TimeColumn::new_duration_secs("sim_time", times_secs.iter().copied());
        let columns = rerun::Points3D::update_fields()
            .with_positions(points.iter().copied())
            .columns(lengths.iter().copied())
            .map_err(|e| self.fail(e))?;
        self.stream.send_columns(paths::LIDAR, [time], columns).map_err(|e| self.fail(e))
    }

    /// A scan's returns in the map frame from the scan's pose, at the lidar's height, for
    /// [`Self::log_scan_track`]; beams that returned nothing are left out.
    pub fn scan_points(scan: &Scan) -> impl Iterator<Item = [f32; 3]> + '_ {
        scan.returns_world().map(|(_, _, p)| [p.x, p.y, LIDAR_HEIGHT_M])
    }

    /// The planned path.
    pub fn log_path(&self, path: &[Vector]) -> Result<(), LogError> {
        let strip: Vec<[f32; 3]> = path.iter().map(|p| [p.x, p.y, 0.03]).collect();
        self.log(
            paths::PATH,
            &rerun::LineStrips3D::new([strip]).with_colors([rerun::Color::from_rgb(40, 200, 80)]).with_radii([0.02]),
        )
    }

    /// A patrol or navigation event.
    pub fn log_event(&self, level: EventLevel, text: &str) -> Result<(), LogError> {
        let level = match level {
            EventLevel::Info => rerun::TextLogLevel::INFO,
            EventLevel::Warning => rerun::TextLogLevel::WARN,
        };
        self.log(paths::EVENTS, &rerun::TextLog::new(text).with_level(level))
    }

    /// Cuts the chunks logged so far and hands them to the writer without waiting for it
    /// (a deterministic chunk boundary; the writer works on another thread).
    pub fn cut(&self) -> Result<(), LogError> {
        self.stream.flush_async().map_err(|e| self.fail(e))
    }

    /// Writes everything logged so far and waits until it is on disk.
    pub fn flush(&self) -> Result<(), LogError> {
        self.stream.flush_blocking().map_err(|e| self.fail(e))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Drop finalises the file (footer included); flushing first surfaces nothing on error
        // because there is no one left to tell.
        let _ = self.stream.flush_blocking();
        self.stream.disconnect();
    }
}

/// An arrow from a pose along its heading.
fn pose_arrow(pose: Pose, length_m: f32, rgb: [u8; 3]) -> rerun::Arrows3D {
    let h = pose.heading() * length_m;
    rerun::Arrows3D::from_vectors([[h.x, h.y, 0.0]])
        .with_origins([[pose.x, pose.y, 0.05]])
        .with_colors([rerun::Color::from_rgb(rgb[0], rgb[1], rgb[2])])
}
