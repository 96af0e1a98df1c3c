//! Work spread over the machine's threads, with the results in order and bit for bit the same
//! as on one thread.
//!
//! On wasm32 (the browser build) there is one thread: the page's thread cannot block on
//! workers, and `std::thread::spawn` is not available there. Every caller that used to spawn
//! threads goes through these three shapes instead, so the web build takes the one-thread path
//! with the same results:
//!
//! - [`map`]: independent jobs, results in the jobs' order (the comparison's laws, the
//!   formation's groups);
//! - [`join`]: two closures at once (the renderer's large-point path);
//! - [`pipeline`]: a producer handing pieces to a consumer (the smooth scene's analysis, which
//!   runs beside the simulation).
//!
//! [`with_threads`] fixes the thread count on the calling thread: the tests run the threaded
//! and the one-thread path and compare them bit for bit.

use std::cell::Cell;
use std::sync::Mutex;

thread_local! {
    /// The thread count fixed by [`with_threads`] on this thread, if any.
    static FIXED: Cell<Option<usize>> = const { Cell::new(None) };
}

/// The threads work may use: the machine's (`available_parallelism`), 1 on wasm32, or what
/// [`with_threads`] fixed on this thread.
pub fn threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        return 1;
    }
    FIXED.with(Cell::get).unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1)
}

/// Runs `f` with [`threads`] returning `n` (at least 1) on this thread, then restores the
/// previous value (also when `f` panics).
pub fn with_threads<R>(n: usize, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<usize>);
    impl Drop for Restore {
        fn drop(&mut self) {
            FIXED.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(FIXED.with(|c| c.replace(Some(n.max(1)))));
    f()
}

/// Runs `f` on every job, on up to [`threads`] threads (this one included), each thread taking
/// the next job in the order given when it is free (put the longest first); the results come
/// back in the jobs' order. One thread runs them one after another, here.
pub fn map<T: Send, R: Send>(jobs: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    let workers = threads().min(jobs.len());
    if workers <= 1 {
        return jobs.into_iter().map(f).collect();
    }
    let n = jobs.len();
    let queue = Mutex::new(jobs.into_iter().enumerate());
    let work = || {
        let mut done = Vec::new();
        loop {
            // A poisoned queue means another worker panicked: stop; its join re-raises it.
            let next = queue.lock().ok().and_then(|mut q| q.next());
            let Some((i, job)) = next else { break };
            done.push((i, f(job)));
        }
        done
    };
    let mut all: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (1..workers).map(|_| s.spawn(work)).collect();
        let mut all = work();
        for h in handles {
            all.extend(h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
        }
        all
    });
    // Each index was taken exactly once.
    debug_assert_eq!(all.len(), n);
    all.sort_by_key(|(i, _)| *i);
    all.into_iter().map(|(_, r)| r).collect()
}

/// Runs `a` and `b`, `b` on a second thread when there is one; returns both results.
pub fn join<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    if threads() <= 1 {
        let ra = a();
        return (ra, b());
    }
    std::thread::scope(|s| {
        let hb = s.spawn(b);
        let ra = a();
        (ra, hb.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
    })
}

/// Runs `produce`, which hands pieces to the sink it is given, and folds each piece into
/// `state` with `step`, in the order sent: on a second thread as the pieces arrive when there
/// is one, else here as each is sent. Returns what `produce` returned and the final state.
pub fn pipeline<P: Send, S: Send, A>(
    state: S,
    mut step: impl FnMut(&mut S, P) + Send,
    produce: impl FnOnce(&mut dyn FnMut(P)) -> A,
) -> (A, S) {
    if threads() <= 1 {
        let mut state = state;
        let a = produce(&mut |p| step(&mut state, p));
        return (a, state);
    }
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel::<P>();
        let worker = s.spawn(move || {
            let mut state = state;
            for p in rx {
                step(&mut state, p);
            }
            state
        });
        // A send fails only when the worker has panicked; its join re-raises that.
        let a = produce(&mut |p| {
            let _ = tx.send(p);
        });
        drop(tx);
        (a, worker.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Floating-point work whose result depends on every bit of its input.
    fn work(seed: u64) -> Vec<f64> {
        let mut x = seed as f64 * 0.1 + 0.3;
        (0..2000)
            .map(|k| {
                x = (x * 1.000_1 + (k as f64).sin()).fract() + x.sqrt();
                x
            })
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn map_gives_the_same_bits_in_the_same_order_on_one_thread_and_on_four() {
        let jobs: Vec<u64> = (0..13).collect();
        let one = with_threads(1, || map(jobs.clone(), work));
        let four = with_threads(4, || map(jobs.clone(), work));
        assert_eq!(one.len(), 13);
        for (k, (a, b)) in one.iter().zip(&four).enumerate() {
            assert_eq!(bits(a), bits(b), "job {k}");
            assert_eq!(bits(a), bits(&work(k as u64)), "job {k} is in its place");
        }
    }

    #[test]
    fn map_uses_several_threads_when_it_has_them_and_one_when_it_has_one() {
        let ids = |n| {
            with_threads(n, || {
                let mut v = map((0..16).collect::<Vec<u32>>(), |_| {
                    std::thread::sleep(std::time::Duration::from_millis(2));
                    std::thread::current().id()
                });
                v.sort_by_key(|id| format!("{id:?}"));
                v.dedup();
                v.len()
            })
        };
        assert_eq!(ids(1), 1);
        assert!(ids(3) > 1);
    }

    #[test]
    fn join_and_pipeline_agree_on_one_thread_and_two() {
        for n in [1, 2] {
            let (a, b) = with_threads(n, || join(|| work(1), || work(2)));
            assert_eq!(bits(&a), bits(&work(1)));
            assert_eq!(bits(&b), bits(&work(2)));
            let (sent, folded) = with_threads(n, || {
                pipeline(
                    Vec::new(),
                    |acc: &mut Vec<f64>, piece: Vec<f64>| acc.extend(piece.iter().map(|x| x * 2.0)),
                    |sink| {
                        for k in 0..5 {
                            sink(work(k));
                        }
                        5
                    },
                )
            });
            assert_eq!(sent, 5);
            let expected: Vec<f64> = (0..5).flat_map(work).map(|x| x * 2.0).collect();
            assert_eq!(bits(&folded), bits(&expected), "{n} threads");
        }
    }

    #[test]
    fn with_threads_restores_the_previous_count() {
        let outer = threads();
        with_threads(1, || {
            assert_eq!(threads(), 1);
            with_threads(3, || assert_eq!(threads(), 3));
            assert_eq!(threads(), 1);
        });
        assert_eq!(threads(), outer);
    }
}
