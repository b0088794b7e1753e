//! Parent watchdog: a child process exits as soon as its parent is gone.
//!
//! # Design
//!
//! `flotilla launch` starts every child (agents, supervisor) with its stdin connected to a
//! pipe and keeps the write end open, writing nothing, for the child's whole life. The child
//! calls [`exit_when_stdin_closes`], which starts a thread blocked in `read` on stdin. When the
//! parent dies — normally, by panic, or by SIGKILL — the kernel closes all its file
//! descriptors, the pipe's write end among them, and the child's `read` returns end-of-file:
//! the thread then exits the process. Nothing is polled, no signal is needed, and it works the
//! same on every Unix and on Windows.
//!
//! Requirements on the parent: keep each child's `ChildStdin` alive until the child should go
//! (dropping it is also how to stop a child gracefully-by-force), and never let another process
//! inherit the write end (Rust's `std::process` opens pipes close-on-exec, so siblings don't).
//!
//! The watchdog is opt-in (a command-line flag of the child): a process run by hand from a
//! terminal or with stdin at `/dev/null` must not enable it, or it would exit at once or eat the
//! terminal's input.

use std::io::Read;
use std::thread::JoinHandle;

/// Starts a thread that reads `reader` until end-of-file or a read error, discarding what it
/// reads, then calls `on_close` once.
pub fn on_eof<R, F>(mut reader: R, on_close: F) -> std::io::Result<JoinHandle<()>>
where
    R: Read + Send + 'static,
    F: FnOnce() + Send + 'static,
{
    std::thread::Builder::new()
        .name("parent-watchdog".into())
        .spawn(move || {
            let mut buffer = [0u8; 256];
            loop {
                match reader.read(&mut buffer) {
                    Ok(0) => break,
                    Ok(_) => continue,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                    Err(_) => break,
                }
            }
            on_close();
        })
}

/// Exits the process with `exit_code` as soon as stdin reaches end-of-file (the parent holding
/// its write end died or let go). Call early in `main` of a child process; see the module
/// documentation for the design.
///
/// The exit is `std::process::exit`: no destructors run, so no Zenoh call happens at exit;
/// peers see this process's liveliness tokens vanish when its TCP links close.
pub fn exit_when_stdin_closes(exit_code: i32) -> std::io::Result<()> {
    on_eof(std::io::stdin(), move || {
        tracing::warn!("stdin closed: the parent process is gone; exiting");
        std::process::exit(exit_code);
    })
    .map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::process::{Command, Stdio};
    use std::sync::mpsc;
    use std::time::Duration;

    /// Generous hang guard for the tests below; a pass never waits this long.
    const HANG_GUARD: Duration = Duration::from_secs(20);

    #[test]
    fn eof_fires_once_the_writer_is_gone_not_before() {
        let (reader, mut writer) = std::io::pipe().expect("pipe");
        let (fired, fired_rx) = mpsc::channel();
        let handle =
            on_eof(reader, move || fired.send(()).expect("receiver alive")).expect("spawn");
        writer
            .write_all(b"noise the watchdog ignores")
            .expect("write");
        writer.flush().expect("flush");
        assert_eq!(fired_rx.try_recv(), Err(mpsc::TryRecvError::Empty));
        drop(writer);
        fired_rx
            .recv_timeout(HANG_GUARD)
            .expect("on_close called after EOF");
        handle.join().expect("thread ends");
    }

    /// Entry point of the child process of the next test (not a test by itself).
    #[test]
    #[ignore = "child-process entry, run by child_exits_when_its_stdin_closes"]
    fn watchdog_child_entry() {
        if std::env::var_os("FLOTILLA_WATCHDOG_CHILD").is_none() {
            return;
        }
        exit_when_stdin_closes(17).expect("watchdog");
        println!("ready");
        std::io::stdout().flush().expect("flush");
        std::thread::sleep(HANG_GUARD * 2);
        std::process::exit(1);
    }

    #[test]
    fn child_exits_when_its_stdin_closes() {
        let exe = std::env::current_exe().expect("test binary");
        let mut child = Command::new(exe)
            .args([
                "--ignored",
                "--exact",
                "watchdog::tests::watchdog_child_entry",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("FLOTILLA_WATCHDOG_CHILD", "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn child");
        let mut stdout = child.stdout.take().expect("piped");
        let mut seen = String::new();
        let mut byte = [0u8; 1];
        while !seen.contains("ready") {
            let n = stdout.read(&mut byte).expect("read child stdout");
            assert_ne!(n, 0, "child ended before it was ready: {seen:?}");
            seen.push(byte[0] as char);
        }
        // What the kernel does to the pipe when the parent is SIGKILLed: its end is closed.
        drop(child.stdin.take());
        let (done, done_rx) = mpsc::channel();
        std::thread::spawn(move || done.send(child.wait()).expect("receiver alive"));
        let status = done_rx
            .recv_timeout(HANG_GUARD)
            .expect("child exited after its stdin closed")
            .expect("wait");
        assert_eq!(status.code(), Some(17));
    }
}
