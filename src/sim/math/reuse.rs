//! Reusing a table made from the same inputs (a speed trick for sweeps, off by default).
//!
//! A sweep over initial states runs one law thousands of times, and some of what a run builds
//! before its first step does not depend on what the sweep varies: the chapter-4 law's DRE table
//! (4.2.9) depends on α, β, Q2, R2, the u2 variant, x1(t0) and the horizon, not on x2(t0), x3(t0).
//! Inside [`with_reuse`], [`reuse_or_make`] keeps the last value made on this thread under its
//! key and hands it out again for the same key, bit for bit the value `make` would build
//! (a key holds every input of `make`, as exact bits). Outside it, `make` runs every time: the
//! plain path, which `nhsim run` takes. `tests/sweep_speed.rs` runs both and compares them.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::sync::Arc;

/// The last value [`reuse_or_make`] made on this thread inside [`with_reuse`]: kind, key, value.
type Kept = Option<(&'static str, Vec<u64>, Arc<dyn Any + Send + Sync>)>;

thread_local! {
    /// Whether reuse is on ([`with_reuse`]) on this thread.
    static ON: Cell<bool> = const { Cell::new(false) };
    /// One value per thread at most (a sweep's workers end with the sweep; the app's live-map
    /// workers keep one table each).
    static LAST: RefCell<Kept> = const { RefCell::new(None) };
}

/// Runs `f` with reuse on for this thread, then restores what was there before (also when `f`
/// panics). The value kept stays for the next call on this thread.
pub fn with_reuse<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            ON.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(ON.with(|c| c.replace(true)));
    f()
}

/// True inside [`with_reuse`] on this thread.
pub fn reusing() -> bool {
    ON.with(Cell::get)
}

/// The key of a list of numbers: their exact bits.
pub fn key_of(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// The value of `make()`: inside [`with_reuse`], the one kept from the last call with the same
/// `kind` and `key` on this thread when there is one (else made and kept); outside, made now.
/// `key` must hold every input `make` reads (as bits: see [`key_of`]); an error is never kept.
pub fn reuse_or_make<T: Send + Sync + 'static, E>(
    kind: &'static str,
    key: Vec<u64>,
    make: impl FnOnce() -> Result<T, E>,
) -> Result<Arc<T>, E> {
    if !reusing() {
        return make().map(Arc::new);
    }
    let kept = LAST.with(|c| match &*c.borrow() {
        Some((k, v, value)) if *k == kind && *v == key => value.clone().downcast::<T>().ok(),
        _ => None,
    });
    if let Some(v) = kept {
        return Ok(v);
    }
    let v = Arc::new(make()?);
    let any: Arc<dyn Any + Send + Sync> = v.clone();
    LAST.with(|c| *c.borrow_mut() = Some((kind, key, any)));
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_reused_only_inside_with_reuse_and_only_for_the_same_key() {
        let made = Cell::new(0);
        let make = |x: f64| {
            made.set(made.get() + 1);
            Ok::<_, ()>(x * 2.0)
        };
        // Outside: made every time.
        for _ in 0..2 {
            assert_eq!(*reuse_or_make("t", key_of(&[1.0]), || make(1.0)).unwrap(), 2.0);
        }
        assert_eq!(made.get(), 2);
        with_reuse(|| {
            assert!(reusing());
            for _ in 0..3 {
                assert_eq!(*reuse_or_make("t", key_of(&[1.0]), || make(1.0)).unwrap(), 2.0);
            }
            assert_eq!(made.get(), 3, "made once inside");
            // Another key (even −0 against 0, the same number) or another kind is made anew.
            assert_eq!(*reuse_or_make("t", key_of(&[3.0]), || make(3.0)).unwrap(), 6.0);
            assert_eq!(*reuse_or_make("u", key_of(&[3.0]), || make(3.0)).unwrap(), 6.0);
            reuse_or_make("u", key_of(&[-0.0]), || make(-0.0)).unwrap();
            reuse_or_make("u", key_of(&[0.0]), || make(0.0)).unwrap();
            assert_eq!(made.get(), 7);
            // Nested: still on, and the kept value survives the inner call.
            with_reuse(|| reuse_or_make("u", key_of(&[0.0]), || make(0.0)).unwrap());
            assert_eq!(made.get(), 7);
            // An error is never kept.
            assert!(reuse_or_make::<f64, _>("e", key_of(&[1.0]), || Err(())).is_err());
            assert_eq!(*reuse_or_make("e", key_of(&[1.0]), || make(1.0)).unwrap(), 2.0);
        });
        assert!(!reusing());
        reuse_or_make("u", key_of(&[0.0]), || make(0.0)).unwrap();
        assert_eq!(made.get(), 9);
        // The kept value waits for the next `with_reuse` on this thread.
        with_reuse(|| reuse_or_make("e", key_of(&[1.0]), || make(1.0)).unwrap());
        assert_eq!(made.get(), 9);
    }
}
