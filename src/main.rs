//! The `habitbot` command: parses arguments, calls the library, prints errors once.
//!
//! Exit codes: 0 done, 1 the run failed (an output that could not be written, a solver or a
//! thread that failed), 2 bad input (a file or an option; the message names it), 130
//! interrupted. Built without the `sim` feature it has only the commands that need no
//! simulator: `learn`, `score` and `irl solve`.

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;
use habitbot::Error;
use habitbot::habits::Method;

use cli::{Cli, Command, IrlCommand};
#[cfg(feature = "sim")]
use cli::{MapCommand, PatrolArgs, ScenarioCommand, WeatherCommand};
use commonware_allocator::mimalloc::MiMalloc;
#[cfg(feature = "sim")]
use habitbot::{Map, PatrolOptions, Scenario, log::RecordingTarget, run_patrol};

/// mimalloc rather than the system's allocator: learning allocates and frees matrices of a few
/// megabytes in a loop, which glibc maps and unmaps each time — a 90-day learn spent a third of
/// its time in page faults, two learns side by side most of theirs (docs/PERFORMANCE.md).
#[global_allocator]
static ALLOCATOR: MiMalloc = MiMalloc::new(habitbot::ALLOCATOR);

fn main() -> ExitCode {
    let cli = Cli::parse();
    let interrupt = interrupt_flag();
    match run(cli, &interrupt) {
        Ok(()) if interrupt.load(Ordering::Relaxed) => ExitCode::from(130),
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("habitbot: error: {error}");
            let mut source = std::error::Error::source(&error);
            while let Some(cause) = source {
                eprintln!("  caused by: {cause}");
                source = cause.source();
            }
            ExitCode::from(if error.is_bad_input() { 2 } else { 1 })
        }
    }
}

/// `habitbot import`: the log and its report (JSON), or with `suggest` a mapping (TOML).
fn import(
    from: cli::FromArg,
    mapping: Option<&std::path::Path>,
    every: &str,
    out: Option<&std::path::Path>,
    suggest: bool,
    files: &[PathBuf],
) -> Result<(), Error> {
    use habitbot::obslog::import;
    let format = match from {
        cli::FromArg::HomeAssistant => import::HistoryFormat::HomeAssistant,
        cli::FromArg::Events => import::HistoryFormat::Events,
    };
    if suggest {
        // Event files' local times are read as UTC here: the suggestion needs only the states.
        let changes = import::read_all(files, format, chrono_tz::UTC)?;
        print!("{}", import::suggest(&changes));
        return Ok(());
    }
    // clap asks for both unless --suggest-mapping is given.
    let (Some(mapping), Some(out)) = (mapping, out) else {
        return Err(Error::Option { option: "mapping", problem: "--mapping and --out are needed to import".into() });
    };
    let every_secs = import::parse_every(every)?;
    let mapping = import::Mapping::load(mapping)?;
    let changes = import::read_all(files, format, mapping.zone)?;
    let report = import::import(files, &changes, &mapping, every_secs, out)?;
    for object in report.objects.iter().filter(|o| o.between_grid_instants > 0) {
        eprintln!(
            "habitbot: {}: {} of its {} changes fall between two instants of the {every} grid (changed and changed back); \
             rows at those changes keep them (a grid of {:.0} s or finer would on its own)",
            object.name,
            object.between_grid_instants,
            object.changes,
            object.shortest_gap_secs.unwrap_or(0.0)
        );
    }
    print_line(&to_json(&report)?);
    Ok(())
}

/// A flag Ctrl-C sets, so that long runs end cleanly with their outputs readable.
fn interrupt_flag() -> std::sync::Arc<AtomicBool> {
    let interrupt = std::sync::Arc::new(AtomicBool::new(false));
    #[cfg(feature = "sim")]
    {
        let flag = std::sync::Arc::clone(&interrupt);
        // A failed handler only means Ctrl-C ends the process the hard way.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    interrupt
}

#[cfg_attr(not(feature = "sim"), expect(unused_variables, reason = "only the simulator's commands are interrupted"))]
fn run(cli: Cli, interrupt: &AtomicBool) -> Result<(), Error> {
    match cli.command {
        Command::Learn { log, out, method, config, days } => learn(&log, &out, method.0, config, days),
        Command::Import { from, mapping, every, out, suggest_mapping, files } => {
            import(from, mapping.as_deref(), &every, out.as_deref(), suggest_mapping, &files)
        }
        Command::Score { model, log, truth, habit, from_day } => {
            habitbot::check_days("from-day", from_day)?;
            let warnings = match truth.zip(habit) {
                Some((truth, habit)) => {
                    let (score, warnings) = habitbot::run::score_from_logs(&model, &log, &truth, &habit, from_day)?;
                    print_line(&to_json(&score)?);
                    warnings
                }
                None => {
                    let (score, warnings) = habitbot::run::score_on_log(&model, &log, from_day)?;
                    print_line(&to_json(&score)?);
                    warnings
                }
            };
            warn_of(&log, &warnings);
            Ok(())
        }
        Command::Decide { model, log, from_day } => {
            habitbot::check_days("from-day", from_day)?;
            let (decisions, warnings) = habitbot::run::decide_from_log(&model, &log, from_day)?;
            for decision in decisions {
                print_line(&serde_json::to_string(&decision).map_err(Error::Print)?);
            }
            warn_of(&log, &warnings);
            Ok(())
        }
        Command::Irl { command: IrlCommand::Solve { diffs } } => {
            let diffs = habitbot::habits::read_diffs(&diffs)?;
            print_line(&to_json(&habitbot::habits::max_margin(&diffs)?)?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Map { command: MapCommand::Info { map } } => {
            let map = Map::load(&map)?;
            // The regions for the TurtleBot3 Burger every scenario starts from, as its planner
            // keeps it from walls (its radius and the default footprint padding).
            let spec = habitbot::sim::RobotModel::default().spec();
            let radius_m = habitbot::nav::NavConfig::default().inscribed_radius_m(&spec);
            print_line(&to_json(&map.info(radius_m))?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Scenario { command: ScenarioCommand::New { map, out, objects, seed, weather, force } } => {
            let objects = objects.into_iter().map(cli::KindArg::kind).collect();
            let request = habitbot::run::NewScenario { map, out, objects, seed, weather, force };
            print_line(&to_json(&habitbot::run::new_scenario(&request)?)?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Weather { command: WeatherCommand::Info { file, mapping, max_gap_hours } } => {
            if !(max_gap_hours.is_finite() && max_gap_hours > 0.0) {
                let problem = format!("{max_gap_hours} h; it must be > 0");
                return Err(Error::Option { option: "max-gap-hours", problem });
            }
            let mapping = mapping.map(|m| habitbot::household::CsvMapping::from_toml_file(&m)).transpose()?;
            let trace = habitbot::household::read_weather(&file, mapping.as_ref(), max_gap_hours)?;
            print_line(&to_json(trace.info())?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Patrol(args) => patrol(args, interrupt),
        #[cfg(feature = "sim")]
        Command::RenderFixtures { out, count, seed } => {
            let mut rng = habitbot::seed::rng_for(seed, habitbot::seed::Stream::Camera);
            let labels = habitbot::perception::write_fixtures(&out, count, &mut rng)?;
            eprintln!("habitbot: {} patches and labels.csv in {}", labels.len(), out.display());
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Classify { kind, files } => classify(kind.kind(), &files),
        #[cfg(feature = "sim")]
        Command::Experiment { command: Some(cli::ExperimentCommand::Merge { out, shards, no_blueprint }), .. } => {
            let started = std::time::Instant::now();
            let run = habitbot::run::merge_shards(&shards, &out, !no_blueprint)?;
            report_experiment(&run, &out, started)
        }
        #[cfg(feature = "sim")]
        Command::Experiment { command: None, config, out, shard, shards, plan, reuse_runs, no_blueprint } => {
            // clap requires both unless a subcommand is given (and --out unless --plan).
            let config = config.unwrap_or_default();
            match (shards, shard) {
                (Some(0), _) => {
                    return Err(Error::Option { option: "shards", problem: "0: there must be at least one".into() });
                }
                (Some(n), Some(s)) if n != s.count => {
                    let problem = format!("{n}, but --shard {s} says {}", s.count);
                    return Err(Error::Option { option: "shards", problem });
                }
                _ => {}
            }
            let shard = match shard {
                Some(shard) => Some(shard),
                None => habitbot::run::Shard::from_environment(shards)
                    .map_err(|problem| Error::Option { option: "shard", problem })?,
            };
            if let (None, Some(n), false) = (shard, shards, plan) {
                // A plan for N shards needs no index; a run does.
                let problem = format!("{n} without a shard index: give --shard I/{n}, or run in a job array");
                return Err(Error::Option { option: "shards", problem });
            }
            if plan {
                let experiment = habitbot::run::read_experiment(&config)?;
                let count = shard.map_or(shards.unwrap_or(1), |s| s.count);
                let jobs = habitbot::run::jobs(&experiment).len();
                if count > jobs {
                    let problem = format!("{count} shards for {jobs} jobs: {} of them would have none", count - jobs);
                    return Err(Error::Option { option: "shards", problem });
                }
                print_line(&to_json(&habitbot::run::plan(&experiment, count, shard))?);
                return Ok(());
            }
            if reuse_runs && shard.is_some() {
                let problem = "a shard simulates its own runs (their logs are not checked against the experiment)";
                return Err(Error::Option { option: "reuse-runs", problem: problem.into() });
            }
            if no_blueprint && shard.is_some() {
                // Ignoring it would leave the merged recording with a layout the user declined.
                let problem = "a shard writes no experiment.rrd: give it to `experiment merge`";
                return Err(Error::Option { option: "no-blueprint", problem: problem.into() });
            }
            let out = out.unwrap_or_default();
            let runs = if reuse_runs { habitbot::run::Runs::Reuse } else { habitbot::run::Runs::Simulate };
            match shard {
                Some(shard) => experiment_shard(&config, &out, shard, runs),
                None => experiment(&config, &out, runs, !no_blueprint),
            }
        }
        #[cfg(feature = "sim")]
        Command::PlotExperiment { summary: summary_path, out } => {
            let summary = habitbot::run::read_summary(&summary_path)?;
            std::fs::create_dir_all(&out).map_err(|error| Error::Write { path: out.clone(), error })?;
            for figure in habitbot::eval::plot_curves(&summary, &out)? {
                eprintln!("habitbot: {}", figure.display());
            }
            // The tables are of the longest observation, as the experiment writes them; the
            // claims are in the report beside the summary.
            let days = summary.iter().map(|r| r.days).max().unwrap_or(0);
            let report = summary_path.with_file_name("report.json");
            let claims = if report.exists() {
                habitbot::run::read_claims(&report)?
            } else {
                eprintln!("habitbot: warning: no {} beside the summary: claims.md lists no claims", report.display());
                Vec::new()
            };
            for table in habitbot::eval::experiment_tables(&summary, &claims, days).write(&out.join("tables"))? {
                eprintln!("habitbot: {}", table.display());
            }
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::EvaluatePerception { fixtures: Some(dir), .. } => {
            #[derive(serde::Serialize)]
            struct KindScore {
                kind: habitbot::vocab::ObjectKind,
                score: habitbot::eval::Score,
            }
            let scores: Vec<KindScore> = habitbot::eval::evaluate_labelled(&dir)?
                .into_iter()
                .map(|(kind, score)| KindScore { kind, score })
                .collect();
            print_line(&to_json(&scores)?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::EvaluatePerception { count, robustness, seed, fixtures: None } => {
            let mut rng = habitbot::seed::rng_for(seed, habitbot::seed::Stream::Camera);
            print_line(&to_json(&habitbot::eval::evaluate(count, robustness, &mut rng))?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Demo { scenario, seed, recording } => demo(&scenario, seed, &recording, interrupt),
        #[cfg(feature = "sim")]
        Command::LocalisationTrial { scenario, trials, seed, global, out } => {
            localisation_trial(&scenario, habitbot::run::TrialOptions { trials, seed, global }, out, interrupt)
        }
    }
}

fn learn(
    log: &std::path::Path,
    out: &std::path::Path,
    method: Method,
    config: Option<PathBuf>,
    days: Option<f64>,
) -> Result<(), Error> {
    if let Some(days) = days {
        habitbot::check_days("days", days)?;
    }
    let config = config.map(|c| habitbot::habits::LearnConfig::from_toml_file(&c)).transpose()?.unwrap_or_default();
    let report = habitbot::run::learn_from_log(log, method, &config, days)?;
    habitbot::write_json(out, &report)?;
    warn_of(log, &report.warnings);
    eprintln!("habitbot: cues: {}", report.cues.join(", "));
    let s = &report.samples;
    eprintln!(
        "habitbot: {} footprints and {} agreeable samples, {} kept, {} dropped; {} -> {}",
        s.footprints,
        s.agreeable,
        s.kept,
        s.dropped,
        report.fitted(),
        out.display()
    );
    Ok(())
}

#[cfg(feature = "sim")]
fn experiment(
    config: &std::path::Path,
    out: &std::path::Path,
    runs: habitbot::run::Runs,
    blueprint: bool,
) -> Result<(), Error> {
    let started = std::time::Instant::now();
    let experiment = habitbot::run::read_experiment(config)?;
    let run = habitbot::run::run_experiment(&experiment, out, runs, blueprint)?;
    report_experiment(&run, out, started)
}

#[cfg(feature = "sim")]
fn experiment_shard(
    config: &std::path::Path,
    out: &std::path::Path,
    shard: habitbot::run::Shard,
    runs: habitbot::run::Runs,
) -> Result<(), Error> {
    let started = std::time::Instant::now();
    let experiment = habitbot::run::read_experiment(config)?;
    let run = habitbot::run::run_shard(&experiment, out, shard, runs)?;
    if run.skipped {
        eprintln!(
            "habitbot: shard {} ({} jobs) is already done in {}: not run again",
            run.shard,
            run.jobs,
            out.display()
        );
    } else {
        eprintln!(
            "habitbot: shard {} ({} jobs) in {:.0} s: {}",
            run.shard,
            run.jobs,
            started.elapsed().as_secs_f64(),
            out.display()
        );
    }
    Ok(())
}

/// Prints what an experiment came to: its claims, and where the results are.
#[cfg(feature = "sim")]
fn report_experiment(
    run: &habitbot::run::ExperimentRun,
    out: &std::path::Path,
    started: std::time::Instant,
) -> Result<(), Error> {
    for c in &run.claims {
        print_line(&format!(
            "{} / {} vs {}: r_A on seen cues {} ({:+.3} ± {:.3}); r_D on new cues {} ({:+.3} ± {:.3})",
            c.habit,
            c.objects,
            c.baseline,
            c.r_a_on_seen_cues,
            c.same_weather_r_a_diff.0,
            c.same_weather_r_a_diff.1,
            c.r_d_on_new_cues,
            c.new_cues_r_d_diff.0,
            c.new_cues_r_d_diff.1
        ));
    }
    if !run.not_learned.is_empty() {
        eprintln!(
            "habitbot: {} models could not be learned (too little seen; each with its reason in report.json)",
            run.not_learned.len()
        );
    }
    eprintln!(
        "habitbot: {} results from {} runs, {} figures, in {:.0} s: {}",
        run.rows.len(),
        run.runs,
        run.figures.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

#[cfg(feature = "sim")]
fn demo(
    scenario: &std::path::Path,
    seed: Option<u64>,
    recording: &cli::RecordingArgs,
    interrupt: &AtomicBool,
) -> Result<(), Error> {
    let scenario = Scenario::load(scenario)?;
    let mut scenario = match seed {
        Some(seed) => scenario.with_seed(seed),
        None => scenario,
    };
    let content = recording.apply(&mut scenario, cli::RecordingDefaults::Demo)?;
    let started = std::time::Instant::now();
    let out = PathBuf::from("out/demo");
    let report = habitbot::run::run_demo(&scenario, &PathBuf::from("out/demo.rrd"), content, &out, interrupt)?;
    print_line(&report.table());
    print_line(habitbot::run::DemoReport::LEGEND);
    eprintln!(
        "habitbot: {:.0} s; recording of the IRL robot in out/demo.rrd (open it with `rerun out/demo.rrd`), \
         report and logs in out/demo/",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(feature = "sim")]
fn localisation_trial(
    scenario: &std::path::Path,
    options: habitbot::run::TrialOptions,
    out: Option<PathBuf>,
    interrupt: &AtomicBool,
) -> Result<(), Error> {
    let scenario = Scenario::load(scenario)?;
    let summary = habitbot::run::run_localisation_trials(&scenario, &options, interrupt)?;
    let json = to_json(&summary)?;
    if let Some(path) = &out {
        habitbot::write_text(path, &json)?;
    }
    print_line(&json);
    Ok(())
}

#[cfg(feature = "sim")]
fn patrol(args: PatrolArgs, interrupt: &AtomicBool) -> Result<(), Error> {
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(seed) = args.seed {
        scenario = scenario.with_seed(seed);
    }
    let content = args.recording.apply(&mut scenario, cli::RecordingDefaults::Patrol)?;
    let recording = if args.spawn {
        RecordingTarget::Spawn
    } else if let Some(url) = args.connect {
        RecordingTarget::Connect(url)
    } else {
        RecordingTarget::File(args.rrd.unwrap_or_else(|| PathBuf::from(format!("out/{}.rrd", scenario.file.name))))
    };
    let options = PatrolOptions {
        days: args.days,
        recording: Some(recording),
        content,
        progress: true,
        observations: args.observations,
        truth: args.truth,
        occupant_log: args.occupant_log,
        learn: (args.learn || args.act_after_days.is_some()).then(|| habitbot::run::LearnPlan {
            method: args.method.0,
            config: habitbot::habits::LearnConfig::default(),
            act_after_days: args.act_after_days,
            relearn_every_days: args.relearn_every_days,
            save_to: None,
        }),
        act_with: None,
    };
    let summary = run_patrol(&scenario, &options, interrupt)?;
    let json = to_json(&summary)?;
    if let Some(path) = &args.summary {
        habitbot::write_text(path, &json)?;
    }
    print_line(&json);
    Ok(())
}

/// Why one file could not be classified.
#[cfg(feature = "sim")]
#[derive(Debug, thiserror::Error)]
enum ClassifyError {
    /// Not an image the `image` crate reads.
    #[error("cannot read the image: {0}")]
    Image(image::ImageError),
    /// An image, but not a camera patch.
    #[error(transparent)]
    Patch(habitbot::perception::PatchError),
}

/// Classifies each file, printing a JSON line for each that could be read and an error for
/// each that could not; fails at the end if any could not.
#[cfg(feature = "sim")]
fn classify(kind: habitbot::vocab::ObjectKind, files: &[PathBuf]) -> Result<(), Error> {
    let mut failed = 0;
    for file in files {
        let percept = image::open(file)
            .map_err(ClassifyError::Image)
            .and_then(|img| habitbot::perception::classify(kind, &img.to_rgb8()).map_err(ClassifyError::Patch));
        match percept {
            Ok(percept) => {
                let mut line = serde_json::to_value(percept).map_err(Error::Print)?;
                if let Some(fields) = line.as_object_mut() {
                    fields.insert("file".into(), file.display().to_string().into());
                }
                print_line(&line.to_string());
            }
            Err(error) => {
                eprintln!("habitbot: error: {}: {error}", file.display());
                failed += 1;
            }
        }
    }
    if failed > 0 { Err(Error::Unclassified { failed, total: files.len() }) } else { Ok(()) }
}

/// Prints each of `warnings` about the log at `log` to standard error.
fn warn_of(log: &std::path::Path, warnings: &[String]) {
    for warning in warnings {
        eprintln!("habitbot: warning: {}: {warning}", log.display());
    }
}

/// Prints a line to standard output; a reader that went away (`| head`) is not an error.
fn print_line(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{text}");
}

fn to_json(value: &impl serde::Serialize) -> Result<String, Error> {
    serde_json::to_string_pretty(value).map_err(Error::Print)
}
