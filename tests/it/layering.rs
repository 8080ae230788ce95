//! Issue 12: the stages depend only on earlier ones, and the learner on the bottom alone.
//!
//! Reads every source file and checks what it names with `crate::`: the bottom (the vocabulary,
//! the observation log, and the crate root's error and helpers) is open to all; otherwise a
//! stage may name only stages before it in the data flow. The habit learner and the observation
//! log name no other stage and none of the simulator's or viewer's crates.

use std::path::Path;

use crate::support::repo;

/// The stages in data-flow order; a file of one may name only those before it (and itself).
/// `checks`, `geometry`, `seed` and `toml_error` are helpers that every stage may use.
const STAGES: [&str; 14] = [
    "vocab",
    "obslog",
    "map",
    "sim",
    "localisation",
    "nav",
    "household",
    "perception",
    "habits",
    "act",
    "eval",
    "scenario",
    "log",
    "run",
];

const HELPERS: [&str; 4] = ["checks", "geometry", "seed", "toml_error"];

/// Items of the crate root (lib.rs): the top error and the writing helpers.
const ROOT: [&str; 6] = ["Error", "write_text", "write_json", "check_days", "MAX_DAYS", "ScenarioError"];

/// Every `.rs` file under `folder`, with its text.
fn sources(folder: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
        }
    }
    files
}

/// The names that follow `crate::` in `text`.
fn crate_names(text: &str) -> Vec<String> {
    text.match_indices("crate::")
        .map(|(i, _)| {
            let rest = &text[i + "crate::".len()..];
            rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
        })
        .collect()
}

/// The stage a source file belongs to (`src/habits/learn.rs` → `habits`, `src/vocab.rs` → `vocab`).
fn stage_of(path: &str) -> String {
    let relative = path.split("/src/").nth(1).unwrap();
    relative.split('/').next().unwrap().trim_end_matches(".rs").to_string()
}

#[test]
fn no_stage_names_a_later_one() {
    let mut violations = Vec::new();
    for (path, text) in sources(&repo("src")) {
        let stage = stage_of(&path);
        let Some(own) = STAGES.iter().position(|s| *s == stage) else { continue };
        for name in crate_names(&text) {
            let allowed = match STAGES.iter().position(|s| *s == name) {
                Some(other) => other <= own,
                None => HELPERS.contains(&name.as_str()) || ROOT.contains(&name.as_str()),
            };
            if !allowed {
                violations.push(format!("{path}: crate::{name}"));
            }
        }
    }
    assert!(violations.is_empty(), "stages naming later ones:\n{}", violations.join("\n"));
}

#[test]
fn the_learner_and_the_log_name_no_other_stage_and_no_simulator_crate() {
    let forbidden_crates = ["rapier2d", "parry2d", "rerun", "image", "imageproc", "plotters", "clap"];
    let mut violations = Vec::new();
    for folder in ["src/habits", "src/obslog"] {
        for (path, text) in sources(&repo(folder)) {
            for name in crate_names(&text) {
                if !["habits", "obslog", "vocab", "toml_error"].contains(&name.as_str()) {
                    violations.push(format!("{path}: crate::{name}"));
                }
            }
            for line in text.lines().map(str::trim_start) {
                for krate in forbidden_crates {
                    if line.starts_with(&format!("use {krate}::")) || line.contains(&format!(" {krate}::")) {
                        violations.push(format!("{path}: {line}"));
                    }
                }
            }
        }
    }
    for (path, text) in sources(&repo("src")).into_iter().filter(|(p, _)| p.ends_with("/src/vocab.rs")) {
        violations.extend(crate_names(&text).into_iter().map(|name| format!("{path}: crate::{name}")));
    }
    assert!(violations.is_empty(), "the learner depends on:\n{}", violations.join("\n"));
}

#[test]
fn the_checks_see_a_violation() {
    // The checks themselves: a later stage named is found, and a file's stage is its folder.
    assert_eq!(crate_names("use crate::sim::World;\nlet x = crate::vocab::Point::new(0.0, 0.0);"), ["sim", "vocab"]);
    assert_eq!(stage_of("/x/src/habits/learn.rs"), "habits");
    assert_eq!(stage_of("/x/src/vocab.rs"), "vocab");
}
