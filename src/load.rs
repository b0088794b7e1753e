//! Reading the files the binary is given (the pure `scenario` crate never opens files): only
//! regular files, opened without blocking (a FIFO or a device is refused, never waited on) and
//! read up to a bound (a scenario over `scenario::MAX_SCENARIO_BYTES` is refused before it is
//! read).

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use laws::Scenario;
use scenario::MAX_SCENARIO_BYTES;

use crate::exit::{Failure, UsageContext};

/// Reads and validates a scenario file; every failure is a usage error (exit 2) that names
/// the file, and for content errors the line and column. The paths the file gives (a Python
/// law's module) are read against its folder, made absolute, so that the resolved scenario of
/// a run folder names the same files. A scenario whose law is a Python class, read by the
/// executable without Python (`flotilla`), re-executes this command as `flotilla-python`.
pub fn scenario_file(path: &Path) -> Result<Scenario, Failure> {
    let text = scenario_text(path)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    let folder = std::fs::canonicalize(if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    })
    .unwrap_or_else(|_| folder.to_path_buf());
    let scenario =
        Scenario::from_toml_str_in(&text, &path.display().to_string(), &folder).or_usage()?;
    if laws::python::needs_host(&scenario) && !laws::python::has_host() {
        return Err(run_as_flotilla_python());
    }
    Ok(scenario)
}

/// [`scenario_file`] for a command that runs it (`validate`, `simulate`, `launch`): a law in
/// Python is loaded and checked as well — its module imported, its class and methods found,
/// every agent constructed — so that a law that cannot start is a usage error (exit 2), naming
/// the Python file, the line and the message, before any process starts.
pub fn scenario_to_run(path: &Path) -> Result<Scenario, Failure> {
    laws::python::checked(scenario_file(path)?).or_usage()
}

/// Replaces this process by `flotilla-python` (beside this executable) with the same
/// arguments; returns only if that fails, with what to do.
fn run_as_flotilla_python() -> Failure {
    let sibling = std::env::current_exe()
        .map(|exe| exe.with_file_name("flotilla-python"))
        .unwrap_or_else(|_| PathBuf::from("flotilla-python"));
    let mut command = std::process::Command::new(&sibling);
    command.args(std::env::args_os().skip(1));
    #[cfg(unix)]
    let error = std::os::unix::process::CommandExt::exec(&mut command);
    #[cfg(not(unix))]
    let error = std::io::Error::other("re-executing needs Unix");
    Failure::Usage(anyhow!(
        "the scenario's law is a Python class, which {} runs, and it cannot be started ({error}): build it with `cargo build` (it is built beside flotilla)",
        sibling.display()
    ))
}

/// The text of a scenario file, read as [`scenario_file`] reads it (not yet parsed).
pub fn scenario_text(path: &Path) -> Result<String, Failure> {
    regular_file(path, Some(SCENARIO_LIMIT))
        .and_then(|bytes| String::from_utf8(bytes).context("it is not UTF-8 text"))
        .with_context(|| format!("cannot read scenario file {}", path.display()))
        .or_usage()
}

/// At most how many bytes [`regular_file`] reads, and how the limit is named.
#[derive(Debug, Clone, Copy)]
pub struct Limit {
    /// The most bytes.
    pub bytes: u64,
    /// Follows "more than the N bytes" in the message.
    pub named: &'static str,
}

/// A scenario file's limit.
const SCENARIO_LIMIT: Limit = Limit {
    bytes: MAX_SCENARIO_BYTES as u64,
    named: "(4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES)",
};

/// The bytes of the regular file at `path`, refused if it is anything else (a FIFO, a device,
/// a socket, a directory) or holds more than `limit`. The type is judged on the opened handle
/// (`fstat`), and the file is opened non-blocking, so a FIFO never blocks the open.
pub fn regular_file(path: &Path, limit: Option<Limit>) -> anyhow::Result<Vec<u8>> {
    let file = open_nonblocking(path)?;
    let metadata = file.metadata().context("cannot read its type")?;
    if !metadata.is_file() {
        bail!(
            "it is {}, not a regular file",
            kind_of(&metadata.file_type())
        );
    }
    let max = limit.map_or(u64::MAX, |l| l.bytes);
    let too_large = |bytes: u64| {
        let named = limit.map_or("", |l| l.named);
        anyhow!("it is {bytes} bytes, more than the {max} bytes {named}")
    };
    if metadata.len() > max {
        return Err(too_large(metadata.len()));
    }
    // Bounded even if the file grows while it is read.
    let mut bytes = Vec::with_capacity(usize::try_from(metadata.len()).unwrap_or(0));
    file.take(max.saturating_add(1))
        .read_to_end(&mut bytes)
        .context("cannot read it")?;
    if bytes.len() as u64 > max {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Whether [`regular_file`] failed because nothing is at the path.
pub fn is_not_found(error: &anyhow::Error) -> bool {
    error
        .downcast_ref::<std::io::Error>()
        .is_some_and(|e| e.kind() == std::io::ErrorKind::NotFound)
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> anyhow::Result<File> {
    use rustix::fs::{Mode, OFlags};
    let fd = rustix::fs::open(
        path,
        OFlags::RDONLY | OFlags::NONBLOCK | OFlags::CLOEXEC,
        Mode::empty(),
    )
    .map_err(std::io::Error::from)?;
    Ok(File::from(fd))
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> anyhow::Result<File> {
    Ok(File::open(path)?)
}

/// What a file that is not a regular file is, for the message.
fn kind_of(file_type: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() || file_type.is_block_device() {
            return "a device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}

/// The default run folder: `runs/<name>-<local timestamp>`.
pub fn default_run_folder(scenario: &Scenario) -> PathBuf {
    let now = jiff::ZonedDateTime::now();
    PathBuf::from("runs").join(format!(
        "{}-{}",
        scenario.name,
        now.strftime("%Y%m%dT%H%M%S")
    ))
}
