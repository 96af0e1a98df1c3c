//! Chapter 1 on physics (issue 17, §6): one step of the physical car (target ≤ 20 µs), the
//! parking manoeuvre of one car on physics at the shipped 200 Hz (target ≤ 100 ms for 20 s of
//! it; the shipped plan lasts 32 s, so the figure per 20 s is printed too) and the whole
//! three-lane scene; one step of the hopper in flight (4 substeps of 25 Gauss–Seidel
//! iterations, no unbiased pass, see `sim::physics::hopper::HopperSolver`); after a slider
//! change, the time to the first simulated second of each physics scene (target: within one
//! 16 ms frame; the rest streams in, `Scenario::begin_streaming`) and what streaming the whole
//! run in frame-sized chunks costs against the one-shot run. Prints `FIGURE <name> <median>` lines.

mod common;
use common::{median_ms, median_s};

use nhsim::scene::SceneSource;
use nhsim::sim::physics::car::{CarBody, CarTargets, PhysicalCar};
use nhsim::sim::physics::driver::{ackermann, rear_spin};
use nhsim::sim::physics::ground::Ground;
use nhsim::sim::physics::hopper::{HopperBody, PhysicalHopper};

fn main() {
    let body = CarBody::default();
    let (l, dt) = (2.5, 0.005);
    let phi = 0.3;
    let targets = CarTargets {
        rear_spin: rear_spin(1.5, phi, l, body.track, body.wheel_radius),
        steer: ackermann(phi, l, body.track),
        steer_rate: [0.0; 2],
    };
    let mut car = PhysicalCar::new(&body, l, &Ground::default(), [0.0; 4], dt);
    for _ in 0..200 {
        car.step(&targets);
    }
    let step_us = median_s(7, 1000, || car.step(&targets)) * 1e6;
    println!("FIGURE car_physics_step_us {step_us:.2}");

    let source = SceneSource::shipped("ch1_car_physics_parking").expect("shipped scene");
    let mut one = source.load(&["lanes=[{label=\"dry\",mu=0.9}]".to_string()]).expect("scene loads");
    let one_ms = median_ms(5, || one.scenario.simulate().expect("simulates"));
    let horizon = one.scenario.duration();
    println!("FIGURE car_physics_parking_one_car_ms {one_ms:.1}");
    println!("FIGURE car_physics_parking_per_20s_ms {:.1}", one_ms * 20.0 / horizon);
    let mut all = source.load(&[]).expect("scene loads");
    let all_ms = median_ms(3, || all.scenario.simulate().expect("simulates"));
    println!("FIGURE car_physics_parking_three_lanes_ms {all_ms:.1}");

    for name in ["ch1_car_physics_parking", "ch1_car_physics_saturated", "ch1_unicycle_physics", "ch1_hopper_physics"] {
        let mut s = SceneSource::shipped(name).expect("shipped scene").load(&[]).expect("scene loads");
        let first_ms = median_ms(7, || {
            s.scenario.begin_streaming(1.0).expect("streams");
        });
        let whole_ms = median_ms(3, || s.scenario.simulate().expect("simulates"));
        let streamed_ms = median_ms(3, || {
            let mut p = s.scenario.begin_streaming(1.0).expect("streams");
            while !p.is_complete() {
                p = s.scenario.stream(0.5).expect("streams");
            }
        });
        println!("FIGURE first_simulated_second_ms {name} {first_ms:.2} (target <= 16, one frame)");
        println!("FIGURE streamed_whole_run_ms {name} {streamed_ms:.1} (one shot {whole_ms:.1})");
    }

    let mut hopper = PhysicalHopper::new(&HopperBody::default(), [0.3, 0.2, -1.2], 0.002).expect("valid hopper");
    let hop_us = median_s(7, 1000, || hopper.step([0.1, 0.0])) * 1e6;
    println!("FIGURE hopper_physics_step_us {hop_us:.2}");
}
