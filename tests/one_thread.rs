//! The web build runs on one thread (`sim::parallel::threads()` is 1 on wasm32): the scenes whose
//! simulation spreads over threads — the smooth scene's analysis beside the run, the comparison's
//! laws, the patrol's two groups, the search's tours — give the same run and results, bit for
//! bit, on one thread as on several.

use nhsim::scene::SceneSource;
use nhsim::sim::parallel::with_threads;

fn outputs(name: &str, threads: usize) -> (String, Vec<u8>) {
    with_threads(threads, || {
        let l = SceneSource::shipped(name).unwrap().load(&[]).unwrap();
        let mut csv = Vec::new();
        l.scenario.run().write_csv(&mut csv).unwrap();
        let results = serde_json::Value::Object(l.scenario.results().to_json_map());
        (format!("{results} {:?}", l.scenario.final_state()), csv)
    })
}

#[test]
fn threaded_scenes_give_the_same_bits_on_one_thread() {
    for name in ["ch4_smooth", "ch4_compare", "ch7_uav_patrol", "ch7_uav_search"] {
        let one = outputs(name, 1);
        let many = outputs(name, 4);
        assert!(one.0 == many.0, "{name}: the JSON differs between 1 and 4 threads");
        assert!(one.1 == many.1, "{name}: the CSV differs between 1 and 4 threads");
    }
}
