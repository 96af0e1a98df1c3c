//! Stopping cleanly on SIGINT, SIGTERM and SIGHUP (Ctrl-C, `kill`, `timeout`, a closed
//! terminal): the unfinished outputs are removed, then the process exits with 128 + the signal
//! (130 for SIGINT, 143 for SIGTERM).
//!
//! [`exit_on_signals`] starts a thread that waits for the signals. When one comes it takes the
//! registry of temporaries in flight ([`crate::output::temporaries::remove_in_flight`]), removes
//! them, reports and exits while still holding the registry, so no writer can rename a
//! temporary into place or start a new one in between. Files already renamed are complete; a
//! special file being written directly is simply left.

use std::path::PathBuf;

/// A signal that stopped the command, and what was cleaned up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Interruption {
    /// The signal's number.
    pub signal: i32,
    /// Its name (`SIGTERM`).
    pub name: &'static str,
    /// The outputs whose unfinished temporaries were removed.
    pub removed: Vec<PathBuf>,
}

impl Interruption {
    /// The exit status: 128 + the signal, as a shell reports a process killed by it.
    pub fn exit_code(&self) -> i32 {
        128 + self.signal
    }
}

/// From now on, SIGINT, SIGTERM and SIGHUP remove the temporaries in flight, call `report`
/// and exit with [`Interruption::exit_code`]. An error when the handler cannot be installed.
#[cfg(unix)]
pub fn exit_on_signals(report: impl Fn(&Interruption) + Send + 'static) -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new().name("nhsim signals".into()).spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let (removed, _hold) = crate::output::temporaries::remove_in_flight();
            let name = match signal {
                SIGINT => "SIGINT",
                SIGTERM => "SIGTERM",
                SIGHUP => "SIGHUP",
                _ => "a signal",
            };
            let interruption = Interruption { signal, name, removed };
            report(&interruption);
            signal_hook::low_level::exit(interruption.exit_code());
        }
    })?;
    Ok(())
}

/// Off Unix, signals keep their default action (the stale temporaries a killed writer leaves
/// are swept by the next run).
#[cfg(not(unix))]
pub fn exit_on_signals(_report: impl Fn(&Interruption) + Send + 'static) -> std::io::Result<()> {
    Ok(())
}
