//! The geometry the scenes draw (issue 21): the arrows of g1, g2 and [g1, g2] point where the
//! core's symbolic fields and brackets say, the prediction ε²[g1, g2] of (2.2.1) is drawn at its
//! value beside the measured displacement, and Brockett's missing direction is the bracket's.

use glam::DVec3;
use nhsim::scene::load_file;
use nhsim::sim::draw::{Arrow, DrawList};
use nhsim::sim::math::expr::eval_vec;
use nhsim::sim::math::lie::bracket;
use nhsim::sim::model::car::{Car, Drive};
use nhsim::sim::model::unicycle::Unicycle;
use nhsim::sim::model::ControlAffine;
use std::path::PathBuf;

fn scene(name: &str, set: &[&str]) -> nhsim::scene::LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"));
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&path, &set).unwrap_or_else(|e| panic!("{e}"))
}

/// The arrows whose tip carries `label`, nearest to `near` first.
fn labelled<'a>(list: &'a DrawList, label: &str, near: DVec3) -> Vec<&'a Arrow> {
    let mut found: Vec<&Arrow> = list
        .labels
        .iter()
        .filter(|l| l.text == label)
        .filter_map(|l| list.arrows.iter().find(|a| a.to() == l.p_in_world))
        .collect();
    found.sort_by(|a, b| (a.from() - near).length().total_cmp(&(b.from() - near).length()));
    found
}

fn planar_dir(a: &Arrow) -> DVec3 {
    let d = a.to() - a.from();
    DVec3::new(d.x, d.y, 0.0).normalize()
}

fn state(s: &nhsim::scene::LoadedScene, prefix: &str, names: &[&str], t: f64) -> Vec<f64> {
    names.iter().map(|n| s.scenario.run().value_at(&format!("{prefix}.{n}"), t).unwrap()).collect()
}

#[test]
fn lie_bracket_arrows_follow_the_core_fields() {
    let s = scene("ch2_lie_bracket", &["lie_bracket.unicycle_start=[0.0,0.0,0.5]"]);
    for t in [0.2, 0.77, 1.3, 2.9] {
        let mut list = DrawList::default();
        s.scenario.draw(t, &mut list);
        let q = state(&s, "unicycle", &["x", "y", "theta"], t);
        let at = DVec3::new(q[0], q[1], 0.0);
        let f = Unicycle.fields();
        let want = |v: Vec<f64>| DVec3::new(v[0], v[1], 0.0).normalize();
        // g1 is drawn with the sign of the active leg (−g1 on the third leg): the nearest of both.
        let mut both: Vec<(&Arrow, f64)> = labelled(&list, "g₁", at).into_iter().map(|a| (a, 1.0)).collect();
        both.extend(labelled(&list, "−g₁", at).into_iter().map(|a| (a, -1.0)));
        both.sort_by(|a, b| (a.0.from() - at).length().total_cmp(&(b.0.from() - at).length()));
        let (g1, sign) = both[0];
        assert!((planar_dir(g1) - want(eval_vec(&f[0], &q)) * sign).length() < 1e-9, "t = {t}");
        let b = labelled(&list, "[g₁, g₂]", at)[0];
        assert!((planar_dir(b) - want(eval_vec(&bracket(&f[0], &f[1]), &q))).length() < 1e-9, "t = {t}");
        assert!((b.from() - at).truncate().length() < 1e-9, "drawn at the unicycle");
    }
}

#[test]
fn the_car_turns_along_its_bracket_and_slides_along_the_second() {
    let s = scene("ch2_lie_bracket", &["lie_bracket.car_start=[0.0,3.0,0.3,0.2]"]);
    let t = 0.1;
    let mut list = DrawList::default();
    s.scenario.draw(t, &mut list);
    let q = state(&s, "car", &["x", "y", "theta", "phi"], t);
    let at = DVec3::new(q[0], q[1], 0.0);
    let car = Car { wheelbase: 1.0, drive: Drive::Rear };
    let f = car.fields();
    let b1 = bracket(&f[0], &f[1]);
    let b2 = eval_vec(&bracket(&f[0], &b1), &q);
    let second = labelled(&list, "[g₁, [g₁, g₂]]", at)[0];
    assert!((planar_dir(second) - DVec3::new(b2[0], b2[1], 0.0).normalize()).length() < 1e-9);
    // [g1, g2] = (0, 0, −1/(l cos²φ), 0): no planar part, a clockwise turn about the car.
    let turn = labelled(&list, "[g₁, g₂]", at)[0];
    assert!(turn.points.len() > 3, "a curved arrow");
    let (a, z) = (turn.points[0] - at, turn.to() - at);
    assert!(a.truncate().perp_dot(z.truncate()) < 0.0, "clockwise for θ' < 0");
    assert!(eval_vec(&b1, &q)[2] < 0.0);
}

#[test]
fn one_cycle_prediction_and_measurement_are_drawn_at_their_values() {
    let s = scene("ch2_lie_bracket", &[]);
    let r = s.scenario.results().lie_bracket().expect("lie bracket results").clone();
    let mut list = DrawList::default();
    s.scenario.draw(0.5, &mut list);
    let origin = DVec3::ZERO;
    let pred = labelled(&list, nhsim::sim::scenario::lie_arrows::PREDICTION_LABEL, origin)[0];
    let want = &r.bracket_prediction["unicycle"];
    let d = pred.to() - pred.from();
    assert!((d.x - want[0]).abs() < 1e-9 && (d.y - want[1]).abs() < 1e-9, "{d} vs {want:?}");
    assert!(pred.dashed);
    let meas = labelled(&list, nhsim::sim::scenario::lie_arrows::MEASURED_LABEL, origin)[0];
    let net = &r.net_displacement["unicycle"];
    let d = meas.to() - meas.from();
    assert!((d.x - net[0]).abs() < 1e-6 && (d.y - net[1]).abs() < 1e-6, "{d} vs {net:?}");
}

#[test]
fn brockett_missing_direction_is_the_bracket_at_the_origin() {
    let s = scene("ch4_brockett", &[]);
    let mut list = DrawList::default();
    s.scenario.draw(0.0, &mut list);
    let missing = labelled(&list, "±[g₁, g₂](0): no u(x) gives it", DVec3::ZERO)[0];
    let d = (missing.to() - missing.from()).normalize();
    // (4.1.1): g1 = (1, x3, 0), g2 = (0, 0, 1): [g1, g2] = (0, −1, 0), off the plane of g1, g2.
    assert!(d.x.abs() < 1e-12 && d.z.abs() < 1e-12 && d.y.abs() > 0.999, "{d}");
}
