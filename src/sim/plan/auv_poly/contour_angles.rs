//! The angles of the contour search (6.2.16), `α = 2πj/n`, as a table of `(sin α, cos α)`
//! ([`ContourAngles`]): built by rotation, one multiply-add pair per angle instead of a library
//! call, and kept per thread so that replans reuse it.

use std::cell::RefCell;
use std::ops::Deref;
use std::rc::Rc;

/// Angles between re-anchorings of the rotation on the library's sine and cosine.
const ANCHOR_EVERY: usize = 32;

/// `(sin α, cos α)` of the contour angles `α = 2πj/n`, `j = 0..n`. Each entry is the previous
/// one turned by `2π/n` (angle addition), re-anchored on the library every [`ANCHOR_EVERY`]
/// angles, so it differs from the plain [`ContourAngles::exact`] by about 1e-15 (tested); the
/// anchors are the library's own bits.
#[derive(Debug, Clone)]
pub(super) struct ContourAngles(Rc<[(f64, f64)]>);

impl ContourAngles {
    /// The table for `n` angles: the last one built on this thread when it has `n` entries
    /// (replans reuse it), otherwise [`ContourAngles::by_rotation`], kept for next time.
    pub(super) fn cached(n: usize) -> ContourAngles {
        thread_local! {
            static LAST: RefCell<Option<ContourAngles>> = const { RefCell::new(None) };
        }
        LAST.with(|last| {
            let mut last = last.borrow_mut();
            if let Some(table) = last.as_ref().filter(|t| t.len() == n) {
                return table.clone();
            }
            let table = ContourAngles::by_rotation(n);
            *last = Some(table.clone());
            table
        })
    }

    /// The table for `n` angles, built by rotation.
    pub(super) fn by_rotation(n: usize) -> ContourAngles {
        let step = std::f64::consts::TAU / n as f64;
        let (ss, cs) = step.sin_cos();
        let mut angles: Vec<(f64, f64)> = Vec::with_capacity(n);
        let (mut sa, mut ca) = (0.0f64, 1.0f64);
        for j in 0..n {
            if j % ANCHOR_EVERY == 0 {
                (sa, ca) = ContourAngles::exact(n, j);
            }
            angles.push((sa, ca));
            (sa, ca) = (sa * cs + ca * ss, ca * cs - sa * ss);
        }
        ContourAngles(angles.into())
    }

    /// The plain value entry `j` of `n` stands for: the library's `(sin α, cos α)`, `α = j·2π/n`.
    pub(super) fn exact(n: usize, j: usize) -> (f64, f64) {
        (j as f64 * (std::f64::consts::TAU / n as f64)).sin_cos()
    }
}

impl Deref for ContourAngles {
    type Target = [(f64, f64)];

    fn deref(&self) -> &[(f64, f64)] {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rotated_table_is_the_library_to_rounding() {
        for n in [4, 37, 360, 3600] {
            let table = ContourAngles::by_rotation(n);
            assert_eq!(table.len(), n);
            let mut worst: f64 = 0.0;
            for (j, &(s, c)) in table.iter().enumerate() {
                let (se, ce) = ContourAngles::exact(n, j);
                if j % ANCHOR_EVERY == 0 {
                    assert_eq!((s.to_bits(), c.to_bits()), (se.to_bits(), ce.to_bits()), "anchor {j} of {n}");
                }
                worst = worst.max((s - se).abs()).max((c - ce).abs());
            }
            assert!(worst < 2e-15, "{n} angles: {worst:e}");
        }
    }

    #[test]
    fn the_cached_table_is_the_rotated_one_and_is_reused() {
        let a = ContourAngles::cached(360);
        let b = ContourAngles::cached(360);
        assert!(Rc::ptr_eq(&a.0, &b.0), "the second call reuses the table");
        let fresh = ContourAngles::by_rotation(360);
        assert!(a
            .iter()
            .zip(fresh.iter())
            .all(|(x, y)| x.0.to_bits() == y.0.to_bits() && x.1.to_bits() == y.1.to_bits()));
        assert_eq!(ContourAngles::cached(90).len(), 90);
    }
}
