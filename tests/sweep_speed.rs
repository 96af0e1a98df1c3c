//! The sweep's speed tricks give the plain path's bits (issue 19, section 5): a run that reuses
//! the previous run's DRE table (`sim::math::reuse`) and a sweep whose runs keep to one thread
//! each write the rows that runs made anew, one by one, write.

use nhsim::scene::SceneSource;
use nhsim::sweep::row::Cell;
use nhsim::sweep::sink::{MemorySink, RowSink};
use nhsim::sweep::{prepare, Plan, Prepared, SweepSpec, Vary};

fn prepared(scene: &str, set: &[&str], vary: &[&str]) -> Prepared {
    let axes = vary.iter().map(|v| Vary::parse(v).expect("a valid --vary")).collect();
    let spec = SweepSpec {
        scene: SceneSource::shipped(scene).expect("a shipped scene"),
        set: set.iter().map(|s| s.to_string()).collect(),
        plan: Plan::new(axes, None, 1).expect("a valid plan"),
        shard: None,
    };
    prepare(spec).expect("the sweep prepares")
}

/// The rows of `p` made on `threads` threads through the sweep's own path.
fn executed(p: &Prepared, threads: usize) -> Vec<Vec<Cell>> {
    let mut mem = MemorySink::default();
    {
        let mut sinks: Vec<Box<dyn RowSink + '_>> = vec![Box::new(&mut mem)];
        let end = p.execute(0, threads, &mut sinks, &|| false, &mut |_| {}).expect("the sweep runs");
        assert_eq!(end, p.range.end);
    }
    mem.rows
}

/// Every cell is a number's shortest round-trip text, so equal texts are equal bits.
fn assert_rows_equal(a: &[Vec<Cell>], b: &[Vec<Cell>], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (r, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x, y, "{what}: run {r}");
        assert!(x.iter().any(|c| matches!(c, Cell::Number(_))), "{what}: run {r} has results");
    }
}

#[test]
fn reused_dre_tables_give_the_plain_rows_bit_for_bit() {
    // x1(0) enters the DRE (φ of the derived F̂) and α everything: consecutive runs share a
    // table, then must not (a key that missed either would give other rows).
    for u2 in ["dre", "dre_printed"] {
        let p = prepared(
            "ch4_smooth",
            &["sim.duration=4", "sim.dt=0.002", &format!("controller.u2=\"{u2}\"")],
            &["controller.alpha=[1.0, 1.3]", "initial_state.0=[0.0, 0.4]", "initial_state.2=0.5:1.5:3"],
        );
        let plain: Vec<Vec<Cell>> = p.range.clone().map(|r| p.make_row_plain(r)).collect();
        // On this thread, in order (each run after one with the same table, or another).
        let reused: Vec<Vec<Cell>> = p.range.clone().map(|r| p.make_row(r)).collect();
        assert_rows_equal(&plain, &reused, u2);
        // Backwards: every run follows one with another x1(0) or α at the block edges.
        let mut backwards: Vec<Vec<Cell>> = p.range.clone().rev().map(|r| p.make_row(r)).collect();
        backwards.reverse();
        assert_rows_equal(&plain, &backwards, u2);
        // The sweep's own path, one run per thread on two threads, and on one.
        assert_rows_equal(&plain, &executed(&p, 2), u2);
        assert_rows_equal(&plain, &executed(&p, 1), u2);
    }
}

#[test]
fn the_saturated_monte_carlo_rows_are_the_plain_rows() {
    let p = prepared(
        "ch5_saturated_case1",
        &["sim.duration=8"],
        &["initial_state.0=[11.0, 12.5]", "initial_state.1=4:6:3"],
    );
    let plain: Vec<Vec<Cell>> = p.range.clone().map(|r| p.make_row_plain(r)).collect();
    assert_rows_equal(&plain, &executed(&p, 2), "ch5_saturated_case1");
}
