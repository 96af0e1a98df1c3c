//! Vehicle models and canonical forms (chapter 1).
//!
//! Each model implements [`ControlAffine`]: the driftless system q̇ = G(q) u of (2.0.1), with
//! its vector fields g_j symbolic (for Lie brackets, [`crate::sim::math::lie`]) and a fast
//! numeric right-hand side for simulation.

pub mod auv_kinematics;
pub mod car;
pub mod chained;
pub mod hopping;
pub mod nps_auv;
pub mod power;
pub mod unicycle;

use crate::sim::math::expr::ExprVec;

/// A driftless control-affine system q̇ = Σ g_j(q) u_j = G(q) u, (2.0.1), with constraints Aᵀ(q) q̇ = 0, (1.1.1).
pub trait ControlAffine {
    /// Short model name, e.g. `"unicycle"`.
    fn name(&self) -> &'static str;
    /// Names of the state components q_i, in order.
    fn state_names(&self) -> Vec<String>;
    /// Names of the inputs u_j, in order.
    fn input_names(&self) -> Vec<String>;
    /// The vector fields g_1, …, g_m of (2.0.1), symbolic in `Var(i)` = q_i.
    fn fields(&self) -> Vec<ExprVec>;
    /// The rows a_iᵀ(q) of Aᵀ(q) in (1.1.1), symbolic in `Var(i)` = q_i; Aᵀ G = 0.
    fn constraints(&self) -> Vec<ExprVec>;
    /// Fast numeric q̇ = G(q) u written into `dq` (no symbolic evaluation).
    fn rhs(&self, q: &[f64], u: &[f64], dq: &mut [f64]);

    /// Dimension n of the state.
    fn state_dim(&self) -> usize {
        self.state_names().len()
    }
    /// Number m of inputs.
    fn input_dim(&self) -> usize {
        self.input_names().len()
    }
}

/// Threshold on |cos| below which a transform to chained form reports a singular configuration.
///
/// At |cos θ| < 1e-9, tan θ exceeds 1e9 and sec θ loses all useful precision, so the transforms
/// of section 1.3 refuse rather than return huge or infinite numbers.
pub const SINGULAR_COS: f64 = 1e-9;

/// Shared test helpers for the model files.
#[cfg(test)]
pub(crate) mod test_util {
    use super::ControlAffine;
    use crate::sim::math::expr::eval_vec;

    pub use crate::sim::math::rng::Rng;

    /// Asserts |got_i − want_i| ≤ abs + rel·|want_i| componentwise.
    pub fn assert_close(got: &[f64], want: &[f64], abs: f64, rel: f64, ctx: &str) {
        assert_eq!(got.len(), want.len(), "{ctx}: lengths differ");
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= abs + rel * w.abs(),
                "{ctx}: component {i}: {g} vs {w}\n got {got:?}\nwant {want:?}"
            );
        }
    }

    /// Checks Aᵀ(q) G(q) = 0 and that `rhs` agrees with the symbolic fields at `q`.
    pub fn check_model_consistency(m: &dyn ControlAffine, q: &[f64], u: &[f64]) {
        let fields = m.fields();
        let cons = m.constraints();
        assert_eq!(fields.len(), m.input_dim());
        for (i, a) in cons.iter().enumerate() {
            let av = eval_vec(a, q);
            for (j, g) in fields.iter().enumerate() {
                let gv = eval_vec(g, q);
                let dot: f64 = av.iter().zip(&gv).map(|(x, y)| x * y).sum();
                assert!(dot.abs() < 1e-12, "{}: a_{i}·g_{j} = {dot} at {q:?}", m.name());
            }
        }
        let mut dq = vec![0.0; m.state_dim()];
        m.rhs(q, u, &mut dq);
        for (k, d) in dq.iter().enumerate() {
            let sym: f64 = fields.iter().zip(u).map(|(g, uj)| g[k].eval(q) * uj).sum();
            assert!((d - sym).abs() < 1e-12, "{}: rhs component {k}: {d} vs {sym}", m.name());
        }
    }
}
