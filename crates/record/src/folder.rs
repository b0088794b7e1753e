//! The run folder (docs/RUN-FOLDER.md): `scenario.toml`, `summary.json`, `events.jsonl`,
//! `telemetry.csv`, `plots/*.png`, `run.mcap`, and what a launch adds (`logs/`, `tls/`, the
//! socket's folder `zenoh/`).
//!
//! The folder is held as a directory handle ([`FolderDir`]), made when it is created or
//! checked: every file of it is opened relative to that handle (or to a subfolder's), never
//! through a symbolic link, and created exclusively. Whoever can rename entries in a parent of
//! the folder cannot redirect a write: the files go into the directory the launcher made, even
//! if its name now points elsewhere. An existing folder is taken only when it is empty, belongs
//! to the caller and is not writable by group or others ([`RunFolder::create`]).
//!
//! Everything but `run.mcap` is written at the end of a run, from the whole record, sorted by
//! (tick, agent): two runs that produced the same numbers produce byte-identical telemetry
//! whatever order their samples arrived in.

use std::fs::File;
use std::io::{ErrorKind, Read, Write};
use std::os::fd::OwnedFd;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use laws::Scenario;
use rundata::Sample;
use rustix::fs::{AtFlags, CWD, Mode, OFlags};
use rustix::io::Errno;

use crate::fonts;
use crate::plots;
use crate::summary::{RunData, Summary, summarize};

/// Why the run folder could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The folder exists and holds files: refuse to mix two runs.
    #[error("{0} already exists and is not empty; choose another --out folder or remove it")]
    NotEmpty(PathBuf),
    /// The folder cannot be one: an existing file, a link, someone else's folder, a read-only
    /// file system …
    #[error("cannot use {path} as the run folder: {why}; choose another --out folder")]
    Unusable {
        /// The folder asked for.
        path: PathBuf,
        /// Why not.
        why: String,
    },
    /// A file could not be written.
    #[error("cannot write {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The telemetry CSV could not be written.
    #[error("cannot write {path}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: csv::Error,
    },
    /// The summary could not be serialised.
    #[error("cannot serialise the summary")]
    Json(#[from] serde_json::Error),
    /// `run.mcap` could not be written.
    #[error(transparent)]
    Recording(#[from] crate::RecordingError),
}

impl RecordError {
    /// Whether the folder asked for is the problem (the user's choice, exit code 2) rather than
    /// a failure while writing (exit code 3).
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            RecordError::NotEmpty(_) | RecordError::Unusable { .. }
        )
    }
}

/// Who may read what is created in the run folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Everyone may read (files 0644, folders 0755, less the umask).
    Shared,
    /// Only the owner (files 0600, folders 0700): keys, the socket's folder.
    Private,
}

impl Access {
    fn file_mode(self) -> Mode {
        match self {
            Access::Shared => Mode::from_raw_mode(0o644),
            Access::Private => Mode::from_raw_mode(0o600),
        }
    }

    fn folder_mode(self) -> Mode {
        match self {
            Access::Shared => Mode::from_raw_mode(0o755),
            Access::Private => Mode::from_raw_mode(0o700),
        }
    }
}

/// One folder of a run folder, held open: what is created in it is created relative to this
/// handle, exclusively (`O_EXCL`) and without following a symbolic link (`O_NOFOLLOW`). Cheap
/// to clone (the handle is shared).
#[derive(Debug, Clone)]
pub struct FolderDir {
    fd: Arc<OwnedFd>,
    path: PathBuf,
}

impl FolderDir {
    /// The folder's path as it was opened: for messages, and for processes that read a file
    /// of it by name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path of `name` in this folder, by the folder's name (for messages).
    pub fn join(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// A path to this folder through this process's handle on it, `/proc/<pid>/fd/<n>`: it
    /// names the folder the handle holds whatever is renamed above it, and it is short (a Unix
    /// socket's address holds 107 bytes). What this process and its children (the same user)
    /// are given to reach the folder while this process runs. Where `/proc` does not show the
    /// handle, the folder's own path.
    pub fn held_path(&self) -> PathBuf {
        use std::os::fd::AsRawFd;
        let held = PathBuf::from(format!(
            "/proc/{}/fd/{}",
            std::process::id(),
            self.fd.as_raw_fd()
        ));
        match (rustix::fs::stat(&held), rustix::fs::fstat(&*self.fd)) {
            (Ok(there), Ok(mine)) if (there.st_dev, there.st_ino) == (mine.st_dev, mine.st_ino) => {
                held
            }
            _ => self.path.clone(),
        }
    }

    /// Creates the file `name` for writing; fails if anything by that name exists.
    pub fn create(&self, name: &str, access: Access) -> Result<File, RecordError> {
        let name = component(&self.path, name)?;
        rustix::fs::openat(
            &*self.fd,
            name,
            OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | OFlags::NOFOLLOW | OFlags::CLOEXEC,
            access.file_mode(),
        )
        .map(File::from)
        .map_err(|e| self.io(name, e.into()))
    }

    /// Creates the file `name` holding `bytes`.
    pub fn write_new(&self, name: &str, bytes: &[u8], access: Access) -> Result<(), RecordError> {
        let mut file = self.create(name, access)?;
        file.write_all(bytes).map_err(|e| self.io(name, e))
    }

    /// Replaces the file `name` by one holding `bytes`, at once for any reader: a new file
    /// `name.tmp`, created exclusively, renamed over it.
    pub fn replace(&self, name: &str, bytes: &[u8]) -> Result<(), RecordError> {
        let temporary = format!("{}.tmp", component(&self.path, name)?);
        match rustix::fs::unlinkat(&*self.fd, temporary.as_str(), AtFlags::empty()) {
            Ok(()) | Err(Errno::NOENT) => {}
            Err(e) => return Err(self.io(&temporary, e.into())),
        }
        self.write_new(&temporary, bytes, Access::Shared)?;
        rustix::fs::renameat(&*self.fd, temporary.as_str(), &*self.fd, name)
            .map_err(|e| self.io(name, e.into()))
    }

    /// Reads the file `name` (not through a link).
    pub fn read(&self, name: &str) -> std::io::Result<Vec<u8>> {
        let name = component(&self.path, name).map_err(std::io::Error::other)?;
        let fd = rustix::fs::openat(
            &*self.fd,
            name,
            OFlags::RDONLY | OFlags::NOFOLLOW | OFlags::CLOEXEC,
            Mode::empty(),
        )?;
        let mut bytes = Vec::new();
        File::from(fd).read_to_end(&mut bytes)?;
        Ok(bytes)
    }

    /// The subfolder `name`, created if it does not exist yet (with `access`), opened without
    /// following a link; an existing one must belong to the caller.
    pub fn folder(&self, name: &str, access: Access) -> Result<FolderDir, RecordError> {
        let name = component(&self.path, name)?;
        let path = self.path.join(name);
        match rustix::fs::mkdirat(&*self.fd, name, access.folder_mode()) {
            Ok(()) | Err(Errno::EXIST) => {}
            Err(e) => return Err(unusable_or_io(&path, e.into())),
        }
        let fd = open_folder(&*self.fd, Path::new(name), &path)?;
        check_owner(&fd, &path)?;
        Ok(FolderDir {
            fd: Arc::new(fd),
            path,
        })
    }

    /// Removes the file `name`; one that is not there is fine.
    pub fn remove(&self, name: &str) -> Result<(), RecordError> {
        let name = component(&self.path, name)?;
        match rustix::fs::unlinkat(&*self.fd, name, AtFlags::empty()) {
            Ok(()) | Err(Errno::NOENT) => Ok(()),
            Err(e) => Err(self.io(name, e.into())),
        }
    }

    /// Removes the empty subfolder `name`; one that is not there is fine.
    pub fn remove_folder(&self, name: &str) -> Result<(), RecordError> {
        let name = component(&self.path, name)?;
        match rustix::fs::unlinkat(&*self.fd, name, AtFlags::REMOVEDIR) {
            Ok(()) | Err(Errno::NOENT) => Ok(()),
            Err(e) => Err(self.io(name, e.into())),
        }
    }

    /// Whether the folder holds nothing.
    fn is_empty(&self) -> std::io::Result<bool> {
        for entry in rustix::fs::Dir::read_from(&*self.fd)? {
            let name = entry?.file_name().to_bytes().to_vec();
            if name != b"." && name != b".." {
                return Ok(false);
            }
        }
        Ok(true)
    }

    fn io(&self, name: &str, source: std::io::Error) -> RecordError {
        RecordError::Io {
            path: self.path.join(name),
            source,
        }
    }
}

/// `name` if it is one plain component of a path (no `/`, not `.` or `..`).
fn component<'a>(folder: &Path, name: &'a str) -> Result<&'a str, RecordError> {
    if name.is_empty() || name == "." || name == ".." || name.contains('/') {
        return Err(RecordError::Io {
            path: folder.join(name),
            source: std::io::Error::new(
                ErrorKind::InvalidInput,
                "not a file name of the run folder",
            ),
        });
    }
    Ok(name)
}

/// Opens the folder `name` relative to `at`, refusing a link or anything but a folder.
fn open_folder(
    at: impl rustix::fd::AsFd + Copy,
    name: &Path,
    path: &Path,
) -> Result<OwnedFd, RecordError> {
    rustix::fs::openat(
        at,
        name,
        OFlags::RDONLY | OFlags::DIRECTORY | OFlags::NOFOLLOW | OFlags::CLOEXEC,
        Mode::empty(),
    )
    .map_err(|e| match e {
        Errno::LOOP | Errno::NOTDIR => {
            let link = rustix::fs::statat(at, name, AtFlags::SYMLINK_NOFOLLOW).is_ok_and(|s| {
                rustix::fs::FileType::from_raw_mode(s.st_mode) == rustix::fs::FileType::Symlink
            });
            if link {
                unusable(path, "it is a symbolic link")
            } else {
                unusable(path, "it exists and is not a folder")
            }
        }
        other => unusable_or_io(path, other.into()),
    })
}

/// Refuses a folder that is not the caller's, or that its group or others may write to.
fn check_owner(fd: &OwnedFd, path: &Path) -> Result<(), RecordError> {
    let stat = rustix::fs::fstat(fd).map_err(|e| unusable_or_io(path, e.into()))?;
    let me = rustix::process::geteuid().as_raw();
    if stat.st_uid != me {
        return Err(unusable(
            path,
            &format!("it belongs to user {}, not to you (user {me})", stat.st_uid),
        ));
    }
    let mode = stat.st_mode & 0o7777;
    if mode & 0o022 != 0 {
        return Err(unusable(
            path,
            &format!("its group or others may write to it (mode {mode:o})"),
        ));
    }
    Ok(())
}

fn unusable(path: &Path, why: &str) -> RecordError {
    RecordError::Unusable {
        path: path.to_path_buf(),
        why: why.to_owned(),
    }
}

/// A failure to make or open the folder: the user's choice of place (read-only, not
/// permitted, not a folder …) or a failure of the machine (a full disk, an I/O error).
fn unusable_or_io(path: &Path, error: std::io::Error) -> RecordError {
    let place = matches!(
        error.raw_os_error().map(Errno::from_raw_os_error),
        Some(
            Errno::ROFS
                | Errno::ACCESS
                | Errno::PERM
                | Errno::NOENT
                | Errno::NOTDIR
                | Errno::LOOP
                | Errno::NAMETOOLONG
                | Errno::EXIST
        )
    );
    if place {
        unusable(path, &error.to_string())
    } else {
        RecordError::Io {
            path: path.to_path_buf(),
            source: error,
        }
    }
}

/// A new folder in `place` only its owner may enter (mode 0700), of unpredictable name
/// (`<prefix>` and six random characters, made by an exclusive `mkdir` as `mkdtemp` does),
/// removed when dropped.
pub fn private_folder(prefix: &str, place: &Path) -> std::io::Result<tempfile::TempDir> {
    use std::os::unix::fs::PermissionsExt;
    tempfile::Builder::new()
        .prefix(prefix)
        .permissions(std::fs::Permissions::from_mode(0o700))
        .tempdir_in(place)
}

/// A run folder being written.
#[derive(Debug, Clone)]
pub struct RunFolder {
    root: FolderDir,
    plots: FolderDir,
}

impl RunFolder {
    /// Creates the folder `dir` (and its parents) and `dir/plots`, and holds it open. An
    /// existing `dir` is taken only when it is an empty folder (not a link) that belongs to the
    /// caller and that neither its group nor others may write to; anything else is refused
    /// ([`RecordError::is_usage`]).
    pub fn create(dir: &Path) -> Result<Self, RecordError> {
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| unusable_or_io(dir, e))?;
        }
        match rustix::fs::mkdirat(CWD, dir, Access::Shared.folder_mode()) {
            Ok(()) | Err(Errno::EXIST) => {}
            Err(e) => return Err(unusable_or_io(dir, e.into())),
        }
        let fd = open_folder(CWD, dir, dir)?;
        check_owner(&fd, dir)?;
        let root = FolderDir {
            fd: Arc::new(fd),
            path: dir.to_path_buf(),
        };
        if !root.is_empty().map_err(|e| unusable_or_io(dir, e))? {
            return Err(RecordError::NotEmpty(dir.to_path_buf()));
        }
        let plots = root.folder("plots", Access::Shared)?;
        Ok(Self { root, plots })
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        self.root.path()
    }

    /// The folder's handle, for the files a launch adds.
    pub fn dir(&self) -> &FolderDir {
        &self.root
    }

    /// Starts `run.mcap`, recorded as the run goes.
    pub fn recording(&self, scenario: &Scenario) -> Result<crate::Recording, RecordError> {
        let file = self.root.create("run.mcap", Access::Shared)?;
        Ok(crate::Recording::new(
            file,
            self.root.join("run.mcap"),
            scenario,
        )?)
    }

    /// Writes `scenario.toml`, the resolved scenario (a launch writes it first, for its
    /// children to read).
    pub fn write_scenario(&self, text: &str) -> Result<(), RecordError> {
        self.write_text_unless_there("scenario.toml", text)
    }

    /// Writes the whole folder and returns the summary it wrote.
    pub fn write(&self, run: &RunData<'_>) -> Result<Summary, RecordError> {
        self.write_text_unless_there("scenario.toml", &run.scenario.to_resolved_toml())?;
        let mut events = String::new();
        for e in run.events {
            events.push_str(&serde_json::to_string(e)?);
            events.push('\n');
        }
        self.write_text("events.jsonl", &events)?;
        let mut samples: Vec<&Sample> = run.samples.iter().collect();
        samples.sort_by_key(|s| (s.tick, s.agent));
        let mut header: Vec<String> = ["time", "tick", "agent"].map(String::from).to_vec();
        header.extend(run.scenario.law.spec().columns(run.scenario));
        self.write_telemetry(&samples, header)?;
        let mut summary = summarize(run);
        // The plots are drawn into a private scratch folder (the plotting code writes to a
        // path), then written into `plots/` through its handle.
        let scratch =
            private_folder("flotilla-plots-", &std::env::temp_dir()).map_err(|source| {
                RecordError::Io {
                    path: std::env::temp_dir(),
                    source,
                }
            })?;
        summary.plots = self.write_plots(run, &summary, scratch.path());
        self.keep_plots(scratch.path())?;
        self.write_text(
            "summary.json",
            &(serde_json::to_string_pretty(&summary)? + "\n"),
        )?;
        Ok(summary)
    }

    fn write_text(&self, name: &str, text: &str) -> Result<(), RecordError> {
        self.root.write_new(name, text.as_bytes(), Access::Shared)
    }

    /// [`RunFolder::write_text`], unless the file already holds `text` (a launch writes its
    /// resolved scenario at the start, for its children). Rewriting a file truncates it, and
    /// ext4 then writes it back when it is closed, waiting on a busy disk: a launcher's loop
    /// was seen stalled 0.4 s there.
    fn write_text_unless_there(&self, name: &str, text: &str) -> Result<(), RecordError> {
        match self.root.read(name) {
            Ok(there) if there == text.as_bytes() => Ok(()),
            Ok(_) => self.root.replace(name, text.as_bytes()),
            Err(e) if e.kind() == ErrorKind::NotFound => self.write_text(name, text),
            Err(source) => Err(RecordError::Io {
                path: self.root.join(name),
                source,
            }),
        }
    }

    fn write_telemetry(&self, samples: &[&Sample], names: Vec<String>) -> Result<(), RecordError> {
        let path = self.root.join("telemetry.csv");
        let csv_err = |source| RecordError::Csv {
            path: path.clone(),
            source,
        };
        let file = self.root.create("telemetry.csv", Access::Shared)?;
        let mut out = csv::Writer::from_writer(file);
        out.write_record(names).map_err(csv_err)?;
        let mut row: Vec<String> = Vec::new();
        for s in samples {
            row.clear();
            row.extend([
                format_number(s.time),
                s.tick.to_string(),
                s.agent.to_string(),
            ]);
            row.extend(s.xi.iter().map(|v| format_number(*v)));
            if let Some(v) = &s.vehicle {
                let numbers = v.state.iter().chain(&v.desired).chain(&v.controls);
                row.extend(numbers.map(|x| format_number(*x)));
                row.extend([v.tracking_error, v.goal_error, v.sync_error].map(format_number));
            }
            out.write_record(&row).map_err(csv_err)?;
        }
        out.flush().map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })
    }

    /// Writes every file drawn in `scratch` into `plots/`, in name order.
    fn keep_plots(&self, scratch: &Path) -> Result<(), RecordError> {
        let io = |source| RecordError::Io {
            path: scratch.to_path_buf(),
            source,
        };
        let mut drawn: Vec<(String, PathBuf)> = Vec::new();
        for entry in std::fs::read_dir(scratch).map_err(io)? {
            let entry = entry.map_err(io)?;
            if entry.file_type().map_err(io)?.is_file()
                && let Some(name) = entry.file_name().to_str()
            {
                drawn.push((name.to_owned(), entry.path()));
            }
        }
        drawn.sort();
        for (name, path) in drawn {
            let bytes = std::fs::read(&path).map_err(io)?;
            self.plots.write_new(&name, &bytes, Access::Shared)?;
        }
        Ok(())
    }

    /// Draws the plots into `dir`; returns the notes for the summary (files written, or why
    /// not).
    fn write_plots(&self, run: &RunData<'_>, summary: &Summary, dir: &Path) -> Vec<String> {
        if let Err(why) = fonts::ensure_font() {
            return vec![format!("plots skipped: {why}")];
        }
        let mut notes = Vec::new();
        let mut attempt = |name: &str, result: Result<(), String>| match result {
            Ok(()) => notes.push(format!("plots/{name}")),
            Err(e) => notes.push(format!("plots/{name} failed: {e}")),
        };
        for figure in &summary.figures {
            let file = figure.file();
            attempt(file, crate::render::draw(&dir.join(file), figure));
        }
        if run.scenario.topology.is_switching() {
            let graphs = run.scenario.topology.graphs().len();
            attempt(
                "switching.png",
                plots::switching(
                    &dir.join("switching.png"),
                    run.events,
                    graphs,
                    summary.final_time,
                ),
            );
        }
        if !summary.timing.agents.is_empty() {
            let title = format!(
                "{}: timing ({} clock, {:.0} ticks/s)",
                run.scenario.name, summary.timing.clock, summary.timing.ticks_per_second
            );
            attempt(
                "timing.png",
                crate::timing_plot::timing(&dir.join("timing.png"), &summary.timing, &title),
            );
        }
        notes
    }
}

/// Shortest representation that reads back to the same f64 (Rust's `Display` for f64).
fn format_number(x: f64) -> String {
    format!("{x}")
}

/// Writes a run folder in one call: creates `dir`, writes everything, returns the summary.
pub fn write_run_folder(dir: &Path, run: &RunData<'_>) -> Result<Summary, RecordError> {
    let folder = RunFolder::create(dir)?;
    folder.write(run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::os::unix::fs::PermissionsExt;

    /// A private base folder for one test, removed at its end.
    fn base(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("flotilla-folder-{name}-"))
            .tempdir()
            .expect("a temporary folder")
    }

    #[test]
    fn a_file_that_already_holds_the_text_is_not_rewritten() {
        let base = base("once");
        let dir = base.path().join("run");
        let folder = RunFolder::create(&dir).unwrap();
        let path = dir.join("scenario.toml");
        fs::write(&path, "name = \"a\"\n").unwrap();
        // Dated a day back: a rewrite now would show.
        let before = std::time::SystemTime::now() - std::time::Duration::from_secs(86_400);
        fs::File::options()
            .write(true)
            .open(&path)
            .unwrap()
            .set_modified(before)
            .unwrap();
        let modified = || fs::metadata(&path).unwrap().modified().unwrap();
        folder
            .write_text_unless_there("scenario.toml", "name = \"a\"\n")
            .unwrap();
        assert_eq!(modified(), before, "rewritten although unchanged");
        folder
            .write_text_unless_there("scenario.toml", "name = \"b\"\n")
            .unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "name = \"b\"\n");
        assert_ne!(modified(), before);
        assert!(!dir.join("scenario.toml.tmp").exists());
    }

    #[test]
    fn only_a_new_or_empty_private_folder_of_the_caller_is_taken() {
        let base = base("refuse");
        let usage = |path: &Path| match RunFolder::create(path) {
            Err(e) if e.is_usage() => e.to_string(),
            Err(e) => panic!("{}: not a usage error: {e}", path.display()),
            Ok(_) => panic!("{} was taken", path.display()),
        };
        let file = base.path().join("a-file");
        fs::write(&file, "x").unwrap();
        assert!(usage(&file).contains("not a folder"), "{}", usage(&file));
        assert!(usage(Path::new("/dev/null")).contains("not a folder"));
        assert!(usage(&file.join("below")).contains("os error"));
        let link = base.path().join("a-link");
        std::os::unix::fs::symlink(base.path(), &link).unwrap();
        assert!(usage(&link).contains("symbolic link"), "{}", usage(&link));
        let full = base.path().join("full");
        fs::create_dir(&full).unwrap();
        fs::write(full.join("x"), "x").unwrap();
        assert!(matches!(
            RunFolder::create(&full),
            Err(RecordError::NotEmpty(_))
        ));
        let open = base.path().join("open");
        fs::create_dir(&open).unwrap();
        fs::set_permissions(&open, fs::Permissions::from_mode(0o777)).unwrap();
        assert!(usage(&open).contains("mode 777"), "{}", usage(&open));
        let empty = base.path().join("empty");
        fs::create_dir(&empty).unwrap();
        fs::set_permissions(&empty, fs::Permissions::from_mode(0o700)).unwrap();
        RunFolder::create(&empty).expect("an empty private folder of mine");
        assert!(empty.join("plots").is_dir());
        let new = base.path().join("a/b/run");
        RunFolder::create(&new).expect("a new folder and its parents");
        let mode = fs::metadata(&new).unwrap().permissions().mode();
        assert_eq!(mode & 0o022, 0, "mode {mode:o}");
    }

    #[test]
    fn someone_elses_empty_folder_is_refused() {
        if !rustix::process::geteuid().is_root() {
            eprintln!("skipped: only root can give a folder to another user");
            return;
        }
        let base = base("foreign");
        let theirs = base.path().join("theirs");
        fs::create_dir(&theirs).unwrap();
        std::os::unix::fs::chown(&theirs, Some(65534), Some(65534)).unwrap();
        match RunFolder::create(&theirs) {
            Err(e @ RecordError::Unusable { .. }) => {
                assert!(e.to_string().contains("belongs to user 65534"), "{e}");
            }
            other => panic!("someone else's folder: {other:?}"),
        }
        assert_eq!(fs::read_dir(&theirs).unwrap().count(), 0, "nothing written");
    }

    #[test]
    fn files_are_created_exclusively_and_never_through_a_link() {
        let base = base("links");
        let dir = base.path().join("run");
        let folder = RunFolder::create(&dir).unwrap();
        let target = base.path().join("target");
        fs::write(&target, "precious").unwrap();
        std::os::unix::fs::symlink(&target, dir.join("summary.json")).unwrap();
        let refused = folder
            .dir()
            .write_new("summary.json", b"{}", Access::Shared);
        assert!(refused.is_err(), "written through a link");
        fs::write(dir.join("events.jsonl"), "there").unwrap();
        assert!(
            folder
                .dir()
                .write_new("events.jsonl", b"x", Access::Shared)
                .is_err(),
            "an existing file is not overwritten"
        );
        assert_eq!(fs::read_to_string(&target).unwrap(), "precious");
        assert!(folder.dir().folder("../x", Access::Shared).is_err());
        assert!(folder.dir().create("a/b", Access::Shared).is_err());
    }

    #[test]
    fn the_handle_follows_the_folder_it_made_not_its_name() {
        let base = base("moved");
        let dir = base.path().join("run");
        let folder = RunFolder::create(&dir).unwrap();
        let logs = folder.dir().folder("logs", Access::Private).unwrap();
        let moved = base.path().join("moved");
        fs::rename(&dir, &moved).unwrap();
        // Someone puts a folder of links where the run was.
        let decoy = base.path().join("decoy");
        fs::write(&decoy, "precious").unwrap();
        fs::create_dir_all(dir.join("logs")).unwrap();
        std::os::unix::fs::symlink(&decoy, dir.join("summary.json")).unwrap();
        std::os::unix::fs::symlink(&decoy, dir.join("logs/pids.json")).unwrap();
        folder
            .dir()
            .write_new("summary.json", b"{}", Access::Shared)
            .unwrap();
        // A path through the handle reaches the folder made, not the decoy.
        let held = logs.held_path();
        assert!(held.starts_with("/proc/"), "{}", held.display());
        fs::write(held.join("agent-1.log"), "by the handle").unwrap();
        assert_eq!(
            fs::read_to_string(moved.join("logs/agent-1.log")).unwrap(),
            "by the handle"
        );
        logs.replace("pids.json", b"[1]").unwrap();
        logs.replace("pids.json", b"[2]").unwrap();
        assert_eq!(fs::read_to_string(&decoy).unwrap(), "precious");
        assert_eq!(
            fs::read_to_string(moved.join("summary.json")).unwrap(),
            "{}"
        );
        assert_eq!(
            fs::read_to_string(moved.join("logs/pids.json")).unwrap(),
            "[2]"
        );
        let mode = fs::metadata(moved.join("logs"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o077, 0, "a private folder: mode {mode:o}");
    }
}
