//! Fallible CLI output: what every subcommand prints goes through [`out!`] / [`outln!`]
//! (stdout) or [`errln!`] (stderr, diagnostics), never `print!`/`println!`, which panic when
//! the stream fails.
//!
//! The policy, in one place:
//!
//! - **stdout closed by the reader** (`softvision … | head -1`, `| true`): the first write that
//!   fails with `BrokenPipe` marks stdout closed; it and every later write succeed without
//!   writing. The command carries on, so the files it was asked for (`--out`, `--save-model`,
//!   overlays) are still written, and `main` exits 0 — the reader chose to stop reading, which is
//!   not the command's failure (ripgrep and fd do the same; the shell's 141 would make
//!   `set -o pipefail` scripts fail on `| head`). A command with nothing left to do but print
//!   may stop early when [`stdout_closed`] says so.
//! - **any other stdout failure** (`> /dev/full`, a full disk, an I/O error): the write returns an
//!   `io::Error` of the same kind whose message says `cannot write to stdout: …`; `?` carries it
//!   to `main`, which prints it as a one-line error and exits 1.
//! - **stderr** is for progress and warnings: a failing stderr is ignored, so diagnostics can never
//!   stop a run or lose its results.
//!
//! ```ignore
//! use crate::cli::output::{outln, errln};
//! outln!("{}x{} pixels", w, h)?;        // io::Result<()>; `?` into anyhow::Result or io::Result
//! errln!("== writing {}", dir.display()); // never fails
//! ```
//!
//! `main` calls [`flush`] after the subcommand, so output still buffered in the line writer
//! (a `print!` without a newline) reports its failure too instead of being dropped at exit.

use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a stdout write failed with `BrokenPipe`; never cleared (a closed pipe stays closed).
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether the reader of stdout has gone away (a closed pipe). Output after this is discarded.
pub(crate) fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::Relaxed)
}

/// Set while [`quietly`] runs a subcommand's body inside another command.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Runs `f` with stdout output discarded: a command that runs another one's work (`reproduce`
/// running each experiment) shows its own summary, not every table the parts print.
pub(crate) fn quietly<T>(f: impl FnOnce() -> T) -> T {
    let was = QUIET.swap(true, Ordering::Relaxed);
    let result = f();
    QUIET.store(was, Ordering::Relaxed);
    result
}

/// Writes formatted text to stdout under the policy above. Use through [`out!`] / [`outln!`].
pub(crate) fn write_stdout(args: fmt::Arguments<'_>) -> io::Result<()> {
    if stdout_closed() || QUIET.load(Ordering::Relaxed) {
        return Ok(());
    }
    let result = io::stdout().lock().write_fmt(args);
    settle(result)
}

/// Flushes stdout under the policy above; `main` calls it once the subcommand returns.
pub(crate) fn flush() -> io::Result<()> {
    if stdout_closed() {
        return Ok(());
    }
    settle(io::stdout().lock().flush())
}

/// Writes formatted text to stderr, ignoring failure (see the module doc). Use through [`errln!`].
pub(crate) fn write_stderr(args: fmt::Arguments<'_>) {
    let _ = io::stderr().lock().write_fmt(args);
}

/// Maps a stdout write result to the policy: `BrokenPipe` → closed and `Ok`, other errors named.
fn settle(result: io::Result<()>) -> io::Result<()> {
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(io::Error::new(e.kind(), StdoutError(e))),
    }
}

/// A stdout failure other than a closed pipe; its message names stdout.
#[derive(Debug)]
struct StdoutError(io::Error);

impl fmt::Display for StdoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write to stdout: {}", self.0)
    }
}

impl std::error::Error for StdoutError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

/// `print!` that returns `io::Result<()>` instead of panicking (policy in [`crate::cli::output`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::output::write_stdout(format_args!($($arg)*))
    };
}

/// `println!` that returns `io::Result<()>` instead of panicking (policy in [`crate::cli::output`]).
macro_rules! outln {
    () => {
        $crate::cli::output::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics and never fails: for progress and warnings.
macro_rules! errln {
    () => {
        $crate::cli::output::write_stderr(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::output::write_stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {errln, out, outln};

/// The message of an error chain on one line, without repeated text.
///
/// Error types often put their source's message into their own (`#[error("io: {0}")]` with
/// `#[from]`), and contexts often repeat the message they wrap; `anyhow`'s `{:#}` then prints
/// the same words twice ("Connection refused (os error 111): Connection refused (os error 111)").
/// A message already contained in the one before it is dropped; one that contains the message
/// before it replaces it.
pub(crate) fn error_line(error: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in error.chain() {
        let message = cause.to_string();
        let message = message.trim();
        if message.is_empty() {
            continue;
        }
        match parts.last_mut() {
            Some(last) if last.contains(message) => {}
            Some(last) if message.contains(last.as_str()) => *last = message.to_owned(),
            _ => parts.push(message.to_owned()),
        }
    }
    // One line: a multi-line message (a parser's report) keeps its lines, but indented.
    parts.join(": ").replace('\n', "\n  ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Wrapper(io::Error);
    impl fmt::Display for Wrapper {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "{}", self.0)
        }
    }
    impl std::error::Error for Wrapper {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_source_repeated_by_its_parent_is_printed_once() {
        let io = io::Error::new(io::ErrorKind::ConnectionRefused, "Connection refused");
        let e = anyhow::Error::new(Wrapper(io)).context("cannot connect to 127.0.0.1:9");
        assert_eq!(
            error_line(&e),
            "cannot connect to 127.0.0.1:9: Connection refused"
        );
    }

    #[test]
    fn a_context_contained_in_its_source_is_printed_once() {
        let e = anyhow::anyhow!("disconnected: reset by peer").context("disconnected");
        assert_eq!(error_line(&e), "disconnected: reset by peer");
    }

    #[test]
    fn distinct_messages_are_all_kept_in_order() {
        let e = anyhow::anyhow!("no such file").context("cannot read a.png as an image");
        assert_eq!(
            error_line(&e),
            "cannot read a.png as an image: no such file"
        );
    }

    #[test]
    fn a_full_stdout_is_an_error_that_names_stdout() {
        let full = io::Error::from_raw_os_error(28);
        let e = settle(Err(full)).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        assert!(e.to_string().starts_with("cannot write to stdout: "), "{e}");
        assert!(!stdout_closed());
    }
}
