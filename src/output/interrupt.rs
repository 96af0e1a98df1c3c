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

/// A stop asked for by a signal ([`finish_on_signals`]): the signal's number, 0 while none came.
#[derive(Debug, Clone, Default)]
pub struct StopRequest(std::sync::Arc<std::sync::atomic::AtomicI32>);

impl StopRequest {
    /// A request no signal raises (for callers that install no handler, and tests).
    pub fn new() -> StopRequest {
        StopRequest::default()
    }

    /// Asks for the stop (as a signal `signal` would).
    pub fn raise(&self, signal: i32) {
        self.0.store(signal, std::sync::atomic::Ordering::SeqCst);
    }

    /// The signal that asked for the stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.0.load(std::sync::atomic::Ordering::SeqCst) {
            0 => None,
            s => Some(s),
        }
    }

    /// True once a stop was asked for.
    pub fn requested(&self) -> bool {
        self.signal().is_some()
    }
}

/// The name of signal `signal` (`SIGINT`).
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        2 => "SIGINT",
        15 => "SIGTERM",
        1 => "SIGHUP",
        _ => "a signal",
    }
}

/// For long commands that can end early with valid outputs (a sweep): from now on the first
/// SIGINT, SIGTERM or SIGHUP only raises the returned [`StopRequest`] and calls `first`; the
/// command then finishes and commits what it has and exits with 128 + the signal. A second
/// signal does what [`exit_on_signals`] does: removes the temporaries in flight, calls `forced`
/// and exits.
#[cfg(unix)]
pub fn finish_on_signals(
    first: impl Fn(&'static str) + Send + 'static,
    forced: impl Fn(&Interruption) + Send + 'static,
) -> std::io::Result<StopRequest> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let request = StopRequest::new();
    let raised = request.clone();
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new().name("nhsim signals".into()).spawn(move || {
        for signal in signals.forever() {
            if !raised.requested() {
                raised.raise(signal);
                first(signal_name(signal));
                continue;
            }
            let (removed, _hold) = crate::output::temporaries::remove_in_flight();
            let interruption = Interruption { signal, name: signal_name(signal), removed };
            forced(&interruption);
            signal_hook::low_level::exit(interruption.exit_code());
        }
    })?;
    Ok(request)
}

/// Off Unix, signals keep their default action; the request is never raised.
#[cfg(not(unix))]
pub fn finish_on_signals(
    _first: impl Fn(&'static str) + Send + 'static,
    _forced: impl Fn(&Interruption) + Send + 'static,
) -> std::io::Result<StopRequest> {
    Ok(StopRequest::new())
}
