//! Experiments in shards: each shard a process of its own, as a scheduler starts them; merged,
//! they give the unsharded run's outputs.

use std::path::{Path, PathBuf};

use crate::support::{habitbot, repo, rerun_cli, run, tempdir};

const TINY: &str = "tests/fixtures/experiments/tiny.toml";

/// Runs `args` (an `experiment` command line) from the repository's top folder; exit code and
/// standard error.
fn experiment(args: &[&str]) -> (Option<i32>, String) {
    let mut all = vec!["experiment"];
    all.extend_from_slice(args);
    run(&all)
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs shard `i` of `n` of the tiny experiment into `dir/shard-i`.
fn shard(dir: &Path, i: usize, n: usize) -> PathBuf {
    let out = dir.join(format!("shard-{i}"));
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&out), "--shard", &format!("{i}/{n}")]);
    assert_eq!(code, Some(0), "{stderr}");
    out
}

fn merge(out: &Path, shards: &[PathBuf]) -> (Option<i32>, String) {
    let mut args = vec!["merge", "--out", path(out)];
    args.extend(shards.iter().map(|s| path(s)));
    experiment(&args)
}

#[test]
fn one_two_and_three_shards_merge_to_what_the_unsharded_run_writes() {
    let dir = tempdir().unwrap();
    let whole = dir.path().join("whole");
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&whole)]);
    assert_eq!(code, Some(0), "{stderr}");
    let written: Vec<String> = std::fs::read_dir(&whole)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|name| name != "runs" && name != "experiment.rrd")
        .collect();
    assert!(written.iter().any(|n| n.ends_with(".png")) && written.contains(&"report.json".to_string()));
    let mut shards_of_two = Vec::new();
    for n in 1..=3 {
        // The tiny experiment has two jobs: with three shards one of them has none.
        let shards: Vec<PathBuf> = (0..n).map(|i| shard(&dir.path().join(format!("of{n}")), i, n)).collect();
        let merged = dir.path().join(format!("merged{n}"));
        let (code, stderr) = merge(&merged, &shards);
        assert_eq!(code, Some(0), "{n} shards: {stderr}");
        for name in &written {
            let (a, b) = (std::fs::read(whole.join(name)).unwrap(), std::fs::read(merged.join(name)).unwrap());
            assert!(a == b, "{n} shards: {name} differs from the unsharded run's");
        }
        let compare = rerun_cli()
            .args(["rrd", "compare"])
            .arg(whole.join("experiment.rrd"))
            .arg(merged.join("experiment.rrd"))
            .output()
            .unwrap();
        assert!(compare.status.success(), "{n} shards: {}", String::from_utf8_lossy(&compare.stderr));
        if n == 2 {
            shards_of_two = shards;
        }
    }

    // A shard done is not run again: its results stay as they were, and it says so.
    let before = std::fs::metadata(shards_of_two[1].join("results.csv")).unwrap().modified().unwrap();
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&shards_of_two[1]), "--shard", "1/2"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("shard 1/2 (1 jobs) is already done"), "{stderr}");
    assert_eq!(std::fs::metadata(shards_of_two[1].join("results.csv")).unwrap().modified().unwrap(), before);

    let refused = |shards: &[PathBuf], names: &[&str]| {
        let (code, stderr) = merge(&dir.path().join("refused"), shards);
        assert_eq!(code, Some(2), "{stderr}");
        for name in names {
            assert!(stderr.contains(name), "{name} not in: {stderr}");
        }
        assert!(!dir.path().join("refused/results.csv").exists());
    };
    // A folder holding another shard is kept, and the run refused.
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&shards_of_two[1]), "--shard", "0/2"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("holds shard 1/2 of this experiment"), "{stderr}");
    assert_eq!(std::fs::metadata(shards_of_two[1].join("results.csv")).unwrap().modified().unwrap(), before);
    // The merge's output may not be a shard's folder.
    let (code, stderr) = merge(&shards_of_two[0], &shards_of_two);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("is one of the shards"), "{stderr}");
    // A shard missing, a shard given twice.
    refused(&shards_of_two[..1], &["shard 1/2 missing"]);
    let copy = dir.path().join("copy-of-0");
    copy_folder(&shards_of_two[0], &copy);
    refused(
        &[shards_of_two[0].clone(), copy.clone(), shards_of_two[1].clone()],
        &["shard 0/2 given twice", "copy-of-0"],
    );
    // A shard of another experiment: one seed fewer (its shard 1/2 has no job, so it is quick).
    let other_config = dir.path().join("other.toml");
    let text = std::fs::read_to_string(repo(TINY)).unwrap().replace("seeds = 2", "seeds = 1");
    let text = text.replace("\"../../../", &format!("\"{}/", repo("").display()));
    std::fs::write(&other_config, text).unwrap();
    let other = dir.path().join("other-1");
    let (code, stderr) = experiment(&["--config", path(&other_config), "--out", path(&other), "--shard", "1/2"]);
    assert_eq!(code, Some(0), "{stderr}");
    refused(&[shards_of_two[0].clone(), other.clone()], &["other-1", "another experiment"]);
    // A shard of another count; a folder with no shard; a results.csv cut short.
    refused(&[shards_of_two[0].clone(), dir.path().join("of3/shard-1")], &["one of 3"]);
    refused(&[shards_of_two[0].clone(), dir.path().join("whole")], &["whole", "no finished shard"]);
    let results = copy.join("results.csv");
    let cut = std::fs::read_to_string(&results).unwrap();
    std::fs::write(&results, &cut[..cut.len() / 2]).unwrap();
    refused(&[copy.clone(), shards_of_two[1].clone()], &["copy-of-0", "results.csv"]);
}

fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

/// The plan's JSON for `args`, with `env` set.
fn plan(args: &[&str], env: &[(&str, &str)]) -> serde_json::Value {
    let out = habitbot()
        .args(["experiment", "--plan"])
        .args(args)
        .envs(env.iter().copied())
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_study_plan_gives_every_job_to_one_shard_of_a_balanced_array() {
    let study = plan(&["--config", "assets/experiments/study.toml", "--shards", "100"], &[]);
    // 4 habits × 200 seeds; each job simulates 7 + 7 days, then 7 more of new cues.
    assert_eq!((study["jobs"].as_u64(), study["simulations"].as_u64()), (Some(800), Some(1600)));
    assert_eq!(study["simulated_days"].as_f64(), Some(800.0 * 21.0));
    let shards = study["shards"].as_array().unwrap();
    assert_eq!(shards.len(), 100);
    let mut seen = vec![0; 800];
    for shard in shards {
        let runs = shard["runs"].as_array().unwrap();
        assert_eq!((shard["jobs"].as_u64(), runs.len()), (Some(8), 8), "{}", shard["shard"]);
        for job in runs {
            seen[job["job"].as_u64().unwrap() as usize] += 1;
        }
        // Shards hold jobs of every habit (job j goes to shard j mod 100; 200 seeds per habit).
        let habits: std::collections::BTreeSet<&str> = runs.iter().map(|r| r["habit"].as_str().unwrap()).collect();
        assert_eq!(habits.len(), 4, "{}", shard["shard"]);
    }
    assert!(seen.iter().all(|&k| k == 1), "every job in exactly one shard");
    // The shard from a Slurm array task's environment: the whole array 0-7 …
    let array = [("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "7"), ("SLURM_ARRAY_TASK_COUNT", "8")];
    let slurm =
        plan(&["--config", "assets/experiments/paper.toml"], &[&[("SLURM_ARRAY_TASK_ID", "3")], &array[..]].concat());
    assert_eq!((slurm["shard_count"].as_u64(), slurm["this_shard"].as_str()), (Some(8), Some("3/8")));
    assert_eq!(slurm["shards"][3]["jobs"].as_u64(), Some(10));
    // … and task 2 resubmitted alone (`--array=2`: an array of one), which needs the count.
    let alone = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_MIN", "2"),
        ("SLURM_ARRAY_TASK_MAX", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
    ];
    let resubmitted = plan(&["--config", "assets/experiments/paper.toml", "--shards", "4"], &alone);
    assert_eq!(resubmitted["this_shard"].as_str(), Some("2/4"));
    refused_in(&alone, "give --shards N");
    // An Indexed Job's index alone says too little.
    refused_in(&[("JOB_COMPLETION_INDEX", "1")], "--shards N");
}

/// A run of the tiny experiment with `env` set is refused (exit 2) with `message`.
fn refused_in(env: &[(&str, &str)], message: &str) {
    let out = habitbot()
        .args(["experiment", "--config", TINY, "--out", "out/never"])
        .envs(env.iter().copied())
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(message), "{env:?}");
}

#[test]
fn the_sweep_scripts_hold_what_their_schedulers_need() {
    let read = |p: &str| std::fs::read_to_string(repo(p)).unwrap();
    let holds = |file: &str, needed: &[&str]| {
        let text = read(file);
        for needed in needed {
            assert!(text.contains(needed), "{file} lacks {needed}");
        }
    };
    holds(
        "assets/sweeps/paper.sbatch",
        &[
            "#SBATCH --array=0-3",
            "--config assets/experiments/paper.toml",
            // A task resubmitted alone is an array of one: the count must come from the script.
            "--shards 4",
            "shard-${SLURM_ARRAY_TASK_ID}",
            "--dependency=afterok:",
            "experiment merge --out out/paper out/paper-shards/shard-*",
        ],
    );
    holds(
        "assets/sweeps/paper-job.yaml",
        &[
            "kind: Job",
            "completionMode: Indexed",
            "completions: 4",
            "--shards 4",
            "shard-$(JOB_COMPLETION_INDEX)",
            "--config assets/experiments/paper.toml",
        ],
    );
    let merge = read("assets/sweeps/paper-merge.yaml");
    assert!(merge.contains("experiment merge --out /results/paper"));
    for i in 0..4 {
        assert!(merge.contains(&format!("/results/paper-shards/shard-{i}")), "the merge lacks shard {i}");
    }
    let sweeps = read("docs/SWEEPS.md");
    assert!(sweeps.contains("--shard {}/4 ::: 0 1 2 3") && sweeps.contains("--joblog"));
    assert!(sweeps.contains("--resume-failed"), "plain --resume would not run a failed shard again");
}
