//! Integration tests: one binary, one module per concern. Without the `sim` feature only the
//! learner's (`habits`, `import`, `irl`, `learning_cli`, `layering`, `real_homes`) are built.
#![allow(clippy::unwrap_used, reason = "tests fail loudly on unexpected errors")]

mod causes;
mod habits;
mod import;
mod irl;
mod layering;
mod learning_cli;
mod real_homes;
mod support;

#[cfg(feature = "sim")]
mod acting;
#[cfg(feature = "sim")]
mod cli_errors;
#[cfg(feature = "sim")]
mod door;
#[cfg(feature = "sim")]
mod experiment;
#[cfg(feature = "sim")]
mod localisation;
#[cfg(feature = "sim")]
mod maps;
#[cfg(feature = "sim")]
mod observations;
#[cfg(feature = "sim")]
mod occupant;
#[cfg(feature = "sim")]
mod patrol;
#[cfg(feature = "sim")]
mod perception;
#[cfg(feature = "sim")]
mod recording;
#[cfg(feature = "sim")]
mod recording_content;
#[cfg(feature = "sim")]
mod scenario_new;
#[cfg(feature = "sim")]
mod shards;
#[cfg(feature = "sim")]
mod weather;
