//! Learning and scoring one habit and seed of the experiment from its runs' logs: every method
//! and ablation on every number of days observed and both object sets, each model scored on
//! both splits with the cause of every wrong answer, and the two analysis rows.

use std::collections::BTreeSet;

use super::{ExperimentConfig, Logs, NotLearned};
use crate::Error;
use crate::eval::score::{OccupantAnswers, is_decision_point};
use crate::eval::{
    Answered, Cause, ErrorCauses, Evidence, HabitScore, ResultRow, Split, Variant, decompose, judge, perceived_states,
    score_judged, score_oracle_on_perception,
};
use crate::habits::asking::Asking;
use crate::habits::learn::Fits;
use crate::habits::{Learned, Learner};
use crate::household::Habit;
use crate::obslog::ObservationRecord;

/// `records` without the object `without` (the names and each record's column).
fn drop_object(
    names: &[String],
    records: &[ObservationRecord],
    without: &str,
) -> (Vec<String>, Vec<ObservationRecord>) {
    let keep: Vec<bool> = names.iter().map(|n| n != without).collect();
    let names = names.iter().zip(&keep).filter(|(_, k)| **k).map(|(n, _)| n.clone()).collect();
    let records = records
        .iter()
        .map(|r| {
            let mut r = r.clone();
            let mut flags = keep.iter();
            r.objects.retain(|_| *flags.next().unwrap_or(&true));
            r
        })
        .collect();
    (names, records)
}

/// The rows of one habit and seed, and its models that could not be learned.
#[derive(Default)]
pub(super) struct Evaluated {
    pub(super) rows: Vec<ResultRow>,
    pub(super) not_learned: Vec<NotLearned>,
}

/// Every model of one habit and seed, scored on both splits, with the two analysis rows.
pub(super) fn evaluate(
    config: &ExperimentConfig,
    habit: &Habit,
    seed: u64,
    seen: &Logs,
    unseen: &Logs,
) -> Result<Evaluated, Error> {
    let observe_secs = config.observe_days as f64 * 86_400.0;
    let mut object_sets = vec![("all".to_string(), None)];
    if let Some(without) = &config.without {
        object_sets.push((format!("without_{without}"), Some(without.as_str())));
    }
    // The oracle on the perceived home reads every object the robot saw, whatever the set.
    let oracle = |logs: &Logs, from_secs: f64| {
        score_oracle_on_perception(&logs.names, &logs.observed, &logs.truth, habit, from_secs)
            .map_err(|error| Error::ScoreLogs { path: logs.truth_path.clone(), error })
    };
    let oracles = [oracle(seen, observe_secs)?, oracle(unseen, 0.0)?];
    // The occupant's answers on the true and on the perceived home, the same for every model.
    let answers = [OccupantAnswers::of(habit, &seen.truth), OccupantAnswers::of(habit, &unseen.truth)];
    let perceived = |logs: &Logs| OccupantAnswers::of_homes(habit, perceived_states(&logs.names, &logs.observed));
    let perceived = [perceived(seen), perceived(unseen)];
    let mut evaluated = Evaluated::default();
    for (objects, without) in &object_sets {
        let view = |logs: &Logs, records: &[ObservationRecord]| match without {
            Some(w) => drop_object(&logs.names, records, w),
            None => (logs.names.clone(), records.to_vec()),
        };
        let (names, seen_observed) = view(seen, &seen.observed);
        let (_, seen_truth) = view(seen, &seen.truth);
        let (unseen_names, unseen_observed) = view(unseen, &unseen.observed);
        let (_, unseen_truth) = view(unseen, &unseen.truth);
        for days in 1..=config.observe_days {
            let observed_days = seen_observed.iter().filter(|r| r.time_secs < days as f64 * 86_400.0).count();
            let mut row = |method: Variant, samples: usize, score: HabitScore, causes: ErrorCauses, split: Split| {
                evaluated.rows.push(ResultRow {
                    habit: habit.name.clone(),
                    objects: objects.clone(),
                    split,
                    method,
                    days,
                    seed,
                    samples,
                    r_a: score.r_a,
                    r_d: score.r_d,
                    states: score.states,
                    decision_points: score.decision_points,
                    balanced_a: score.balanced_a,
                    decisions_right: score.decisions_right,
                    decisions_wrong: score.decisions_differing,
                    causes,
                });
            };
            // Each method learns from what the robot perceived; the analysis row
            // `analysis-irl-truth-log` learns from the truth log and judges true states.
            let models = Variant::LEARNED.iter().map(|&m| (m, false)).chain([(Variant::AnalysisIrlTruthLog, true)]);
            let learner = |records: &[ObservationRecord]| {
                let mut learner = Learner::new(&names);
                learner.observe(&records[..observed_days]);
                learner
            };
            let learners = [learner(&seen_observed), learner(&seen_truth)];
            // The ablations often fit what IRL did (a clustering that joins nothing): made once.
            let fits = Fits::default();
            for (method, from_truth) in models {
                let (seen_input, unseen_input) =
                    if from_truth { (&seen_truth, &unseen_truth) } else { (&seen_observed, &unseen_observed) };
                let training = &seen_input[..observed_days];
                let learner = &learners[usize::from(from_truth)];
                let report = match learner.learn_sharing(method.method(), &method.config(config.learn), &fits) {
                    Ok(report) => report,
                    Err(error) => {
                        let (habit, objects, reason) = (habit.name.clone(), objects.clone(), error.to_string());
                        evaluated.not_learned.push(NotLearned { habit, objects, method, days, seed, reason });
                        continue;
                    }
                };
                let kept_rows: BTreeSet<usize> = report.kept.iter().map(|k| k.row).collect();
                let evidence =
                    Evidence::gather(&report.model, &names, training, &answers[0], &kept_rows, &seen.occupant, habit);
                let splits = [
                    (Split::SameWeather, &names, seen_input, seen, observe_secs, 0),
                    (Split::NewCues, &unseen_names, unseen_input, unseen, 0.0, 1),
                ];
                for (split, split_names, observed, logs, from_secs, k) in splits {
                    // The truth-log learner perceives the truth.
                    let perceived = (!from_truth).then_some(&perceived[k]);
                    let test = Test { names: split_names, observed, logs, from_secs, answers: &answers[k], perceived };
                    let (score, causes) = score_and_explain(&report.model, &evidence, habit, &test)?;
                    row(method, report.samples.kept, score, causes, split);
                }
            }
            for (split, k) in [(Split::SameWeather, 0), (Split::NewCues, 1)] {
                let score = oracles[k].clone();
                // Every answer of the oracle unlike the occupant's is perception's.
                let mut causes = ErrorCauses::default();
                causes.misjudged.add_many(Cause::Perception, score.states - score.correct);
                causes.misdecided.add_many(Cause::Perception, score.decisions_differing);
                row(Variant::AnalysisOraclePerceived, 0, score, causes, split);
            }
        }
    }
    Ok(evaluated)
}

/// The test days of one split, as a model sees them.
struct Test<'a> {
    /// The objects of the model's set.
    names: &'a [String],
    /// What the model judges from: the observation log (or the truth log) of the set.
    observed: &'a [ObservationRecord],
    /// The run's logs, for the truth.
    logs: &'a Logs,
    /// The first test patrol's time.
    from_secs: f64,
    /// The occupant's answers at each patrol of the run's truth log.
    answers: &'a OccupantAnswers,
    /// Their answers on the home as perceived at each patrol; `None`: the model perceives the
    /// truth.
    perceived: Option<&'a OccupantAnswers>,
}

/// A model's score on the test days, and the cause of each of its wrong answers.
fn score_and_explain(
    model: &Learned,
    evidence: &Evidence,
    habit: &Habit,
    test: &Test,
) -> Result<(HabitScore, ErrorCauses), Error> {
    let truth = &test.logs.truth;
    let mut asking = Asking::new(model);
    let judged = judge(&mut asking, test.names, test.observed, truth, test.from_secs)
        .map_err(|error| Error::ScoreLogs { path: test.logs.truth_path.clone(), error })?;
    let score = score_judged(&judged, truth, test.answers);
    let answered: Vec<Answered> = judged
        .iter()
        .filter_map(|j| {
            let true_state = test.answers.homes[j.row].as_ref()?;
            let occupant = test.answers.verdicts[j.row].as_slice();
            let perceived = match test.perceived {
                Some(perceived) => perceived.homes[j.row].is_some().then_some(perceived.verdicts[j.row].as_slice()),
                None => Some(occupant),
            };
            let decision_point = is_decision_point(&truth[j.row], occupant.is_empty());
            Some(Answered { judged: j, truth: true_state, occupant, perceived, decision_point })
        })
        .collect();
    Ok((score, decompose(&mut asking, evidence, habit, &answered)))
}
