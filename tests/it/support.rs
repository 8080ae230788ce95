//! Shared helpers: paths to fixtures, the binary, and rerun's command-line tool.

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

pub fn habitbot() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_habitbot"));
    // A test run inside a job array must not turn every experiment into a shard of it.
    for variable in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "SLURM_ARRAY_TASK_COUNT",
        "JOB_COMPLETION_INDEX",
    ] {
        command.env_remove(variable);
    }
    command
}

/// A fresh folder under the system's temporary folder, removed when dropped. (Our own, not the
/// `tempfile` crate's: that dev-dependency turned on features of crates rerun builds on, and
/// `cargo test` then rebuilt half of rerun after `cargo run`.)
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A new [`TempDir`], named by the process, a counter and the clock so that parallel tests and
/// runs never share one.
pub fn tempdir() -> std::io::Result<TempDir> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    loop {
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let path = std::env::temp_dir().join(format!("habitbot-test-{}-{n}-{nanos}", std::process::id()));
        match std::fs::create_dir(&path) {
            Ok(()) => return Ok(TempDir(path)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e),
        }
    }
}

/// Runs the CLI in the repository and returns (exit code, stderr).
pub fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = habitbot().args(args).current_dir(repo("")).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// rerun's own CLI, which reads recordings independently of our writer. `.ci/run` installs it
/// into `.venv-rerun`; `HABITBOT_RERUN` may point elsewhere.
#[cfg(feature = "sim")]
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

/// A Python with Pillow, for image transforms made by another library than ours: the one in
/// rerun's virtual environment (`rerun-sdk` needs Pillow; `.ci/run` makes sure of it), or
/// `HABITBOT_PYTHON`.
#[cfg(feature = "sim")]
pub fn pillow_python() -> Command {
    let beside_rerun = std::env::var_os("HABITBOT_RERUN").map(|r| PathBuf::from(r).with_file_name("python"));
    let candidates = [
        std::env::var_os("HABITBOT_PYTHON").map(PathBuf::from),
        beside_rerun,
        Some(repo(".venv-rerun/bin/python")),
        Some(PathBuf::from("python3")),
    ];
    for candidate in candidates.into_iter().flatten() {
        if Command::new(&candidate).args(["-c", "import PIL"]).output().is_ok_and(|o| o.status.success()) {
            return Command::new(candidate);
        }
    }
    panic!("a Python with Pillow is needed: .venv-rerun/bin/pip install pillow (or set HABITBOT_PYTHON)");
}
