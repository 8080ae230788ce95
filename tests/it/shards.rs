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
    let mut written: Vec<String> = std::fs::read_dir(&whole)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|name| name != "runs" && name != "experiment.rrd" && name != "tables")
        .collect();
    // The tables too, in their folder.
    written.extend(["tables/methods.md", "tables/claims.md", "tables/errors.md"].map(String::from));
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
    // A shard killed before its manifest (its claim and part of its rows left) is not another's
    // to take over, and runs again to the same rows.
    let crashed = dir.path().join("crashed-1");
    copy_folder(&shards_of_two[1], &crashed);
    std::fs::remove_file(crashed.join("shard.json")).unwrap();
    std::fs::write(crashed.join("results.csv"), "habit,objects\ncut short").unwrap();
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&crashed), "--shard", "0/2"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("is shard 1/2's"), "{stderr}");
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&crashed), "--shard", "1/2"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(!stderr.contains("already done"), "{stderr}");
    let rows = |folder: &Path| std::fs::read(folder.join("results.csv")).unwrap();
    assert_eq!(rows(&crashed), rows(&shards_of_two[1]));
    // Finished, it is refused to a config whose habit file was edited (a comment added), with
    // what to do; a shard and an unsharded run do not share a folder either way.
    let edited_habit = dir.path().join("edited/cool_and_airy.toml");
    std::fs::create_dir_all(edited_habit.parent().unwrap()).unwrap();
    let habit = std::fs::read_to_string(repo("assets/habits/cool_and_airy.toml")).unwrap();
    std::fs::write(&edited_habit, format!("{habit}\n# edited\n")).unwrap();
    let edited_config = dir.path().join("edited.toml");
    let text = std::fs::read_to_string(repo(TINY)).unwrap();
    let text = text.replace("\"../../../assets/habits/cool_and_airy.toml", &format!("\"{}", path(&edited_habit)));
    std::fs::write(&edited_config, text.replace("\"../../../", &format!("\"{}/", repo("").display()))).unwrap();
    let (code, stderr) = experiment(&["--config", path(&edited_config), "--out", path(&crashed), "--shard", "1/2"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("another experiment or binary") && stderr.contains("delete the folder"), "{stderr}");
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&whole), "--shard", "0/2"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("summary.csv: is an unsharded experiment's"), "{stderr}");
    let (code, stderr) = experiment(&["--config", TINY, "--out", path(&crashed)]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("shard.json: is a shard's"), "{stderr}");
    assert_eq!(rows(&crashed), rows(&shards_of_two[1]));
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

#[test]
fn options_a_run_would_ignore_are_refused() {
    // A shard simulates its runs and writes no experiment.rrd …
    for (option, message) in
        [("--reuse-runs", "a shard simulates its own runs"), ("--no-blueprint", "give it to `experiment merge`")]
    {
        let (code, stderr) = experiment(&["--config", TINY, "--out", "out/never", "--shard", "0/2", option]);
        assert_eq!(code, Some(2), "{option}: {stderr}");
        assert!(stderr.contains(message), "{option}: {stderr}");
    }
    // … and a plan runs nothing.
    let (code, stderr) = experiment(&["--config", TINY, "--plan", "--no-blueprint"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("cannot be used with"), "{stderr}");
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
            // A task resubmitted alone is an array of one: the count must come from the script.
            "--shards \"$SHARDS\"",
            "CONFIG=${CONFIG:-assets/experiments/paper.toml}",
            "--out \"$OUT/shard-${SLURM_ARRAY_TASK_ID}\"",
            "OUT=${OUT:-out/paper-shards}",
            // The merge after every task, and cancelled (not left pending) if one fails.
            "--dependency=afterok:",
            "--kill-on-invalid-dep=yes",
            "experiment merge --out out/paper out/paper-shards/shard-*",
        ],
    );
    // The array's range is the shards' count: 0 … SHARDS − 1.
    let sbatch = read("assets/sweeps/paper.sbatch");
    let value = |prefix: &str| {
        let line = sbatch.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no {prefix}"));
        line[prefix.len()..].trim_end_matches('}').to_string()
    };
    let shards: usize = value("SHARDS=${SHARDS:-").parse().unwrap();
    assert_eq!(value("#SBATCH --array=0-").parse::<usize>().unwrap() + 1, shards);

    // The Indexed Job: as many completions as --shards, each index into a folder of its own on
    // the claim it defines, retried per index, one pod per index at a time.
    let documents: Vec<serde_yaml_ng::Value> =
        serde_yaml_ng::Deserializer::from_str(&read("assets/sweeps/paper-job.yaml"))
            .map(|d| <serde_yaml_ng::Value as serde::Deserialize>::deserialize(d).unwrap())
            .collect();
    let kind = |k: &str| documents.iter().find(|d| d["kind"].as_str() == Some(k)).unwrap_or_else(|| panic!("no {k}"));
    let (job, claim) = (&kind("Job")["spec"], kind("PersistentVolumeClaim"));
    assert_eq!(job["completionMode"].as_str(), Some("Indexed"));
    assert_eq!(job["podReplacementPolicy"].as_str(), Some("Failed"));
    assert!(job["backoffLimitPerIndex"].as_u64().is_some_and(|n| n >= 1));
    let pod = &job["template"]["spec"];
    assert_eq!(pod["restartPolicy"].as_str(), Some("Never"), "backoffLimitPerIndex needs it");
    let shard = &pod["containers"][0];
    let command = shard["args"][0].as_str().unwrap();
    let completions = job["completions"].as_u64().unwrap();
    assert!(command.contains(&format!("--shards {completions} ")), "{command}");
    assert!(command.contains("--config assets/experiments/paper.toml"), "{command}");
    assert!(command.contains("--out /results/paper-shards/shard-$(JOB_COMPLETION_INDEX)"), "{command}");
    assert_eq!(shard["volumeMounts"][0]["mountPath"].as_str(), Some("/results"));
    let claim_name = claim["metadata"]["name"].as_str();
    assert_eq!(pod["volumes"][0]["persistentVolumeClaim"]["claimName"].as_str(), claim_name);
    assert_eq!(claim["spec"]["accessModes"][0].as_str(), Some("ReadWriteMany"), "every pod writes to it");

    // The merge: every index's folder, on the same claim, not retried.
    let merge: serde_yaml_ng::Value = serde_yaml_ng::from_str(&read("assets/sweeps/paper-merge.yaml")).unwrap();
    assert_eq!(merge["spec"]["backoffLimit"].as_u64(), Some(0));
    let merge_pod = &merge["spec"]["template"]["spec"];
    let command = merge_pod["containers"][0]["args"][0].as_str().unwrap();
    assert!(command.contains("experiment merge --out /results/paper"));
    for i in 0..completions {
        assert!(command.contains(&format!("/results/paper-shards/shard-{i}")), "the merge lacks shard {i}");
    }
    assert_eq!(merge_pod["volumes"][0]["persistentVolumeClaim"]["claimName"].as_str(), claim_name);
    // Both run the image the Dockerfile builds, from the folder it puts the binary in.
    let workdir = shard["workingDir"].as_str().unwrap();
    assert_eq!(merge_pod["containers"][0]["workingDir"].as_str(), Some(workdir));
    holds(
        "assets/sweeps/Dockerfile",
        &[&format!("WORKDIR {workdir}\n"), "/release/habitbot habitbot\n", "COPY assets assets", "COPY maps maps"],
    );

    let sweeps = read("docs/SWEEPS.md");
    assert!(sweeps.contains("--shard {}/4 ::: 0 1 2 3") && sweeps.contains("--joblog"));
    assert!(sweeps.contains("--resume-failed"), "plain --resume would not run a failed shard again");
}
