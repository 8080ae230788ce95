//! The experiment's statistics: means over seeds with Student-t 95 % intervals, and the paper's
//! two claims as paired differences.

use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize};

use super::causes::{CauseCounts, ErrorCauses, MISDECIDED_COLUMNS, MISJUDGED_COLUMNS};
use crate::habits::{LearnConfig, Method};

/// The methods and ablations an experiment compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Max-margin IRL.
    Irl,
    /// The memorising baseline, exact match of the discretised cue.
    BaselineExact,
    /// The memorising baseline, nearest normalised cue.
    BaselineNearest,
    /// IRL with the paper's regularity filter (off by default since issue 13: docs/METHOD.md).
    IrlFilter,
    /// IRL without clustering the dimensions.
    IrlNoClusters,
    /// The supervised peer: a decision tree per setting cluster.
    DecisionTree,
    /// Analysis, not a method: IRL learned from the truth log and judging the true states —
    /// what perception costs.
    AnalysisIrlTruthLog,
    /// Analysis, not a method: the occupant's own rules on the home as the robot perceived it —
    /// a reference for what the perceived home allows (not a strict bound: a model could guess
    /// a change made since an object was last seen).
    AnalysisOraclePerceived,
}

impl Variant {
    /// Every variant, in the order of the results, the figures' legend and the recording.
    pub const ALL: [Self; 8] = [
        Self::Irl,
        Self::BaselineExact,
        Self::BaselineNearest,
        Self::IrlFilter,
        Self::IrlNoClusters,
        Self::DecisionTree,
        Self::AnalysisIrlTruthLog,
        Self::AnalysisOraclePerceived,
    ];

    /// The methods and ablations learned from the observation log, in [`Self::ALL`]'s order.
    pub const LEARNED: [Self; 6] = [
        Self::Irl,
        Self::BaselineExact,
        Self::BaselineNearest,
        Self::IrlFilter,
        Self::IrlNoClusters,
        Self::DecisionTree,
    ];

    /// The methods the claims compare IRL with: the paper's baselines and the supervised peer.
    pub const COMPARED: [Self; 3] = [Self::BaselineExact, Self::BaselineNearest, Self::DecisionTree];

    /// Its place in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its name in the results and figures: a method's own name, or the ablation's or
    /// analysis's.
    pub fn name(self) -> &'static str {
        match self {
            Self::Irl | Self::BaselineExact | Self::BaselineNearest | Self::DecisionTree => self.method().name(),
            Self::IrlFilter => "irl-filter",
            Self::IrlNoClusters => "irl-no-clusters",
            Self::AnalysisIrlTruthLog => "analysis-irl-truth-log",
            Self::AnalysisOraclePerceived => "analysis-oracle-perceived",
        }
    }

    /// The learning method it runs.
    pub fn method(self) -> Method {
        match self {
            Self::Irl | Self::IrlFilter | Self::IrlNoClusters | Self::AnalysisIrlTruthLog => Method::Irl,
            Self::BaselineExact => Method::BaselineExact,
            Self::BaselineNearest => Method::BaselineNearest,
            Self::DecisionTree => Method::DecisionTree,
            // Learns nothing; the learner is never asked for it.
            Self::AnalysisOraclePerceived => Method::Irl,
        }
    }

    /// Its colour, in the figures and on the experiment's recording.
    pub fn colour(self) -> [u8; 3] {
        match self {
            Self::Irl => [200, 40, 40],
            Self::BaselineExact => [40, 90, 200],
            Self::BaselineNearest => [40, 150, 60],
            Self::IrlFilter => [150, 60, 170],
            Self::IrlNoClusters => [230, 140, 30],
            Self::DecisionTree => [120, 120, 120],
            Self::AnalysisIrlTruthLog => [240, 150, 150],
            Self::AnalysisOraclePerceived => [0, 0, 0],
        }
    }

    /// Its parameters, from those every method starts from.
    pub fn config(self, default: LearnConfig) -> LearnConfig {
        let mut config = default;
        match self {
            Self::IrlFilter => config.filter = true,
            // A relation above 1 joins no two dimensions.
            Self::IrlNoClusters => config.clusters.relation = 2.0,
            Self::Irl
            | Self::BaselineExact
            | Self::BaselineNearest
            | Self::DecisionTree
            | Self::AnalysisIrlTruthLog
            | Self::AnalysisOraclePerceived => {}
        }
        config
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

// Variants sort by name, as the summary has always been sorted.
impl Ord for Variant {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.name().cmp(other.name())
    }
}

impl PartialOrd for Variant {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The test days a model is scored on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// A new-cue split: days of another weather, never seen (sorts first, as `new_cues`).
    NewCues,
    /// The days right after the observed ones, in the same weather.
    SameWeather,
}

impl Split {
    /// Its name in the results, figures and recording.
    pub fn name(self) -> &'static str {
        match self {
            Self::NewCues => "new_cues",
            Self::SameWeather => "same_weather",
        }
    }
}

impl std::fmt::Display for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One learned model scored on one split.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ResultRow {
    /// The habit's name.
    pub habit: String,
    /// `all` or `without_<object>`.
    pub objects: String,
    /// The test days.
    pub split: Split,
    /// The method or ablation.
    pub method: Variant,
    /// Days observed.
    pub days: usize,
    /// The seed.
    pub seed: u64,
    /// Samples learned from.
    pub samples: usize,
    /// r_A on the test days.
    pub r_a: f64,
    /// r_D on the test days.
    pub r_d: f64,
    /// States scored.
    pub states: usize,
    /// Decision points scored.
    pub decision_points: usize,
    /// The balanced accuracy of the judgement on the test days (the mean of the recalls of
    /// agreeable and disagreeable states).
    pub balanced_a: f64,
    /// Decision points where the model decided as the occupant would.
    pub decisions_right: usize,
    /// Decision points where it did not (r_D's numerator).
    pub decisions_wrong: usize,
    /// The causes of its wrong judgements and decisions (columns `misjudged_<cause>`,
    /// `misdecided_<cause>`; [`read_results`] reads them).
    #[serde(skip)]
    pub causes: ErrorCauses,
}

impl Serialize for ResultRow {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut row = serializer.serialize_struct("ResultRow", 14 + 18)?;
        row.serialize_field("habit", &self.habit)?;
        row.serialize_field("objects", &self.objects)?;
        row.serialize_field("split", &self.split)?;
        row.serialize_field("method", &self.method)?;
        row.serialize_field("days", &self.days)?;
        row.serialize_field("seed", &self.seed)?;
        row.serialize_field("samples", &self.samples)?;
        row.serialize_field("r_a", &self.r_a)?;
        row.serialize_field("r_d", &self.r_d)?;
        row.serialize_field("states", &self.states)?;
        row.serialize_field("decision_points", &self.decision_points)?;
        row.serialize_field("balanced_a", &self.balanced_a)?;
        row.serialize_field("decisions_right", &self.decisions_right)?;
        row.serialize_field("decisions_wrong", &self.decisions_wrong)?;
        serialize_causes(&mut row, &self.causes)?;
        row.end()
    }
}

/// Reads the rows of a results.csv [`ResultRow`]'s `Serialize` wrote, exactly: every number as
/// it was (the CSV writer prints the shortest text that reads back to the same `f64`). An error
/// names the row (1 = the header) and what is wrong.
pub fn read_results(path: &std::path::Path) -> Result<Vec<ResultRow>, String> {
    read_rows(path, true, |row: &mut ResultRow, causes| row.causes = causes)
}

/// Reads a summary.csv an experiment wrote, its causes too (a summary written before they were
/// counted has none: they read 0). Errors name the row.
pub fn read_summary_rows(path: &std::path::Path) -> Result<Vec<SummaryRow>, String> {
    read_rows(path, false, |row: &mut SummaryRow, causes| row.causes = causes)
}

/// The rows of a results or summary CSV: the columns before the causes' by name, the causes'
/// as the writer flattened them (`misjudged_<cause>`, `misdecided_<cause>`), which must all be
/// there if `causes_required`.
fn read_rows<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    causes_required: bool,
    set_causes: impl Fn(&mut T, ErrorCauses),
) -> Result<Vec<T>, String> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| e.to_string())?;
    let headers = reader.headers().map_err(|e| e.to_string())?.clone();
    if headers.is_empty() {
        return Ok(Vec::new()); // no rows, so no header either (a shard with no jobs)
    }
    let column = |name: &str| match headers.iter().position(|h| h == name) {
        Some(c) => Ok(Some(c)),
        None if causes_required => Err(format!("no column {name}")),
        None => Ok(None),
    };
    let misjudged: Vec<Option<usize>> = MISJUDGED_COLUMNS.iter().map(|n| column(n)).collect::<Result<_, _>>()?;
    let misdecided: Vec<Option<usize>> = MISDECIDED_COLUMNS.iter().map(|n| column(n)).collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let at = |e: String| format!("row {}: {e}", i + 2);
        let record = record.map_err(|e| at(e.to_string()))?;
        let mut row: T = record.deserialize(Some(&headers)).map_err(|e| at(e.to_string()))?;
        let counts = |columns: &[Option<usize>]| -> Result<CauseCounts, String> {
            let mut values = [0usize; 9];
            for (value, &c) in values.iter_mut().zip(columns) {
                let Some(c) = c else { continue };
                let text = record.get(c).unwrap_or("");
                *value = text.parse().map_err(|_| at(format!("{}: {text:?} is not a count", &headers[c])))?;
            }
            Ok(CauseCounts::from_values(values))
        };
        set_causes(&mut row, ErrorCauses { misjudged: counts(&misjudged)?, misdecided: counts(&misdecided)? });
        rows.push(row);
    }
    Ok(rows)
}

/// The cause columns of a results or summary row.
fn serialize_causes<S: SerializeStruct>(row: &mut S, causes: &ErrorCauses) -> Result<(), S::Error> {
    for (name, count) in MISJUDGED_COLUMNS.iter().zip(causes.misjudged.values()) {
        row.serialize_field(name, &count)?;
    }
    for (name, count) in MISDECIDED_COLUMNS.iter().zip(causes.misdecided.values()) {
        row.serialize_field(name, &count)?;
    }
    Ok(())
}

/// Mean and 95 % confidence interval of one group of rows.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SummaryRow {
    /// The habit.
    pub habit: String,
    /// The object set.
    pub objects: String,
    /// The split.
    pub split: Split,
    /// The method.
    pub method: Variant,
    /// Days observed.
    pub days: usize,
    /// Seeds in the group.
    pub seeds: usize,
    /// Mean r_A.
    pub r_a: f64,
    /// Half-width of its 95 % confidence interval (Student's t).
    pub r_a_ci95: f64,
    /// Mean r_D (over seeds with decision points).
    pub r_d: f64,
    /// Half-width of its 95 % confidence interval.
    pub r_d_ci95: f64,
    /// Mean balanced accuracy of the judgement (summaries written before it was scored read 0).
    #[serde(default)]
    pub balanced_a: f64,
    /// Half-width of its 95 % confidence interval.
    #[serde(default)]
    pub balanced_a_ci95: f64,
    /// Decision points over all the seeds.
    #[serde(default)]
    pub decision_points: usize,
    /// Of those, decided as the occupant would.
    #[serde(default)]
    pub decisions_right: usize,
    /// Of those, not.
    #[serde(default)]
    pub decisions_wrong: usize,
    /// The causes of the wrong judgements and decisions, summed over the seeds (written as
    /// `misjudged_<cause>`, `misdecided_<cause>`; read back by [`read_summary_rows`]).
    #[serde(skip)]
    pub causes: ErrorCauses,
}

impl Serialize for SummaryRow {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut row = serializer.serialize_struct("SummaryRow", 15 + 18)?;
        row.serialize_field("habit", &self.habit)?;
        row.serialize_field("objects", &self.objects)?;
        row.serialize_field("split", &self.split)?;
        row.serialize_field("method", &self.method)?;
        row.serialize_field("days", &self.days)?;
        row.serialize_field("seeds", &self.seeds)?;
        row.serialize_field("r_a", &self.r_a)?;
        row.serialize_field("r_a_ci95", &self.r_a_ci95)?;
        row.serialize_field("r_d", &self.r_d)?;
        row.serialize_field("r_d_ci95", &self.r_d_ci95)?;
        row.serialize_field("balanced_a", &self.balanced_a)?;
        row.serialize_field("balanced_a_ci95", &self.balanced_a_ci95)?;
        row.serialize_field("decision_points", &self.decision_points)?;
        row.serialize_field("decisions_right", &self.decisions_right)?;
        row.serialize_field("decisions_wrong", &self.decisions_wrong)?;
        serialize_causes(&mut row, &self.causes)?;
        row.end()
    }
}

/// Groups `rows` by habit, objects, split, method and days.
pub fn summarise(rows: &[ResultRow]) -> Vec<SummaryRow> {
    let mut groups: std::collections::BTreeMap<(String, String, Split, Variant, usize), Vec<&ResultRow>> =
        Default::default();
    for row in rows {
        let key = (row.habit.clone(), row.objects.clone(), row.split, row.method, row.days);
        groups.entry(key).or_default().push(row);
    }
    groups
        .into_iter()
        .map(|((habit, objects, split, method, days), group)| {
            let r_a: Vec<f64> = group.iter().map(|r| r.r_a).collect();
            let r_d: Vec<f64> = group.iter().filter(|r| r.decision_points > 0).map(|r| r.r_d).collect();
            let balanced: Vec<f64> = group.iter().map(|r| r.balanced_a).collect();
            let (r_a, r_a_ci95) = mean_ci(&r_a);
            let (r_d, r_d_ci95) = mean_ci(&r_d);
            let (balanced_a, balanced_a_ci95) = mean_ci(&balanced);
            SummaryRow {
                habit,
                objects,
                split,
                method,
                days,
                seeds: group.len(),
                r_a,
                r_a_ci95,
                r_d,
                r_d_ci95,
                balanced_a,
                balanced_a_ci95,
                decision_points: group.iter().map(|r| r.decision_points).sum(),
                decisions_right: group.iter().map(|r| r.decisions_right).sum(),
                decisions_wrong: group.iter().map(|r| r.decisions_wrong).sum(),
                causes: group.iter().fold(ErrorCauses::default(), |mut sum, r| {
                    sum.misjudged.merge(&r.causes.misjudged);
                    sum.misdecided.merge(&r.causes.misdecided);
                    sum
                }),
            }
        })
        .collect()
}

/// The mean and the half-width of its 95 % confidence interval (Student's t with n − 1 degrees
/// of freedom; 0 for fewer than two values).
pub fn mean_ci(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, t_975(n - 1) * (var / n as f64).sqrt())
}

/// The 97.5 % quantile of Student's t with `df` degrees of freedom.
fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::INFINITY,
        1..=30 => TABLE[df - 1],
        31..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

/// The paper's two claims, tested on one habit and object set after the full observation
/// period, as paired differences over seeds (IRL minus the baseline, same seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimRow {
    /// The habit.
    pub habit: String,
    /// The object set.
    pub objects: String,
    /// The method compared with (a baseline of the paper's, or the supervised peer).
    pub baseline: Variant,
    /// Days observed.
    pub days: usize,
    /// Seeds paired.
    pub seeds: usize,
    /// On the same weather: mean r_A(IRL) − r_A(baseline), and the 95 % half-width.
    pub same_weather_r_a_diff: (f64, f64),
    /// On new cues: mean r_D(IRL) − r_D(baseline), and the 95 % half-width.
    pub new_cues_r_d_diff: (f64, f64),
    /// "similar" when the r_A interval holds 0 or the difference is under 5 points, else which
    /// is higher ("IRL higher", "baseline-exact higher", …).
    pub r_a_on_seen_cues: String,
    /// "IRL lower" when the whole r_D interval is below 0, "`<method>` lower" when above, else
    /// "no clear difference".
    pub r_d_on_new_cues: String,
}

/// The claims for every habit and object set, at `days` observed.
pub fn claims(rows: &[ResultRow], days: usize) -> Vec<ClaimRow> {
    let mut keys: Vec<(String, String)> = rows.iter().map(|r| (r.habit.clone(), r.objects.clone())).collect();
    keys.sort();
    keys.dedup();
    let value = |habit: &str, objects: &str, split: Split, method: Variant, seed: u64| {
        rows.iter().find(|r| {
            r.habit == habit
                && r.objects == objects
                && r.split == split
                && r.method == method
                && r.days == days
                && r.seed == seed
        })
    };
    let mut seeds: Vec<u64> = rows.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let mut out = Vec::new();
    for (habit, objects) in keys {
        for baseline in Variant::COMPARED {
            let paired = |split: Split, pick: fn(&ResultRow) -> Option<f64>| -> Vec<f64> {
                seeds
                    .iter()
                    .filter_map(|&s| {
                        let irl = pick(value(&habit, &objects, split, Variant::Irl, s)?)?;
                        let base = pick(value(&habit, &objects, split, baseline, s)?)?;
                        Some(irl - base)
                    })
                    .collect()
            };
            let r_a = paired(Split::SameWeather, |r| Some(r.r_a));
            let r_d = paired(Split::NewCues, |r| (r.decision_points > 0).then_some(r.r_d));
            let (a, a_ci) = mean_ci(&r_a);
            let (d, d_ci) = mean_ci(&r_d);
            let similar = (a - a_ci <= 0.0 && 0.0 <= a + a_ci) || a.abs() < 0.05;
            out.push(ClaimRow {
                habit: habit.clone(),
                objects: objects.clone(),
                baseline,
                days,
                seeds: r_a.len(),
                same_weather_r_a_diff: (a, a_ci),
                new_cues_r_d_diff: (d, d_ci),
                r_a_on_seen_cues: if similar {
                    "similar".into()
                } else if a > 0.0 {
                    "IRL higher".into()
                } else {
                    format!("{baseline} higher")
                },
                r_d_on_new_cues: if r_d.is_empty() {
                    "no decision points".into()
                } else if d + d_ci < 0.0 {
                    "IRL lower".into()
                } else if d - d_ci > 0.0 {
                    format!("{baseline} lower")
                } else {
                    "no clear difference".into()
                },
            });
        }
    }
    out
}
