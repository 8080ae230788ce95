//! What a patrol run reports: the JSON summary `habitbot patrol --summary` writes.

use serde::Serialize;

use crate::household::{Actor, Occupant, OccupantStats};
use crate::vocab::ObjectKind;

use super::truth::PerceptionSummary;

/// How many changes one actor made to one kind of object.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ObjectChanges {
    /// Who.
    pub actor: Actor,
    /// To what kind of object.
    pub kind: ObjectKind,
    /// How many changes.
    pub count: usize,
}

/// A viewpoint the robot could not reach on one patrol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissedVisit {
    /// Patrol number, from 0.
    pub patrol: usize,
    /// The object (or "dock").
    pub target: String,
    /// When the robot gave up \[s\].
    pub sim_time_secs: f64,
    /// Why, in words (`unreachable: no path: ...`, `stuck after 3 recoveries`).
    pub reason: String,
}

/// The summary of a patrol run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatrolSummary {
    /// Scenario name.
    pub scenario: String,
    /// The seed used.
    pub seed: u64,
    /// Simulated time covered \[s\].
    pub sim_seconds: f64,
    /// Simulated time in which physics ran (the rest was skipped while parked) \[s\].
    pub moving_sim_seconds: f64,
    /// Wall-clock time of the run \[s\] (with `localisation.mean_update_ms`, the only field that
    /// differs between identical runs).
    pub wall_seconds: f64,
    /// Patrols started.
    pub patrols: usize,
    /// Viewpoint visits scheduled (objects × patrols started).
    pub visits_planned: usize,
    /// Viewpoint visits reached.
    pub visits_reached: usize,
    /// Visits (and dock returns) that failed, with reasons.
    pub unreachable: Vec<MissedVisit>,
    /// Times the robot touched a wall.
    pub wall_contacts: u64,
    /// Least distance from the robot's centre to a wall \[m\].
    pub min_wall_clearance_m: f32,
    /// Distance driven \[m\].
    pub distance_m: f64,
    /// Physics steps.
    pub physics_steps: u64,
    /// Lidar rays cast.
    pub lidar_rays: u64,
    /// Paths planned (including re-plans).
    pub plans: u64,
    /// Re-plans because the path ahead was blocked.
    pub replans: u64,
    /// Recoveries from being stuck.
    pub recoveries: u64,
    /// Distance between odometry's estimate and the true pose at the end \[m\].
    pub odometry_error_m: f32,
    /// How well the robot knew where it was.
    pub localisation: super::LocalisationSummary,
    /// Where the robot truly was at the end (ground truth): x, y \[m\], heading \[°\].
    pub end_pose: [f32; 3],
    /// Object changes by actor and kind (ground truth, for scoring).
    pub object_changes: Vec<ObjectChanges>,
    /// Times the robot and the occupant touched.
    pub occupant_contacts: u64,
    /// Smallest gap between the robot's and the occupant's bodies while the robot moved \[m\]
    /// (none if they never shared the world).
    pub min_occupant_gap_m: Option<f32>,
    /// What the occupant did (ground truth, for scoring), if the home has one.
    pub occupant: Option<OccupantSummary>,
    /// How perception did, scored against the truth.
    pub perception: PerceptionSummary,
    /// The habit learned from the run's observations, if learning was asked for.
    pub habit: Option<HabitSummary>,
    /// What the robot did by itself on the learned habit, if it acted.
    pub actions: Option<crate::act::ActionSummary>,
    /// The occupant's comfort (ground truth, for scoring), if the home has an occupant.
    pub comfort: Option<ComfortSummary>,
    /// Whether the run was interrupted (Ctrl-C) before its end.
    pub interrupted: bool,
}

/// The share of the occupant's time at home spent in states their habit finds agreeable,
/// sampled every 5 minutes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComfortSummary {
    /// Over the whole run (none if they were never home).
    pub share: Option<f64>,
    /// Per simulated day: samples with the occupant home, and of them agreeable.
    pub by_day: Vec<(usize, usize)>,
}

impl ComfortSummary {
    /// The summary of a household's comfort samples.
    pub fn of(comfort: &crate::household::Comfort) -> Self {
        Self { share: comfort.share(0, comfort.by_day.len()), by_day: comfort.by_day.clone() }
    }

    /// The share over days `from_day..to_day` (none if they were never home then).
    pub fn share_of_days(&self, from_day: usize, to_day: usize) -> Option<f64> {
        crate::household::agreeable_share(&self.by_day, from_day, to_day)
    }
}

/// What learning made of a run's observations (the IRL model).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HabitSummary {
    /// Footprints, agreeable samples, kept and dropped.
    pub samples: crate::habits::report::SampleCounts,
    /// Clusters of state dimensions.
    pub clusters: usize,
    /// Basis functions.
    pub basis_functions: usize,
    /// The margin t.
    pub margin: f64,
    /// Whether the soft-margin form was needed.
    pub soft_margin: bool,
    /// The solver's status.
    pub status: String,
    /// Solve time \[s\].
    pub solve_secs: f64,
    /// Why nothing could be learned, if so.
    pub error: Option<String>,
}

impl HabitSummary {
    /// The summary of a learning result.
    pub fn of(result: &Result<crate::habits::LearnReport, crate::habits::LearnError>) -> Self {
        match result {
            Ok(r) => {
                let irl = r.irl();
                Self {
                    samples: r.samples,
                    clusters: r.clusters.len(),
                    basis_functions: irl.map_or(0, |irl| irl.weights.len()),
                    margin: irl.map_or(0.0, |irl| irl.margin),
                    soft_margin: irl.is_some_and(|irl| irl.soft_margin),
                    status: irl.map_or_else(|| "none".to_string(), |irl| irl.status.clone()),
                    solve_secs: irl.map_or(0.0, |irl| irl.solve_secs),
                    error: None,
                }
            }
            Err(e) => Self {
                samples: crate::habits::report::SampleCounts::default(),
                clusters: 0,
                basis_functions: 0,
                margin: 0.0,
                soft_margin: false,
                status: "none".into(),
                solve_secs: 0.0,
                error: Some(e.to_string()),
            },
        }
    }
}

/// What the occupant did over a run, scored against their habit (ground truth).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OccupantSummary {
    /// The habit's name.
    pub habit: String,
    /// Arrivals, checks, walks.
    #[serde(flatten)]
    pub stats: OccupantStats,
    /// Changes their habit asked for.
    pub regular_changes: usize,
    /// Irregular changes.
    pub irregular_changes: usize,
    /// Irregular changes over all changes (0 with none).
    pub irregular_share: f64,
    /// Share of the regular changes that the oracle, judging the home just before, would also
    /// make (1 with none).
    pub habit_agreement: f64,
    /// Their changes, regular and irregular, on each day (the last day with one ends the list).
    pub changes_by_day: Vec<usize>,
}

impl OccupantSummary {
    /// Their changes on days `from .. to`.
    pub fn changes_on_days(&self, from: usize, to: usize) -> usize {
        self.changes_by_day.iter().take(to).skip(from).sum()
    }
}

impl OccupantSummary {
    /// The summary of `occupant`'s run so far.
    pub fn of(occupant: &Occupant) -> Self {
        let actions = occupant.actions();
        let regular: Vec<_> = actions.iter().filter(|a| a.regular).collect();
        let agreed = regular
            .iter()
            .filter(|a| occupant.habit().verdict(&a.before).changes.iter().any(|(o, s)| *o == a.object && *s == a.new))
            .count();
        let irregular_changes = actions.len() - regular.len();
        Self {
            habit: occupant.habit().name.clone(),
            stats: occupant.stats(),
            regular_changes: regular.len(),
            irregular_changes,
            irregular_share: if actions.is_empty() { 0.0 } else { irregular_changes as f64 / actions.len() as f64 },
            habit_agreement: if regular.is_empty() { 1.0 } else { agreed as f64 / regular.len() as f64 },
            changes_by_day: actions.iter().fold(Vec::new(), |mut days, a| {
                let day = (a.time_secs / 86_400.0) as usize;
                if days.len() <= day {
                    days.resize(day + 1, 0);
                }
                days[day] += 1;
                days
            }),
        }
    }
}
