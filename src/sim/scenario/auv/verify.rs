//! `run --verify` for the chapter-6 missions: the travelled path (x, y, z) of the last run
//! checked against the mission's hills and spheres with parry3d-f64
//! ([`crate::sim::world::parry_path_check`]), independently of the planner's (6.1.3).

use super::Auv;
use crate::sim::scenario::Verification;
use crate::sim::world::parry_path_check;
use crate::sim::SimError;

/// Rings and sectors of each hill's mesh (the tessellation error is reported with the result).
const RINGS: usize = 64;
const SECTORS: usize = 512;

/// The check of `auv`'s last run.
pub(super) fn path_check(auv: &Auv) -> Result<Verification, SimError> {
    let world = auv.mission()?.world;
    let run = &auv.run;
    let column = |name: &str| {
        run.signal(name)
            .map(|s| s.values.as_slice())
            .ok_or_else(|| SimError::NoSolution(format!("--verify: the run has no `{name}` column")))
    };
    let (x, y, z) = (column("x")?, column("y")?, column("z")?);
    let n = run.t.len().min(x.len()).min(y.len()).min(z.len());
    let points: Vec<[f64; 3]> = (0..n).map(|k| [x[k], y[k], z[k]]).collect();
    let c = parry_path_check(&world, &run.t[..n], &points, RINGS, SECTORS)?;
    Ok(Verification {
        checker: format!("parry3d-f64: hills as {RINGS}x{SECTORS} meshes, spheres as balls"),
        samples: n,
        min_distance: c.min_distance,
        not_clear: c.not_clear,
        tessellation_error: c.tessellation_error,
        depth_range: Some(c.depth_range),
    })
}
