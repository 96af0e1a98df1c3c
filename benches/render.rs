//! Renderer speed at scale (issue 5): 10,000 aircraft with trails over the UAV map, rendered
//! headless at 1280×720 and read back (what a recorded frame costs before PNG encoding).
//! Prints `FIGURE render 10000 aircraft with trails 1280x720: N fps median (target >= 30)`.
//!
//! Then two figures that `tests/render_snapshot.rs` measured in an ignored test: a car, a
//! unicycle, a hopper and three trails of 10,000 points of 2 px (one dashed), and 10,000 aircraft
//! without trails, each rendered and read back at 1280×720.

mod common;
use common::median;

use std::time::Instant;

use glam::DVec3;
use nhsim::render::{Camera, Gpu, Renderer, Target, COLOR_FORMAT};
use nhsim::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Surface};

/// 10,000 aircraft on a 100 × 75 map, each with a 24-point trail behind it.
fn scene(n: usize, t: f64) -> DrawList {
    let mut list = DrawList::default();
    list.surfaces.push(Surface::Ground { center: [50.0, 37.5], half_extent: 55.0, spacing: 5.0 });
    let cols = (n as f64).sqrt().ceil() as usize;
    for i in 0..n {
        let (cx, cy) = ((i % cols) as f64 + 0.5, (i / cols) as f64 + 0.5);
        let (cx, cy) = (cx * 100.0 / cols as f64, cy * 75.0 / cols as f64);
        let (r, w) = (0.35, 0.4 + 0.1 * (i % 7) as f64);
        let at = |s: f64| DVec3::new(cx + r * (w * s).cos(), cy + r * (w * s).sin(), 1.0);
        let th = w * t + std::f64::consts::FRAC_PI_2;
        list.glyphs.push(Glyph {
            kind: GlyphKind::Aircraft { span: 0.25 },
            p_in_world: at(t),
            world_from_body: yaw(th),
            color: palette::vehicle(i),
        });
        list.lines.push(Polyline {
            points: (0..24).map(|k| at(t - 0.25 * k as f64)).collect(),
            color: palette::vehicle(i),
            // 1 px: drawn as native hairlines (at this density wider trails would merge anyway).
            width: 1.0,
            dashed: false,
        });
    }
    list
}

/// `list` with only the parts named kept: the ground (surfaces), the trails, the aircraft.
fn part_of(list: &DrawList, ground: bool, trails: bool, aircraft: bool) -> DrawList {
    let mut l = list.clone();
    if !ground {
        l.surfaces.clear();
    }
    if !trails {
        l.lines.clear();
    }
    if !aircraft {
        l.glyphs.clear();
    }
    l
}

fn main() {
    let gpu = match Gpu::headless() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("render bench skipped: {e}");
            return;
        }
    };
    let (w, h) = (1280, 720);
    let target = Target::new(&gpu.device, w, h);
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let camera = Camera {
        target: DVec3::new(50.0, 37.5, 0.0),
        distance: 120.0,
        yaw: -std::f64::consts::FRAC_PI_2,
        pitch: 1.1,
        fov_y: 0.8,
    };
    let n = 10_000;
    let mut times = Vec::new();
    for f in 0..40 {
        let list = scene(n, f as f64 * 0.1);
        let start = Instant::now();
        renderer.render(&gpu.device, &gpu.queue, &target, &list, &camera);
        let px = target.read_rgba(&gpu.device, &gpu.queue).expect("reads back");
        if f == 0 {
            if let Ok(path) = std::env::var("NHSIM_RENDER_BENCH_PNG") {
                let _ = image::save_buffer(&path, &px, w, h, image::ExtendedColorType::Rgba8);
            }
        }
        std::hint::black_box(px);
        if f >= 5 {
            times.push(start.elapsed().as_secs_f64());
        }
    }
    // Where the time goes: the CPU side alone (expansion, upload) versus the whole frame.
    let list = scene(n, 0.0);
    let mut cpu = Vec::new();
    for _ in 0..10 {
        let start = Instant::now();
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        renderer.encode(&gpu.device, &gpu.queue, &mut enc, &target, &list, &camera);
        cpu.push(start.elapsed().as_secs_f64());
        drop(enc);
    }
    println!("  breakdown: encode (CPU expansion + uploads) {:.2} ms median", median(cpu) * 1e3);
    for (what, keep_lines, keep_glyphs) in [("without trails", false, true), ("without aircraft", true, false)] {
        let l = part_of(&list, true, keep_lines, keep_glyphs);
        let mut v = Vec::new();
        for _ in 0..10 {
            let start = Instant::now();
            let mut enc = gpu.device.create_command_encoder(&Default::default());
            renderer.encode(&gpu.device, &gpu.queue, &mut enc, &target, &l, &camera);
            v.push(start.elapsed().as_secs_f64());
        }
        println!("  breakdown: encode {what} {:.2} ms median", median(v) * 1e3);
    }
    // The same frames without the readback: render and wait until the GPU has finished (what a
    // window shows; a recording adds the readback above).
    let mut gpu_only = Vec::new();
    for f in 0..30 {
        let list = scene(n, f as f64 * 0.1);
        let start = Instant::now();
        renderer.render(&gpu.device, &gpu.queue, &target, &list, &camera);
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
        if f >= 5 {
            gpu_only.push(start.elapsed().as_secs_f64());
        }
    }
    println!("  breakdown: render and wait for the GPU, no readback: {:.1} fps median", 1.0 / median(gpu_only));
    // What the rasteriser spends on each layer: the same wait with parts of the list left out.
    for (what, keep_ground, keep_lines, keep_glyphs) in [
        ("nothing (clear only)", false, false, false),
        ("ground only", true, false, false),
        ("ground and aircraft", true, false, true),
        ("ground and trails", true, true, false),
    ] {
        let l = part_of(&list, keep_ground, keep_lines, keep_glyphs);
        let mut v = Vec::new();
        for f in 0..15 {
            let start = Instant::now();
            renderer.render(&gpu.device, &gpu.queue, &target, &l, &camera);
            let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
            if f >= 3 {
                v.push(start.elapsed().as_secs_f64());
            }
        }
        println!("  breakdown: render and wait, {what}: {:.2} ms median", median(v) * 1e3);
    }
    let mut rb = Vec::new();
    for _ in 0..15 {
        let start = Instant::now();
        std::hint::black_box(target.read_rgba(&gpu.device, &gpu.queue).expect("reads back"));
        rb.push(start.elapsed().as_secs_f64());
    }
    println!("  breakdown: readback alone: {:.2} ms median", median(rb) * 1e3);
    let med = median(times);
    println!(
        "FIGURE render {n} aircraft with trails {w}x{h}: {:.1} fps median (target >= 30) ({} line segments)",
        1.0 / med,
        renderer.line_segments()
    );
    // A fresh renderer, as the test that measured these had.
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    glyphs_and_long_trails(&gpu, &target, &mut renderer);
    many_aircraft(&gpu, &target, &mut renderer);
}

/// The glyph scene of `tests/render_snapshot.rs` (ground, a car with steered wheels, a
/// unicycle, a hopper, a marker, a dashed plan, a trail, a label) with three trails of 10,000
/// points of 2 px, the third dashed.
fn glyphs_with_long_trails() -> DrawList {
    let mut list = DrawList::default();
    list.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 12.0, spacing: 1.0 });
    let glyph = |kind, p: [f64; 3], heading: f64, color| Glyph {
        kind,
        p_in_world: DVec3::from_array(p),
        world_from_body: yaw(heading),
        color,
    };
    list.glyphs.extend([
        glyph(GlyphKind::Car { wheelbase: 2.0, steer: 0.45 }, [-1.0, -1.5, 0.0], 0.3, palette::BLUE),
        glyph(GlyphKind::Unicycle { radius: 0.4 }, [2.5, 1.5, 0.0], 1.2, palette::ORANGE),
        glyph(
            GlyphKind::Hopper { hip_angle: 0.3, leg_angle: 1.2, upper: 0.8, lower: 0.6 },
            [-2.5, 2.5, 1.8],
            -0.4,
            palette::GREEN,
        ),
        glyph(GlyphKind::Marker { radius: 0.25 }, [4.0, -2.0, 0.25], 0.0, palette::RED),
    ]);
    let plan = (0..=40).map(|i| {
        let t = f64::from(i) / 40.0;
        DVec3::new(-1.0 + 5.0 * t, -1.5 - 1.5 * (std::f64::consts::PI * t).sin() * 0.6 - 0.5 * t, 0.0)
    });
    list.lines.push(Polyline { points: plan.collect(), color: palette::RED, width: 2.0, dashed: true });
    let trail = (0..=60).map(|i| {
        let t = f64::from(i) / 60.0;
        DVec3::new(2.5 - 3.0 * (1.0 - t), 1.5 - 2.0 * (1.0 - t) * (1.0 - t), 0.0)
    });
    list.lines.push(Polyline { points: trail.collect(), color: palette::ORANGE, width: 3.0, dashed: false });
    list.labels.push(Label {
        p_in_world: DVec3::new(-0.2, -1.2, 1.6),
        text: "car phi=0.45".into(),
        color: palette::BLACK,
    });
    for k in 0..3 {
        let points = (0..10_000)
            .map(|i| {
                let t = f64::from(i) * 0.002;
                let r = 3.0 + f64::from(k);
                DVec3::new(r * t.cos() + 0.1 * t, r * t.sin(), 0.0)
            })
            .collect();
        list.lines.push(Polyline { points, color: palette::vehicle(k as usize), width: 2.0, dashed: k == 2 });
    }
    list
}

/// 300 frames of [`glyphs_with_long_trails`], the car's steering moving, each read back.
fn glyphs_and_long_trails(gpu: &Gpu, target: &Target, renderer: &mut Renderer) {
    let mut list = glyphs_with_long_trails();
    let camera = Camera { target: DVec3::new(0.5, 0.3, 0.4), distance: 11.0, yaw: -2.0, pitch: 0.62, fov_y: 0.8 };
    let frames = 300;
    let start = Instant::now();
    for i in 0..frames {
        if let Some(GlyphKind::Car { steer, .. }) = list.glyphs.first_mut().map(|g| &mut g.kind) {
            *steer = (f64::from(i) * 0.05).sin() * 0.5;
        }
        renderer.render(&gpu.device, &gpu.queue, target, &list, &camera);
        std::hint::black_box(target.read_rgba(&gpu.device, &gpu.queue).expect("reads back"));
    }
    println!(
        "FIGURE render car and 3 trails of 10000 points {}x{}, render + read_rgba: {:.1} fps over {frames} frames on {}",
        target.width,
        target.height,
        f64::from(frames) / start.elapsed().as_secs_f64(),
        gpu.adapter_summary()
    );
}

/// 60 frames of 10,000 aircraft on a 100 × 100 grid without trails, each read back.
fn many_aircraft(gpu: &Gpu, target: &Target, renderer: &mut Renderer) {
    let mut team = DrawList::default();
    team.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 60.0, spacing: 5.0 });
    for i in 0..10_000 {
        let (x, y) = (f64::from(i % 100) - 50.0, f64::from(i / 100) - 50.0);
        team.glyphs.push(Glyph {
            kind: GlyphKind::Aircraft { span: 0.8 },
            p_in_world: DVec3::new(x, y, 3.0),
            world_from_body: yaw(f64::from(i) * 0.1),
            color: palette::vehicle(i as usize),
        });
    }
    let camera = Camera { distance: 120.0, ..Camera::default() };
    let frames = 60;
    let start = Instant::now();
    for _ in 0..frames {
        renderer.render(&gpu.device, &gpu.queue, target, &team, &camera);
        std::hint::black_box(target.read_rgba(&gpu.device, &gpu.queue).expect("reads back"));
    }
    println!(
        "FIGURE render 10000 aircraft without trails {}x{}, render + read_rgba: {:.1} fps over {frames} frames",
        target.width,
        target.height,
        f64::from(frames) / start.elapsed().as_secs_f64()
    );
}
