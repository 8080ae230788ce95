//! The `habitbot` command: parses arguments, calls the library, prints errors once.
//!
//! Exit codes: 0 done, 1 the run failed (an output that could not be written, a solver or a
//! thread that failed), 2 bad input (a file or an option; the message names it), 130
//! interrupted. Built without the `sim` feature it has only the commands that need no
//! simulator: `learn`, `score` and `irl solve`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use habitbot::Error;
use habitbot::habits::Method;
#[cfg(feature = "sim")]
use habitbot::{Map, PatrolOptions, Scenario, log::RecordingTarget, run_patrol};

/// A testbed for personalised home robots: a simulated TurtleBot patrols a home and records it.
#[derive(Parser)]
#[command(name = "habitbot", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    #[cfg(feature = "sim")]
    /// Inspect map_server maps.
    Map {
        #[command(subcommand)]
        command: MapCommand,
    },
    #[cfg(feature = "sim")]
    /// Inspect weather files (CSV station records or EnergyPlus EPW).
    Weather {
        #[command(subcommand)]
        command: WeatherCommand,
    },
    #[cfg(feature = "sim")]
    /// Patrol a scenario's home on schedule, recording everything.
    Patrol(PatrolArgs),
    #[cfg(feature = "sim")]
    /// Render labelled image patches of every kind of object: PNGs and labels.csv.
    RenderFixtures {
        /// The folder to write into.
        #[arg(long)]
        out: PathBuf,
        /// Patches of each kind.
        #[arg(long, default_value_t = 100)]
        count: usize,
        /// The seed of the shots' conditions and noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    #[cfg(feature = "sim")]
    /// Classify image patches of one kind of object; one JSON line per file.
    Classify {
        /// What the patches show.
        #[arg(long, value_enum)]
        kind: KindArg,
        /// PNG (or PNM) files of 96 × 96 px.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    #[cfg(feature = "sim")]
    /// Measure the classifiers on fresh renders: accuracy, confusion, errors by condition and
    /// under blur, darkening, rotation and JPEG; JSON.
    EvaluatePerception {
        /// Patches of each kind.
        #[arg(long, default_value_t = 2000)]
        count: usize,
        /// Of those, how many to transform for the robustness scores.
        #[arg(long, default_value_t = 500)]
        robustness: usize,
        /// The seed of the shots.
        #[arg(long, default_value_t = 7)]
        seed: u64,
    },
    /// Learn the occupant's habit from an observation log (from the simulator or a real home) and
    /// write the clusters, basis functions, ω, t, the solver status and the samples kept and
    /// dropped as JSON (the file is also the model `score` reads).
    Learn {
        /// The observation log (CSV, docs/FORMATS.md).
        #[arg(long)]
        log: PathBuf,
        /// Where to write the learned habit (JSON).
        #[arg(long)]
        out: PathBuf,
        /// How to learn.
        #[arg(long, value_enum, default_value = "irl")]
        method: MethodArg,
        /// Learning parameters (TOML; every field optional, docs/FORMATS.md).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Learn from the log's first DAYS days only (the rest can be held out for `score`).
        #[arg(long)]
        days: Option<f64>,
    },
    /// Score a learned habit; JSON. With --truth and --habit (a simulated run): r_A, the share of
    /// held-out patrols whose state it judges agreeable or not as the occupant's habit does on the
    /// true state, and r_D. Without (any home's log): `judge`, `act` and `reference`, against what
    /// the occupant did next at each pair of rows.
    Score {
        /// The learned habit, as `learn` wrote it.
        #[arg(long)]
        model: PathBuf,
        /// The observation log the model judges from.
        #[arg(long)]
        log: PathBuf,
        /// The same run's truth log (`patrol --truth`).
        #[arg(long, requires = "habit")]
        truth: Option<PathBuf>,
        /// The occupant's habit file.
        #[arg(long, requires = "truth")]
        habit: Option<PathBuf>,
        /// Score the patrols from this day on (counted from the log's first patrol).
        #[arg(long, default_value_t = 0.0)]
        from_day: f64,
    },
    /// What a learned habit would do at each row of a log: one JSON line per row with
    /// `time_secs`, `agreeable`, `gain` and `changes` (object and state).
    Decide {
        /// The learned habit, as `learn` wrote it.
        #[arg(long)]
        model: PathBuf,
        /// The log.
        #[arg(long)]
        log: PathBuf,
        /// From this day on (counted from the log's first row).
        #[arg(long, default_value_t = 0.0)]
        from_day: f64,
    },
    #[cfg(feature = "sim")]
    /// The paper's experiment: observe for N days, learn, score r_A and r_D on held-out days of
    /// the same weather and of weather never seen; every method and ablation, many seeds. Writes
    /// results.csv (one row per model and split), summary.csv (means and 95 % intervals) and
    /// report.json into the output folder.
    Experiment {
        /// The experiment (TOML, docs/FORMATS.md), e.g. assets/experiments/paper.toml.
        #[arg(long)]
        config: PathBuf,
        /// The output folder.
        #[arg(long)]
        out: PathBuf,
        /// Read the runs' logs an earlier experiment left in OUT/runs instead of simulating them
        /// again (same scenario, habits, seeds and days; to learn and score anew).
        #[arg(long)]
        reuse_runs: bool,
    },
    #[cfg(feature = "sim")]
    /// Draw an experiment's curves again from its summary.csv (PNG, one per habit, object set
    /// and split).
    PlotExperiment {
        /// The summary.csv `experiment` wrote.
        #[arg(long)]
        summary: PathBuf,
        /// The folder for the figures.
        #[arg(long)]
        out: PathBuf,
    },
    /// Inverse reinforcement learning on its own.
    Irl {
        #[command(subcommand)]
        command: IrlCommand,
    },
    #[cfg(feature = "sim")]
    /// The demo: two weeks of the small house — the robot observes in week 1, learns, and acts
    /// by itself in week 2 (IRL and baseline robots, and no robot, compared); out/demo.rrd and
    /// out/demo/.
    Demo {
        /// The scenario to demonstrate.
        #[arg(long, default_value = "assets/scenarios/small_house.toml")]
        scenario: PathBuf,
        /// Overrides the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
    },
    #[cfg(feature = "sim")]
    /// Kidnapped-robot trials: drive, put the robot elsewhere without telling its localiser,
    /// drive on, and time how long the estimate takes to find it (JSON).
    LocalisationTrial {
        /// The scenario TOML file.
        #[arg(long, default_value = "assets/scenarios/small_house.toml")]
        scenario: PathBuf,
        /// How many trials.
        #[arg(long, default_value_t = 10)]
        trials: usize,
        /// The first trial's seed (trial k uses seed + k) \[default: the scenario's\].
        #[arg(long)]
        seed: Option<u64>,
        /// Global localisation: the robot starts somewhere at random and the filter is given no
        /// pose at all.
        #[arg(long)]
        global: bool,
        /// Also write the JSON to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// A learning method on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    /// Max-margin inverse reinforcement learning.
    Irl,
    /// The memorising baseline, exact match of the discretised cue.
    BaselineExact,
    /// The memorising baseline, nearest normalised cue.
    BaselineNearest,
    /// The supervised peer: a decision tree per setting.
    DecisionTree,
}

impl From<MethodArg> for Method {
    fn from(arg: MethodArg) -> Self {
        match arg {
            MethodArg::Irl => Self::Irl,
            MethodArg::BaselineExact => Self::BaselineExact,
            MethodArg::BaselineNearest => Self::BaselineNearest,
            MethodArg::DecisionTree => Self::DecisionTree,
        }
    }
}

/// A kind of object on the command line.
#[cfg(feature = "sim")]
#[derive(Clone, Copy, clap::ValueEnum)]
enum KindArg {
    /// A door.
    Door,
    /// An air-conditioner switch.
    #[value(alias = "ac_switch")]
    Switch,
    /// A thermometer.
    Thermometer,
}

#[cfg(feature = "sim")]
impl KindArg {
    fn kind(self) -> habitbot::vocab::ObjectKind {
        use habitbot::vocab::ObjectKind;
        match self {
            Self::Door => ObjectKind::Door,
            Self::Switch => ObjectKind::AcSwitch,
            Self::Thermometer => ObjectKind::Thermometer,
        }
    }
}

#[derive(Subcommand)]
enum IrlCommand {
    /// Solve the max-margin problem on given comparisons and print ω, t, the solver status and
    /// the solve time as JSON.
    Solve {
        /// CSV: one comparison μ_chosen − μ_alternative per row, d numbers, optional header.
        #[arg(long)]
        diffs: PathBuf,
    },
}

#[cfg(feature = "sim")]
#[derive(Subcommand)]
enum MapCommand {
    /// Print a map's size, origin, cell counts and wall colliders as JSON.
    Info {
        /// The map_server YAML file.
        map: PathBuf,
    },
}

#[cfg(feature = "sim")]
#[derive(Subcommand)]
enum WeatherCommand {
    /// Print a weather file's period, cadence, ranges and missing values as JSON.
    Info {
        /// The weather file: `.epw`, or CSV.
        file: PathBuf,
        /// For CSV: a TOML file saying which column holds what, in which unit (default: the
        /// nycflights13 layout, see docs/FORMATS.md).
        #[arg(long)]
        mapping: Option<PathBuf>,
        /// Longest gap of missing values that is interpolated \[h\].
        #[arg(long, default_value_t = habitbot::household::DEFAULT_MAX_GAP_HOURS)]
        max_gap_hours: f64,
    },
}

#[cfg(feature = "sim")]
#[derive(clap::Args)]
struct PatrolArgs {
    /// The scenario TOML file.
    #[arg(long, default_value = "assets/scenarios/small_house.toml")]
    scenario: PathBuf,
    /// Simulated days to patrol.
    #[arg(long, default_value_t = 1.0)]
    days: f64,
    /// Overrides the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Write the recording to this file \[default: out/<scenario>.rrd\].
    #[arg(long, conflicts_with_all = ["spawn", "connect"])]
    rrd: Option<PathBuf>,
    /// Stream the recording to a newly spawned viewer instead.
    #[arg(long, conflicts_with = "connect")]
    spawn: bool,
    /// Stream the recording to a running viewer at this address (rerun+http://HOST:PORT/proxy).
    #[arg(long)]
    connect: Option<String>,
    /// Write the JSON summary to this file (it is always printed).
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Write the observation log (what the robot perceived on each patrol, CSV) to this file.
    #[arg(long)]
    observations: Option<PathBuf>,
    /// Write the true states at each patrol, in the observation log's format, to this file
    /// (for scoring only; the robot never reads it).
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Write the occupant's own changes (time, object, state, whether the habit asked for it;
    /// CSV) to this file (for analysis only).
    #[arg(long)]
    occupant_log: Option<PathBuf>,
    /// Learn the habit from the run's observations at its end (summary and recording).
    #[arg(long)]
    learn: bool,
    /// Learn the habit at the first patrol after this many days, and act on it from then on.
    #[arg(long)]
    act_after_days: Option<f64>,
    /// While acting, learn the habit again this often, from every patrol so far.
    #[arg(long, requires = "act_after_days")]
    relearn_every_days: Option<f64>,
    /// How to learn (with --learn or --act-after-days).
    #[arg(long, value_enum, default_value = "irl")]
    method: MethodArg,
}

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
        Command::Learn { log, out, method, config, days } => learn(&log, &out, method.into(), config, days),
        Command::Score { model, log, truth, habit, from_day } => {
            habitbot::check_days("from-day", from_day)?;
            match truth.zip(habit) {
                Some((truth, habit)) => {
                    print_line(&to_json(&habitbot::run::score_from_logs(&model, &log, &truth, &habit, from_day)?)?);
                }
                None => print_line(&to_json(&habitbot::run::score_on_log(&model, &log, from_day)?)?),
            }
            Ok(())
        }
        Command::Decide { model, log, from_day } => {
            habitbot::check_days("from-day", from_day)?;
            for decision in habitbot::run::decide_from_log(&model, &log, from_day)? {
                print_line(&serde_json::to_string(&decision).map_err(Error::Print)?);
            }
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
            print_line(&to_json(&map.info())?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Weather { command: WeatherCommand::Info { file, mapping, max_gap_hours } } => {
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
        Command::Experiment { config, out, reuse_runs } => experiment(&config, &out, reuse_runs),
        #[cfg(feature = "sim")]
        Command::PlotExperiment { summary, out } => {
            let summary = habitbot::run::read_summary(&summary)?;
            std::fs::create_dir_all(&out).map_err(|error| Error::Write { path: out.clone(), error })?;
            for figure in habitbot::eval::plot_curves(&summary, &out)? {
                eprintln!("habitbot: {}", figure.display());
            }
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::EvaluatePerception { count, robustness, seed } => {
            let mut rng = habitbot::seed::rng_for(seed, habitbot::seed::Stream::Camera);
            print_line(&to_json(&habitbot::eval::evaluate(count, robustness, &mut rng))?);
            Ok(())
        }
        #[cfg(feature = "sim")]
        Command::Demo { scenario, seed } => demo(&scenario, seed, interrupt),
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
    for warning in &report.warnings {
        eprintln!("habitbot: warning: {}: {warning}", log.display());
    }
    eprintln!("habitbot: cues: {}", report.cues.join(", "));
    let s = &report.samples;
    eprintln!(
        "habitbot: {} footprints and {} agreeable samples, {} kept, {} dropped; {} basis functions, margin {:.4}{} ({}) -> {}",
        s.footprints,
        s.agreeable,
        s.kept,
        s.dropped,
        report.weights.len(),
        report.margin,
        if report.soft_margin { " (soft margin)" } else { "" },
        report.status,
        out.display()
    );
    Ok(())
}

#[cfg(feature = "sim")]
fn experiment(config: &std::path::Path, out: &std::path::Path, reuse_runs: bool) -> Result<(), Error> {
    let started = std::time::Instant::now();
    let experiment = habitbot::run::read_experiment(config)?;
    let runs = if reuse_runs { habitbot::run::Runs::Reuse } else { habitbot::run::Runs::Simulate };
    let run = habitbot::run::run_experiment(&experiment, out, runs)?;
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
fn demo(scenario: &std::path::Path, seed: Option<u64>, interrupt: &AtomicBool) -> Result<(), Error> {
    let scenario = Scenario::load(scenario)?;
    let scenario = match seed {
        Some(seed) => scenario.with_seed(seed),
        None => scenario,
    };
    let started = std::time::Instant::now();
    let out = PathBuf::from("out/demo");
    let report = habitbot::run::run_demo(&scenario, &PathBuf::from("out/demo.rrd"), &out, interrupt)?;
    print_line(&report.table());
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
        progress: true,
        observations: args.observations,
        truth: args.truth,
        occupant_log: args.occupant_log,
        learn: (args.learn || args.act_after_days.is_some()).then(|| habitbot::run::LearnPlan {
            method: args.method.into(),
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

/// Prints a line to standard output; a reader that went away (`| head`) is not an error.
fn print_line(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{text}");
}

fn to_json(value: &impl serde::Serialize) -> Result<String, Error> {
    serde_json::to_string_pretty(value).map_err(Error::Print)
}
