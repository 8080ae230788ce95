//! Integration tests: one binary, one module per concern.
#![allow(clippy::unwrap_used, reason = "tests fail loudly on unexpected errors")]

mod cli_errors;
mod door;
mod experiment;
mod habits;
mod irl;
mod maps;
mod observations;
mod occupant;
mod patrol;
mod perception;
mod recording;
mod support;
mod weather;
