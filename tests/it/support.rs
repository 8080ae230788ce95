//! Shared helpers: paths to fixtures, the binary, and rerun's command-line tool.

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

pub fn habitbot() -> Command {
    Command::new(env!("CARGO_BIN_EXE_habitbot"))
}

/// rerun's own CLI, which reads recordings independently of our writer. `.ci/run` installs it
/// into `.venv-rerun`; `HABITBOT_RERUN` may point elsewhere.
pub fn rerun_cli() -> Command {
    let candidates = [
        std::env::var_os("HABITBOT_RERUN").map(PathBuf::from),
        Some(repo(".venv-rerun/bin/rerun")),
        Some(PathBuf::from("rerun")),
    ];
    for candidate in candidates.into_iter().flatten() {
        if Command::new(&candidate).arg("--version").output().is_ok_and(|o| o.status.success()) {
            return Command::new(candidate);
        }
    }
    panic!(
        "rerun's CLI is needed to check recordings: python3 -m venv .venv-rerun && \
         .venv-rerun/bin/pip install rerun-sdk==0.36.3 (or set HABITBOT_RERUN)"
    );
}
