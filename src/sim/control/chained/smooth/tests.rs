//! Tests of the chapter-4 law and its analysis.

use super::*;
use crate::sim::control::chained::simulate_law;

fn law(u2: &str) -> SmoothLaw {
    let u2 = U2_VARIANTS.iter().find(|o| o.0 == u2).expect("a u2 spelling").1;
    SmoothLaw::new(SmoothParams { u2, ..SmoothParams::default() }).unwrap()
}

fn norm_at(run: &crate::sim::control::chained::LawRun, t: f64) -> f64 {
    let k = run.t.iter().position(|&s| s >= t - 1e-9).unwrap();
    run.x[k].iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[test]
fn are_variant_reproduces_the_reference_norms() {
    // Independent implementation (issue 3): ‖x‖ = 0.198, 0.0946, 0.0030, 8.85e-5 at 5, 10, 15, 20 s.
    let mut l = law("are");
    let run = simulate_law(&mut l, &[0.0, 0.0, 1.0], 1e-3, 20.0).unwrap();
    let want = [(5.0, 0.198), (10.0, 0.0946), (15.0, 0.0030), (20.0, 8.85e-5)];
    for (t, w) in want {
        let got = norm_at(&run, t);
        assert!((got - w).abs() / w < 0.02, "t = {t}: ‖x‖ = {got}, reference {w}");
    }
    let are = l.are().unwrap();
    assert!(are.residual <= 1e-9);
}

#[test]
fn dre_tables_satisfy_the_riccati_equation() {
    for v in ["dre", "dre_printed"] {
        let mut l = law(v);
        let mut i0 = [0.0];
        l.start(&[0.0, 0.0, 1.0], 20.0, &mut i0).unwrap();
        let d = l.dre().unwrap();
        assert!(d.residual() <= 1e-9, "{v}: {}", d.residual());
        assert!(d.terminal_residual <= 1e-9);
    }
}

/// The run with the law's DRE table (1/64 s nodes, cubic Hermite between them) against one
/// with a table 16× finer: the states agree to 5e-8 over the reference run, for both DRE
/// variants (measured 2.0e-8; it is the interpolation, ~h⁴: 3.3e-9 with 0.01 s nodes).
#[test]
fn dre_table_spacing_does_not_change_the_run() {
    for v in ["dre", "dre_printed"] {
        let x0 = [0.3, -0.2, 1.0];
        let mut coarse = law(v);
        let a = crate::sim::control::chained::simulate_law(&mut coarse, &x0, 1e-3, 20.0).unwrap();
        let mut fine = law(v);
        fine.dre_step = DRE_TABLE_STEP / 16.0;
        let b = crate::sim::control::chained::simulate_law(&mut fine, &x0, 1e-3, 20.0).unwrap();
        let worst = a.x.as_flat().iter().zip(b.x.as_flat()).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        eprintln!("{v}: largest state difference {worst:.2e}");
        assert!(worst < 5e-8, "{v}: {worst:e}");
        assert!(fine.dre().unwrap().residual() < coarse.dre().unwrap().residual());
    }
}

#[test]
fn dre_table_does_not_depend_on_where_it_starts() {
    // T_h = run + 15 s with the frozen-pair ARE terminal against a table from 200 s.
    let mut short = law("dre");
    short.start(&[0.3, 0.0, 1.0], 20.0, &mut [0.0]).unwrap();
    let mut long = law("dre");
    long.start(&[0.3, 0.0, 1.0], 185.0, &mut [0.0]).unwrap();
    for k in 0..=200 {
        let t = 0.1 * k as f64;
        let d = (short.p_hat(t) - long.p_hat(t)).norm();
        assert!(d < 1e-10, "t = {t}: {d}");
    }
}

#[test]
fn derived_f_hat_is_closer_to_f_t_than_zero_and_than_the_printed_one() {
    // Fig. 4.1e: ‖F_t − F̂_t‖ with the derived F̂ is smaller than ‖F_t‖ (u2′); the printed
    // F̂ is not.
    let mut energy = std::collections::BTreeMap::new();
    for v in ["are", "dre", "dre_printed"] {
        let mut l = law(v);
        let run = simulate_law(&mut l, &[0.0, 0.0, 1.0], 1e-3, 20.0).unwrap();
        let mut e = 0.0;
        for k in 0..run.t.len() {
            let nz = run.x[k][1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            let g = l.g(run.t[k], run.internal[k][0], nz);
            let d = l.f_t(run.t[k], run.x[k][0], g) - l.phi(run.t[k]);
            e += d * d * 1e-3;
        }
        energy.insert(v, e);
    }
    assert!(energy["dre"] < 0.5 * energy["are"], "{energy:?}");
    assert!(energy["dre_printed"] > energy["dre"], "{energy:?}");
}

#[test]
fn inverse_optimal_cost_equals_the_value_functions() {
    // Theorem 4: J1 = V1′(t0) and J2 = V2(t0) along the closed loop (minus what is left at T).
    for (v, _) in U2_VARIANTS {
        let mut l = law(v);
        let run = simulate_law(&mut l, &[0.3, -0.2, 1.0], 1e-3, 30.0).unwrap();
        let a = analyse(&l, &run);
        assert!(a.k > 1.0);
        assert!(a.optimality_gap() < 1e-4, "{v}: J = {}, V = {:?} {:?}", a.cost(), a.v1, a.v2);
        assert!(a.j1.windows(2).all(|w| w[0] >= w[1] - 1e-12), "{v}: J1 decreasing");
    }
}

#[test]
fn zero_z_branch_reduces_to_negative_feedback() {
    let mut l = law("dre");
    let run = simulate_law(&mut l, &[2.0, 0.0, 0.0], 1e-3, 5.0).unwrap();
    let last = run.x.last().unwrap();
    assert!((last[0] - 2.0 * (-5.0f64).exp()).abs() < 1e-9);
    assert!(last[1] == 0.0 && last[2] == 0.0);
    assert!(run.u2.iter().all(|&u| u == 0.0));
}

#[test]
fn every_memory_and_variant_stabilises_orders_three_to_five() {
    for n in 3..=5 {
        for (mem, memory) in MEMORIES {
            for (v, u2) in U2_VARIANTS {
                let mut l = SmoothLaw::new(SmoothParams { u2, memory, ..Default::default() }).unwrap();
                let mut x0 = vec![0.0; n];
                x0[n - 1] = 1.0;
                x0[1] = -0.5;
                let run = simulate_law(&mut l, &x0, 5e-3, 40.0).unwrap();
                let end = norm_at(&run, 40.0);
                assert!(end < 1e-6, "n = {n}, {mem}, {v}: ‖x(40)‖ = {end:e}");
            }
        }
    }
}

/// The law as written ([`SmoothLaw::control_plain`]) and the law with carried values
/// ([`ChainedLaw::control`]) give the same run to 1e-12 of the largest input (rounding), for
/// each u2 variant and memory, at orders 3 and 5.
#[test]
fn the_carried_law_runs_as_the_plain_law() {
    struct Plain(SmoothLaw);
    impl ChainedLaw for Plain {
        fn id(&self) -> &'static str {
            self.0.id()
        }
        fn label(&self) -> String {
            self.0.label()
        }
        fn coords(&self) -> Coords {
            self.0.coords()
        }
        fn pure_feedback(&self) -> bool {
            true
        }
        fn internal_states(&self) -> usize {
            self.0.internal_states()
        }
        fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
            self.0.start(x0, horizon, internal0)
        }
        fn control(&self, t: f64, _: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
            dinternal[0] = x[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            self.0.control_plain(t, x, internal)
        }
        fn after_step(&mut self, t: f64, x: &[f64], internal: &[f64]) {
            self.0.after_step(t, x, internal)
        }
    }
    for x0 in [vec![0.3, -0.2, 1.0], vec![0.5, 0.1, -0.4, 0.2, 1.0]] {
        for (_, u2) in U2_VARIANTS {
            for (_, memory) in MEMORIES {
                let params = SmoothParams { u2, memory, ..SmoothParams::default() };
                let fast = simulate_law(&mut SmoothLaw::new(params.clone()).unwrap(), &x0, 1e-3, 12.0).unwrap();
                let plain = simulate_law(&mut Plain(SmoothLaw::new(params).unwrap()), &x0, 1e-3, 12.0).unwrap();
                let worst = fast
                    .x
                    .iter()
                    .zip(plain.x.iter())
                    .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).abs()))
                    .chain(fast.u2.iter().zip(&plain.u2).map(|(p, q)| (p - q).abs()))
                    .fold(0.0, f64::max);
                let peak = fast.u2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    worst <= 1e-12 * (1.0 + peak),
                    "n = {}, {u2:?}, {memory:?}: {worst:e} (peak |u2| {peak})",
                    x0.len()
                );
            }
        }
    }
}

#[test]
fn bad_parameters_are_errors() {
    assert!(SmoothLaw::new(SmoothParams { beta: 1.0, ..Default::default() }).is_err());
    let mut l = SmoothLaw::new(SmoothParams { q2: vec![1.0, 2.0, 3.0], ..Default::default() }).unwrap();
    let e = l.start(&[0.0, 0.0, 1.0], 10.0, &mut [0.0]).unwrap_err().to_string();
    assert!(e.contains("controller.q2"), "{e}");
    let mut l = law("are");
    assert!(l.start(&[0.0, 1.0], 10.0, &mut [0.0]).is_err());
}
