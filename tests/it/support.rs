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

/// The version of rerun's SDK we write with (Cargo.toml pins the crate to it): the CLI that
/// checks our recordings must be the same.
#[cfg(feature = "sim")]
const RERUN_VERSION: &str = "0.36.3";

/// rerun's own CLI, which reads recordings independently of our writer: `HABITBOT_RERUN` if
/// set, else the one in the tests' own virtual environment (see [`tools_venv`]).
#[cfg(feature = "sim")]
pub fn rerun_cli() -> Command {
    let cli = std::env::var_os("HABITBOT_RERUN").map_or_else(|| tools_venv().join("bin/rerun"), PathBuf::from);
    if !Command::new(&cli).arg("--version").output().is_ok_and(|o| o.status.success()) {
        panic!(
            "rerun's CLI {} does not run (HABITBOT_RERUN names it, or the tests' virtual environment)",
            cli.display()
        );
    }
    Command::new(cli)
}

/// A Python with Pillow, for image transforms made by another library than ours:
/// `HABITBOT_PYTHON` if set, else the one beside `HABITBOT_RERUN` if it has Pillow, else the
/// tests' own virtual environment's.
#[cfg(feature = "sim")]
pub fn pillow_python() -> Command {
    let has_pillow =
        |python: &Path| Command::new(python).args(["-c", "import PIL"]).output().is_ok_and(|o| o.status.success());
    let python = if let Some(named) = std::env::var_os("HABITBOT_PYTHON") {
        PathBuf::from(named)
    } else {
        let beside_rerun = std::env::var_os("HABITBOT_RERUN").map(|r| PathBuf::from(r).with_file_name("python"));
        beside_rerun.filter(|p| has_pillow(p)).unwrap_or_else(|| tools_venv().join("bin/python"))
    };
    if !has_pillow(&python) {
        panic!(
            "{} cannot import Pillow (HABITBOT_PYTHON names it, or the tests' virtual environment)",
            python.display()
        );
    }
    Command::new(python)
}

/// The tests' virtual environment, with rerun's CLI at the SDK's version and Pillow, made on
/// first use under the build folder (`target/tmp`; `cargo clean` removes it) so that
/// `cargo test` needs no step before it. A lock file keeps test processes run side by side from
/// making it twice; a marker written last tells a whole one from one cut short, which is made
/// again. Panics, saying what is missing, if Python 3 or the package registry is not there.
#[cfg(feature = "sim")]
fn tools_venv() -> &'static Path {
    static VENV: std::sync::OnceLock<Result<PathBuf, String>> = std::sync::OnceLock::new();
    match VENV.get_or_init(make_tools_venv) {
        Ok(path) => path,
        Err(problem) => panic!("{problem}"),
    }
}

#[cfg(feature = "sim")]
fn make_tools_venv() -> Result<PathBuf, String> {
    let build = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let venv = build.join(format!("venv-rerun-{RERUN_VERSION}"));
    let ready = venv.join("habitbot-ready");
    if ready.exists() {
        return Ok(venv);
    }
    let io =
        |what: &str, e: std::io::Error| format!("the tests' virtual environment in {}: {what}: {e}", build.display());
    std::fs::create_dir_all(build).map_err(|e| io("cannot make the folder", e))?;
    let lock = std::fs::File::create(build.join(format!("venv-rerun-{RERUN_VERSION}.lock")))
        .map_err(|e| io("cannot make the lock file", e))?;
    lock.lock().map_err(|e| io("cannot take the lock", e))?;
    if ready.exists() {
        return Ok(venv);
    }
    let _ = std::fs::remove_dir_all(&venv);
    eprintln!("making {} (rerun-sdk {RERUN_VERSION} and Pillow, once) …", venv.display());
    let made = Command::new("python3").args(["-m", "venv"]).arg(&venv).output();
    match made {
        Err(e) => {
            return Err(format!(
                "Python 3 is needed to check recordings with rerun's own CLI (python3: {e}); install it, \
                 or set HABITBOT_RERUN to a rerun {RERUN_VERSION} CLI and HABITBOT_PYTHON to a Python with Pillow"
            ));
        }
        Ok(out) if !out.status.success() => {
            return Err(format!(
                "python3 -m venv {} failed (on Debian and Ubuntu the venv module is the package python3-venv): {}",
                venv.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(_) => {}
    }
    let pip = Command::new(venv.join("bin/pip"))
        .args(["install", "--quiet", "--disable-pip-version-check"])
        .arg(format!("rerun-sdk=={RERUN_VERSION}"))
        .arg("pillow")
        .output()
        .map_err(|e| io("cannot run its pip", e))?;
    if !pip.status.success() {
        return Err(format!(
            "could not install rerun-sdk=={RERUN_VERSION} and Pillow from the package registry into {}: {}",
            venv.display(),
            String::from_utf8_lossy(&pip.stderr).trim()
        ));
    }
    std::fs::write(&ready, RERUN_VERSION).map_err(|e| io("cannot write its marker", e))?;
    Ok(venv)
}
