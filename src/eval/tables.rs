//! The experiment's tables, in Markdown, as the README shows them: written by the experiment
//! (and by `plot-experiment` from a summary) so that no figure in them is typed by hand. CI
//! compares the README's copies with the files (`.ci/check-readme`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::causes::Cause;
use super::statistics::{ClaimRow, Split, SummaryRow, Variant};

/// The three tables of an experiment after `days` observed.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentTables {
    /// Each method's r_A, balanced accuracy and r_D on both splits, mean over the habit × object
    /// sets; decisions right of all decision points, summed over the seeds.
    pub methods: String,
    /// The paper's claims and the comparison with the peer, as paired differences IRL − other.
    pub claims: String,
    /// IRL's wrong decisions by cause, per habit, summed over seeds, object sets and splits.
    pub errors: String,
}

/// The tables from an experiment's `summary` and `claims`, at `days` observed.
pub fn experiment_tables(summary: &[SummaryRow], claims: &[ClaimRow], days: usize) -> ExperimentTables {
    ExperimentTables {
        methods: methods_table(summary, days),
        claims: claims_table(claims, days),
        errors: errors_table(summary, days),
    }
}

impl ExperimentTables {
    /// Writes `methods.md`, `claims.md` and `errors.md` into `folder`; returns their paths.
    pub fn write(&self, folder: &Path) -> Result<Vec<PathBuf>, crate::Error> {
        let mut written = Vec::new();
        for (name, table) in [("methods.md", &self.methods), ("claims.md", &self.claims), ("errors.md", &self.errors)] {
            let path = folder.join(name);
            crate::write_text(&path, table.trim_end())?;
            written.push(path);
        }
        Ok(written)
    }
}

/// The order and the names of the methods' rows: the methods first, the peer beside IRL, the
/// analyses (not methods) last and in italics.
const METHOD_ROWS: [(Variant, &str); 8] = [
    (Variant::Irl, "irl"),
    (Variant::DecisionTree, "decision-tree (the peer)"),
    (Variant::BaselineExact, "baseline-exact"),
    (Variant::BaselineNearest, "baseline-nearest"),
    (Variant::IrlFilter, "irl-filter (the paper's regularity filter on)"),
    (Variant::IrlNoClusters, "irl-no-clusters (no clustering of the dimensions)"),
    (Variant::AnalysisIrlTruthLog, "*analysis: IRL on the truth log*"),
    (Variant::AnalysisOraclePerceived, "*analysis: the occupant's rules on the perceived home*"),
];

fn methods_table(summary: &[SummaryRow], days: usize) -> String {
    let rows_of = |variant: Variant, split: Split| -> Vec<&SummaryRow> {
        summary.iter().filter(|r| r.method == variant && r.split == split && r.days == days).collect()
    };
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len().max(1) as f64;
    // r_D is a mean over the sets that had decision points.
    let r_d = |rows: &[&SummaryRow]| -> Option<f64> {
        let with_points: Vec<f64> = rows.iter().filter(|r| r.decision_points > 0).map(|r| r.r_d).collect();
        (!with_points.is_empty()).then(|| mean(&with_points))
    };
    // The learned method that decides most often as the occupant would, in bold (the analyses
    // are not methods).
    let best_r_d = |split: Split| -> Option<String> {
        METHOD_ROWS
            .iter()
            .filter(|(v, _)| Variant::LEARNED.contains(v))
            .filter_map(|&(v, _)| r_d(&rows_of(v, split)))
            .min_by(f64::total_cmp)
            .map(|best| format!("{best:.2}"))
    };
    let (best_same, best_new) = (best_r_d(Split::SameWeather), best_r_d(Split::NewCues));
    let best = |split: Split| if split == Split::SameWeather { &best_same } else { &best_new };
    let mut out = String::from(
        "| method | same weather r_A | balanced | r_D (right of points) | new cues r_A | balanced | r_D (right of points) |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (variant, name) in METHOD_ROWS {
        let mut cells = Vec::new();
        for split in [Split::SameWeather, Split::NewCues] {
            let rows = rows_of(variant, split);
            if rows.is_empty() {
                cells.extend(["-".to_string(), "-".to_string(), "-".to_string()]);
                continue;
            }
            let r_a = mean(&rows.iter().map(|r| r.r_a).collect::<Vec<_>>());
            let balanced = mean(&rows.iter().map(|r| r.balanced_a).collect::<Vec<_>>());
            let right: usize = rows.iter().map(|r| r.decisions_right).sum();
            let points: usize = rows.iter().map(|r| r.decision_points).sum();
            let r_d = r_d(&rows).map_or("-".to_string(), |v| {
                let text = format!("{v:.2}");
                if Variant::LEARNED.contains(&variant) && Some(&text) == best(split).as_ref() {
                    format!("**{text}**")
                } else {
                    text
                }
            });
            cells.push(format!("{r_a:.2}"));
            cells.push(format!("{balanced:.2}"));
            cells.push(format!("{r_d} ({} of {})", thousands(right), thousands(points)));
        }
        if cells.iter().all(|c| c == "-") {
            continue;
        }
        out.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
    }
    out
}

fn claims_table(claims: &[ClaimRow], days: usize) -> String {
    let mut out = String::from(
        "| habit / objects | r_A same weather: vs exact | vs nearest | vs decision tree | r_D new cues: vs exact | vs nearest | vs decision tree |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let mut sets: BTreeMap<(&str, &str), BTreeMap<Variant, &ClaimRow>> = BTreeMap::new();
    for claim in claims.iter().filter(|c| c.days == days) {
        sets.entry((&claim.habit, &claim.objects)).or_default().insert(claim.baseline, claim);
    }
    for ((habit, objects), by_method) in sets {
        let mut cells = Vec::new();
        for r_d in [false, true] {
            for other in Variant::COMPARED {
                cells.push(by_method.get(&other).map_or("-".to_string(), |claim| claim_cell(claim, r_d)));
            }
        }
        out.push_str(&format!(
            "| {habit} / {} | {} |\n",
            objects.replace("without_", "no ").replace('_', " "),
            cells.join(" | ")
        ));
    }
    out
}

/// One comparison: the verdict (in bold where IRL decides worse or better beyond the interval)
/// and the difference with its 95 % half-width.
fn claim_cell(claim: &ClaimRow, r_d: bool) -> String {
    let short = |v: Variant| match v {
        Variant::BaselineExact => "exact".to_string(),
        Variant::BaselineNearest => "nearest".to_string(),
        Variant::DecisionTree => "decision tree".to_string(),
        other => other.name().to_string(),
    };
    let (verdict, (diff, ci)) = if r_d {
        (&claim.r_d_on_new_cues, claim.new_cues_r_d_diff)
    } else {
        (&claim.r_a_on_seen_cues, claim.same_weather_r_a_diff)
    };
    let verdict = verdict.replace(claim.baseline.name(), &short(claim.baseline));
    let verdict = if r_d && verdict.ends_with("lower") { format!("**{verdict}**") } else { verdict };
    if diff.is_nan() {
        return verdict;
    }
    format!("{verdict} ({} ± {ci:.2})", signed(diff))
}

fn errors_table(summary: &[SummaryRow], days: usize) -> String {
    let names = [
        (Cause::Perception, "perception"),
        (Cause::DontCare, "don't care"),
        (Cause::Irregular, "irregular"),
        (Cause::UnseenChange, "unseen change"),
        (Cause::FilterDropped, "filter dropped"),
        (Cause::TooFewSamples, "too few samples"),
        (Cause::Basis, "basis"),
        (Cause::Threshold, "threshold"),
        (Cause::Reward, "reward"),
    ];
    let mut out = format!(
        "| habit | {} | wrong of all |\n|---|{}---|\n",
        names.map(|(_, name)| name).join(" | "),
        "---|".repeat(names.len())
    );
    let mut habits: BTreeMap<&str, ([usize; 9], usize)> = BTreeMap::new();
    for row in summary.iter().filter(|r| r.method == Variant::Irl && r.days == days) {
        let (counts, wrong) = habits.entry(&row.habit).or_default();
        for (count, (cause, _)) in counts.iter_mut().zip(names) {
            *count += row.causes.misdecided.get(cause);
        }
        *wrong += row.decisions_wrong;
    }
    for (habit, (counts, wrong)) in habits {
        let cells: Vec<String> = counts.iter().map(|&c| thousands(c)).collect();
        out.push_str(&format!("| {habit} | {} | {} |\n", cells.join(" | "), thousands(wrong)));
    }
    out
}

/// `n` with a comma between thousands (1,786).
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, digit) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(digit);
    }
    out
}

/// `x` to two places with its sign, a true minus for negatives (−0.04, +0.19).
fn signed(x: f64) -> String {
    let text = format!("{x:+.2}");
    text.replacen('-', "−", 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_the_readme_writes_them() {
        assert_eq!(thousands(7), "7");
        assert_eq!(thousands(828), "828");
        assert_eq!(thousands(1786), "1,786");
        assert_eq!(thousands(1_234_567), "1,234,567");
        assert_eq!(signed(-0.0437), "−0.04");
        assert_eq!(signed(0.19), "+0.19");
    }

    fn row(method: Variant, objects: &str, r_a: f64, r_d: f64, right: usize, points: usize) -> SummaryRow {
        SummaryRow {
            habit: "h".into(),
            objects: objects.into(),
            split: Split::SameWeather,
            method,
            days: 7,
            seeds: 20,
            r_a,
            r_a_ci95: 0.0,
            r_d,
            r_d_ci95: 0.0,
            balanced_a: r_a - 0.1,
            balanced_a_ci95: 0.0,
            decision_points: points,
            decisions_right: right,
            decisions_wrong: points - right,
            causes: Default::default(),
        }
    }

    #[test]
    fn a_method_s_r_d_is_the_mean_over_the_sets_with_decision_points_and_the_best_is_bold() {
        let summary = [
            row(Variant::Irl, "all", 0.6, 0.4, 6, 10),
            // No decision points: its r_D (written 0) is no score and must not pull the mean.
            row(Variant::Irl, "without_thermometer", 0.8, 0.0, 0, 0),
            row(Variant::DecisionTree, "all", 0.5, 0.3, 7, 10),
            // An analysis decides better still, but it is no method: never bold.
            row(Variant::AnalysisOraclePerceived, "all", 0.9, 0.1, 9, 10),
        ];
        let table = methods_table(&summary, 7);
        // By hand: r_A (0.6 + 0.8) / 2, balanced (0.5 + 0.7) / 2, r_D 0.4 alone; 6 of 10 + 0.
        assert!(table.contains("| irl | 0.70 | 0.60 | 0.40 (6 of 10) | - | - | - |"), "{table}");
        assert!(table.contains("| decision-tree (the peer) | 0.50 | 0.40 | **0.30** (7 of 10) |"), "{table}");
        assert!(table.contains("| 0.10 (9 of 10) |"), "{table}");
        // Methods with no rows are left out.
        assert!(!table.contains("baseline-exact"));
    }
}
