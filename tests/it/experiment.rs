//! The experiment command: reproducible, and its statistics right.

use habitbot::eval::statistics::Variant;

use crate::support::{habitbot, repo, rerun_cli};

fn run(out: &std::path::Path) -> String {
    let status = habitbot()
        .args(["experiment", "--config", "tests/fixtures/experiments/tiny.toml", "--out"])
        .arg(out)
        .current_dir(repo(""))
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::read_to_string(out.join("results.csv")).unwrap()
}

#[test]
fn the_same_experiment_gives_the_same_csv() {
    let (a, b) = (crate::support::tempdir().unwrap(), crate::support::tempdir().unwrap());
    let first = run(a.path());
    assert_eq!(first, run(b.path()), "same config and seeds, same results");
    let mut lines = first.lines();
    assert_eq!(
        lines.next(),
        Some(
            "habit,objects,split,method,days,seed,samples,r_a,r_d,states,decision_points,balanced_a,decisions_right,\
             decisions_wrong,misjudged_perception,misjudged_dont_care,misjudged_irregular,misjudged_unseen_change,\
             misjudged_filter_dropped,misjudged_too_few_samples,misjudged_basis,misjudged_threshold,misjudged_reward,\
             misdecided_perception,misdecided_dont_care,misdecided_irregular,misdecided_unseen_change,\
             misdecided_filter_dropped,misdecided_too_few_samples,misdecided_basis,misdecided_threshold,\
             misdecided_reward"
        )
    );
    // 1 habit × 2 seeds × 2 object sets × 1 day × (6 methods + 2 analysis rows) × 2 splits.
    assert_eq!(lines.count(), 64);
    let summary = std::fs::read_to_string(a.path().join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 32);
    // Every variant the experiment lists has its rows (a variant added there is checked too).
    assert_eq!(Variant::ALL.len(), 8, "the counts above are for 8 variants");
    for split in ["same_weather", "new_cues"] {
        for method in Variant::ALL.map(Variant::name) {
            let needle = format!("cool_and_airy,without_thermometer,{split},{method},1,2,");
            assert!(summary.contains(&needle), "{needle} in {summary}");
        }
    }
    // The summary's decision counts are the rows' sums, right and wrong make up the points, and
    // its balanced accuracy is the rows' mean (summed here from results.csv, not by the code).
    let table = |path: std::path::PathBuf| -> Vec<std::collections::HashMap<String, String>> {
        csv::Reader::from_path(path).unwrap().deserialize().map(Result::unwrap).collect()
    };
    let (results, groups) = (table(a.path().join("results.csv")), table(a.path().join("summary.csv")));
    let key = |r: &std::collections::HashMap<String, String>| {
        ["habit", "objects", "split", "method", "days"].map(|k| r[k].clone())
    };
    let number = |r: &std::collections::HashMap<String, String>, k: &str| r[k].parse::<f64>().unwrap();
    for group in &groups {
        let rows: Vec<_> = results.iter().filter(|r| key(r) == key(group)).collect();
        let sum = |k: &str| rows.iter().map(|r| number(r, k)).sum::<f64>();
        assert_eq!(number(group, "decision_points"), sum("decision_points"));
        assert_eq!(number(group, "decisions_right") + number(group, "decisions_wrong"), sum("decision_points"));
        assert!((number(group, "balanced_a") - sum("balanced_a") / rows.len() as f64).abs() < 1e-12);
        assert_eq!(number(group, "misjudged_basis"), sum("misjudged_basis"));
        assert_eq!(number(group, "misdecided_reward"), sum("misdecided_reward"));
    }
    // Every wrong answer has exactly one cause: the causes of the wrong judgements add up to the
    // states judged wrongly (states × (1 − r_A)), those of the decisions to the wrong decisions;
    // the oracle on the perceived home errs only by perception.
    for row in &results {
        let causes = |prefix: &str| -> f64 {
            row.iter().filter(|(k, _)| k.starts_with(prefix)).map(|(_, v)| v.parse::<f64>().unwrap()).sum()
        };
        let wrong = number(row, "states") * (1.0 - number(row, "r_a"));
        assert!((causes("misjudged_") - wrong).abs() < 1e-6, "{row:?}");
        assert_eq!(causes("misdecided_"), number(row, "decisions_wrong"), "{row:?}");
        if row["method"] == "analysis-oracle-perceived" {
            assert_eq!(causes("misjudged_"), number(row, "misjudged_perception"), "{row:?}");
        }
    }
    // A figure per habit, object set and split.
    for objects in ["all", "without_thermometer"] {
        for split in ["same_weather", "new_cues"] {
            let png = a.path().join(format!("curves_cool_and_airy_{objects}_{split}.png"));
            let image = image::open(&png).unwrap();
            assert_eq!((image.width(), image.height()), (1500, 420), "{}", png.display());
        }
    }
    // The tables the README shows, written by the command: one row per method of the summary,
    // one per habit × object set in the claims and the causes.
    let tables = |name: &str| std::fs::read_to_string(a.path().join("tables").join(name)).unwrap();
    assert_eq!(tables("methods.md").lines().count(), 2 + Variant::ALL.len());
    assert!(tables("methods.md").contains("| irl | "));
    assert_eq!(tables("claims.md").lines().count(), 2 + 2);
    assert!(tables("claims.md").contains("| cool_and_airy / no thermometer | "));
    assert_eq!(tables("errors.md").lines().count(), 2 + 1);
    // The runs' logs are kept.
    assert!(a.path().join("runs/cool_and_airy_seed1_new_observations.csv").exists());
    // The recording holds every curve and the claims, and rerun reads it.
    let rrd = a.path().join("experiment.rrd");
    let verify = rerun_cli().args(["rrd", "verify"]).arg(&rrd).output().unwrap();
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stderr));
    let listing = rerun_cli().args(["rrd", "print"]).arg(&rrd).output().unwrap();
    let listing = String::from_utf8_lossy(&listing.stdout);
    let mut plots: Vec<&str> = listing
        .lines()
        .filter(|line| line.contains("Scalars:scalars"))
        .filter_map(|line| line.split(" - ").nth(1))
        .filter(|entity| entity.starts_with("/experiment/cool_and_airy/"))
        .collect();
    plots.sort();
    plots.dedup();
    // One plot each of r_A, r_D and balanced accuracy (every method a line) per object set and
    // split.
    assert_eq!(plots.len(), 3 * 2 * 2, "{plots:?}");
    assert!(plots.contains(&"/experiment/cool_and_airy/all/same_weather/balanced_a"), "{plots:?}");
    assert!(plots.contains(&"/experiment/cool_and_airy/without_thermometer/new_cues/r_d"), "{plots:?}");
    assert!(listing.lines().any(|l| l.contains(" - /experiment/claims - ") && l.contains("TextDocument:text")));
    // And it opens with its layout (a blueprint store).
    assert!(listing.lines().any(|l| l.contains(" - /viewport - ")), "no blueprint in experiment.rrd");
}

#[test]
fn confidence_intervals_use_students_t() {
    // 1, 2, 3: mean 2, sample standard deviation 1, t(0.975, 2) = 4.303: 4.303 / √3.
    let (mean, half) = habitbot::eval::mean_ci(&[1.0, 2.0, 3.0]);
    assert!((mean - 2.0).abs() < 1e-12 && (half - 4.303 / 3f64.sqrt()).abs() < 1e-9, "{mean} ± {half}");
    assert_eq!(habitbot::eval::mean_ci(&[0.7]), (0.7, 0.0));
}

#[test]
fn a_bad_experiment_file_is_named_with_its_field() {
    let dir = crate::support::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "scenario = \"x.toml\"\nhabits = []\nseeds = 2\nobserve_days = 1\ntest_days = 1\nrepeats = 3\n",
    )
    .unwrap();
    let out = habitbot().args(["experiment", "--config"]).arg(&bad).args(["--out"]).arg(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.toml") && stderr.contains("repeats"), "{stderr}");
}

#[test]
fn reused_runs_are_read_and_a_learn_table_applies_to_every_method() {
    let dir = crate::support::tempdir().unwrap();
    let rows_of = |csv_text: &str| -> Vec<Vec<String>> {
        let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
        reader.records().map(|r| r.unwrap().iter().map(String::from).collect()).collect()
    };
    // By default `irl` learns without the filter and `irl-filter` with it, and on these runs the
    // filter drops samples (column 6): the two differ, so their equality below says that the
    // [learn] table reached `irl`, not that the filter does nothing here.
    let default_rows = rows_of(&run(dir.path()));
    let samples = |method: &str| -> Vec<usize> {
        default_rows.iter().filter(|r| r[3] == method).map(|r| r[6].parse().unwrap()).collect()
    };
    let (plain, filtered) = (samples("irl"), samples("irl-filter"));
    assert!(!plain.is_empty() && plain.len() == filtered.len());
    assert!(plain.iter().zip(&filtered).any(|(p, f)| f < p), "the filter drops nothing: {plain:?} {filtered:?}");
    // The same experiment with the regularity filter on for every method, on the runs just
    // simulated: `irl` is then `irl-filter`, row for row.
    let config = dir.path().join("with_filter.toml");
    let tiny = std::fs::read_to_string(repo("tests/fixtures/experiments/tiny.toml")).unwrap();
    let absolute = tiny.replace("../../../", &format!("{}/", repo("").display()));
    std::fs::write(&config, format!("{absolute}\n[learn]\nfilter = true\n")).unwrap();
    let again = |config: &std::path::Path| {
        habitbot()
            .args(["experiment", "--reuse-runs", "--config"])
            .arg(config)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap()
    };
    let out = again(&config);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = rows_of(&std::fs::read_to_string(dir.path().join("results.csv")).unwrap());
    let pick = |method: &str| -> Vec<Vec<String>> {
        rows.iter().filter(|r| r[3] == method).map(|r| [&r[..3], &r[4..]].concat()).collect()
    };
    assert!(!pick("irl").is_empty());
    assert_eq!(pick("irl"), pick("irl-filter"));
    // The runs are read, not simulated again: a spoilt log is named.
    let spoilt = dir.path().join("runs/cool_and_airy_seed1_same_truth.csv");
    std::fs::write(&spoilt, "not,a,log\n").unwrap();
    let out = again(&config);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cool_and_airy_seed1_same_truth.csv"), "{stderr}");
    // An unknown learning parameter is named with the file.
    std::fs::write(&config, format!("{absolute}\n[learn]\nfilters = true\n")).unwrap();
    let out = again(&config);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("with_filter.toml") && stderr.contains("filters"), "{stderr}");
}

#[test]
fn the_committed_tables_are_what_plot_experiment_writes_from_the_committed_summary() {
    // The README's experiment tables are these files (CI's .ci/check-readme compares them); here
    // the files are made again from the summary and report beside them, so none is typed.
    let out = crate::support::tempdir().unwrap();
    let status = habitbot()
        .args(["plot-experiment", "--summary", "docs/results/paper/summary.csv", "--out"])
        .arg(out.path())
        .current_dir(repo(""))
        .status()
        .unwrap();
    assert!(status.success());
    for name in ["methods.md", "claims.md", "errors.md"] {
        let made = std::fs::read_to_string(out.path().join("tables").join(name)).unwrap();
        let committed = std::fs::read_to_string(repo("docs/results/paper/tables").join(name)).unwrap();
        assert_eq!(made, committed, "docs/results/paper/tables/{name}: run the plot-experiment command again");
    }
}
