//! Integration tests: one binary, one module per concern.

mod cli_errors;
mod maps;
mod patrol;
mod recording;
mod support;
