//! Work on all cores, results in order: [`run_ordered`] hands indices to worker threads (std
//! threads, each taking the next index from a shared counter), and passes each result to the
//! caller's sink on the calling thread in index order. At most `window` results wait for an
//! earlier one, so memory stays bounded however uneven the work is. A stop request ends the
//! handing out; the work already started finishes and is passed on, so what the sink has seen
//! is always a prefix of the indices.

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::{mpsc, Condvar, Mutex};

/// The machine's threads (1 when unknown).
pub fn available_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Tells the allocator to keep the memory a run frees for the next run (once per process).
///
/// A run of a sweep allocates its recordings (some MB) and frees them at its end; glibc hands
/// such blocks back to the kernel (`munmap`, trimming an arena's top) and the next run faults
/// them in again, page by page: a third of a `ch5_saturated_case1` run's CPU time was the
/// kernel's (2.5 s of 7.1 s for 1,000 runs; 0.05 s with this). Blocks up to 32 MB now come from
/// the arenas, which keep up to 128 MB free at their top; what a sweep holds at its peak is
/// unchanged. Only the allocator's bookkeeping changes, never a value (glibc only; elsewhere
/// nothing).
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // SAFETY: mallopt only sets the allocator's thresholds; a value it refuses is ignored.
            unsafe {
                libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
                libc::mallopt(libc::M_TRIM_THRESHOLD, 128 << 20);
            }
        });
    }
}

/// What the workers share.
struct Dispatch {
    /// The next index to hand out.
    next: usize,
    /// The next index the sink will see.
    written: usize,
    /// No more indices are handed out.
    stopped: bool,
}

/// Runs `work(i)` for `i` in `range` on `threads` threads and calls `sink(i, result)` in order
/// of `i` on this thread. Stops handing out indices when `stop()` returns true or `sink`
/// fails. Returns the end of the prefix passed to the sink (`range.end` when all were), or the
/// sink's first error.
pub fn run_ordered<T, E>(
    range: Range<usize>,
    threads: usize,
    window: usize,
    work: &(dyn Fn(usize) -> T + Sync),
    stop: &(dyn Fn() -> bool + Sync),
    sink: &mut dyn FnMut(usize, T) -> Result<(), E>,
) -> Result<usize, E>
where
    T: Send,
{
    let window = window.max(threads).max(1);
    let state = Mutex::new(Dispatch { next: range.start, written: range.start, stopped: false });
    let progress = Condvar::new();
    let lock = || state.lock().unwrap_or_else(|p| p.into_inner());
    let (tx, rx) = mpsc::channel::<(usize, T)>();
    let mut result: Result<(), E> = Ok(());
    let end = std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            let tx = tx.clone();
            let (state_ref, progress) = (&lock, &progress);
            scope.spawn(move || loop {
                let i = {
                    let mut s = state_ref();
                    while !s.stopped && s.next < range.end && s.next >= s.written + window {
                        s = progress.wait(s).unwrap_or_else(|p| p.into_inner());
                    }
                    if !s.stopped && stop() {
                        s.stopped = true;
                        progress.notify_all();
                    }
                    if s.stopped || s.next >= range.end {
                        break;
                    }
                    s.next += 1;
                    s.next - 1
                };
                if tx.send((i, work(i))).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut waiting: BTreeMap<usize, T> = BTreeMap::new();
        let mut written = range.start;
        for (i, t) in rx {
            waiting.insert(i, t);
            let before = written;
            while let Some(t) = waiting.remove(&written) {
                if result.is_ok() {
                    result = sink(written, t);
                    if result.is_err() {
                        lock().stopped = true;
                    }
                }
                written += 1;
            }
            if written != before {
                lock().written = written;
                progress.notify_all();
            }
        }
        written
    });
    result.map(|()| end)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn results_come_in_order_on_any_number_of_threads() {
        for threads in [1, 2, 5] {
            let mut seen = Vec::new();
            // Uneven work: later indices finish first.
            let work = |i: usize| {
                std::thread::sleep(std::time::Duration::from_micros(((50 - i % 50) * 20) as u64));
                i * i
            };
            let end = run_ordered(3..103, threads, 8, &work, &|| false, &mut |i, v| -> Result<(), ()> {
                assert_eq!(v, i * i);
                seen.push(i);
                Ok(())
            })
            .unwrap();
            assert_eq!(end, 103);
            assert_eq!(seen, (3..103).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_stop_leaves_a_prefix() {
        let started = AtomicUsize::new(0);
        let work = |i: usize| {
            started.fetch_add(1, Ordering::SeqCst);
            i
        };
        let stop = || started.load(Ordering::SeqCst) >= 10;
        let mut seen = Vec::new();
        let end = run_ordered(0..1000, 2, 4, &work, &stop, &mut |i, _| -> Result<(), ()> {
            seen.push(i);
            Ok(())
        })
        .unwrap();
        assert!((10..20).contains(&end), "{end}");
        assert_eq!(seen, (0..end).collect::<Vec<_>>());
    }

    #[test]
    fn a_sink_error_stops_the_work() {
        let made = AtomicUsize::new(0);
        let work = |i: usize| {
            made.fetch_add(1, Ordering::SeqCst);
            i
        };
        let r = run_ordered(0..100_000, 2, 4, &work, &|| false, &mut |i, _| if i == 5 { Err(i) } else { Ok(()) });
        assert_eq!(r, Err(5));
        assert!(made.load(Ordering::SeqCst) < 100, "{}", made.load(Ordering::SeqCst));
    }
}
