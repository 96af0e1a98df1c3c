//! Renders hand-made draw lists headless and checks them against stored snapshots.
//!
//! Needs an adapter (Mesa's software Vulkan is enough); without one these tests fail and say
//! which package to install. Accept a new reference with `UPDATE_SNAPSHOTS=1`.
#![cfg(feature = "render")]

use glam::{DQuat, DVec3};
use nhsim::render::{snapshot, Camera, Gpu, RenderError, Renderer, Target, COLOR_FORMAT};
use nhsim::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Surface, WorldFrame};

/// The GPU, or a test failure of one line naming the package to install.
fn gpu() -> Gpu {
    Gpu::headless_for_tests()
}

/// The scene of `render_glyphs`: ground, car with steered wheels, unicycle, hopper, a dashed
/// plan, a trail and a label.
pub fn scene() -> DrawList {
    let mut list = DrawList { frame: WorldFrame::ZUp, ..DrawList::default() };
    list.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 12.0, spacing: 1.0 });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Car { wheelbase: 2.0, steer: 0.45 },
        p_in_world: DVec3::new(-1.0, -1.5, 0.0),
        world_from_body: yaw(0.3),
        color: palette::BLUE,
    });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Unicycle { radius: 0.4 },
        p_in_world: DVec3::new(2.5, 1.5, 0.0),
        world_from_body: yaw(1.2),
        color: palette::ORANGE,
    });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Hopper { hip_angle: 0.3, leg_angle: 1.2, upper: 0.8, lower: 0.6 },
        p_in_world: DVec3::new(-2.5, 2.5, 1.8),
        world_from_body: yaw(-0.4),
        color: palette::GREEN,
    });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Marker { radius: 0.25 },
        p_in_world: DVec3::new(4.0, -2.0, 0.25),
        world_from_body: DQuat::IDENTITY,
        color: palette::RED,
    });
    // Planned path (dashed) from the car towards the goal marker.
    let plan: Vec<DVec3> = (0..=40)
        .map(|i| {
            let t = f64::from(i) / 40.0;
            DVec3::new(-1.0 + 5.0 * t, -1.5 - 1.5 * (std::f64::consts::PI * t).sin() * 0.6 - 0.5 * t, 0.0)
        })
        .collect();
    list.lines.push(Polyline { points: plan, color: palette::RED, width: 2.0, dashed: true });
    // Trail behind the unicycle.
    let trail: Vec<DVec3> = (0..=60)
        .map(|i| {
            let t = f64::from(i) / 60.0;
            DVec3::new(2.5 - 3.0 * (1.0 - t), 1.5 - 2.0 * (1.0 - t) * (1.0 - t), 0.0)
        })
        .collect();
    list.lines.push(Polyline { points: trail, color: palette::ORANGE, width: 3.0, dashed: false });
    list.labels.push(Label {
        p_in_world: DVec3::new(-0.2, -1.2, 1.6),
        text: "car phi=0.45".into(),
        color: palette::BLACK,
    });
    list.focus = Some(DVec3::new(0.0, 0.0, 0.0));
    list
}

/// A camera that frames the scene.
pub fn camera() -> Camera {
    Camera { target: DVec3::new(0.5, 0.3, 0.4), distance: 11.0, yaw: -2.0, pitch: 0.62, fov_y: 0.8 }
}

fn render(gpu: &Gpu, list: &DrawList, camera: &Camera, w: u32, h: u32) -> Vec<u8> {
    let target = Target::new(&gpu.device, w, h);
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    renderer.render(&gpu.device, &gpu.queue, &target, list, camera);
    match target.read_rgba(&gpu.device, &gpu.queue) {
        Ok(px) => px,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn render_glyphs_matches_the_snapshot() {
    let gpu = gpu();
    let px = render(&gpu, &scene(), &camera(), 320, 240);
    // The large check image, for a person to look at (not compared).
    let big = render(&gpu, &scene(), &camera(), 640, 480);
    let path = std::env::temp_dir().join("render_check.png");
    image::save_buffer(&path, &big, 640, 480, image::ExtendedColorType::Rgba8).unwrap();
    if let Err(e) = snapshot::check("render_glyphs", &px, 320, 240) {
        panic!("{e} (adapter: {})", gpu.adapter_summary());
    }
}

/// Labels in the label font: Greek, mathematical symbols and subscripts in black on the light
/// ground, white over a dark sphere, and two lines in a colour; seen from above.
pub fn label_scene() -> DrawList {
    let mut list = DrawList { frame: WorldFrame::ZUp, ..DrawList::default() };
    list.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 12.0, spacing: 1.0 });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Marker { radius: 1.7 },
        p_in_world: DVec3::new(2.6, -1.3, 0.0),
        world_from_body: DQuat::IDENTITY,
        color: [0.1, 0.15, 0.35, 1.0],
    });
    let label =
        |x: f64, y: f64, text: &str, color| Label { p_in_world: DVec3::new(x, y, 0.0), text: text.into(), color };
    list.labels.extend([
        label(-0.5, 1.9, "ε = 0.5, θ ≤ π/2, x₁, ‖x‖", palette::BLACK),
        label(2.6, -1.95, "φ, ψ → ∞", palette::WHITE),
        label(-2.2, -1.0, "AUV 2\nΔt = 10⁻² s", palette::RED),
    ]);
    list
}

#[test]
fn render_label_matches_the_snapshot() {
    let gpu = gpu();
    let cam = Camera {
        target: DVec3::new(0.3, 0.1, 0.0),
        distance: 8.0,
        yaw: -std::f64::consts::FRAC_PI_2,
        pitch: 1.45,
        fov_y: 0.8,
    };
    let px = render(&gpu, &label_scene(), &cam, 240, 120);
    // Label ink: near-black pixels on the light ground, near-white ones on the dark sphere.
    let dark = px.chunks_exact(4).filter(|p| p[..3].iter().all(|&c| c < 60)).count();
    let light = px.chunks_exact(4).filter(|p| p[..3].iter().all(|&c| c > 230)).count();
    assert!(dark > 80 && light > 40, "{dark} dark, {light} light pixels");
    let path = std::env::temp_dir().join("render_label_check.png");
    image::save_buffer(&path, &render(&gpu, &label_scene(), &cam, 480, 240), 480, 240, image::ExtendedColorType::Rgba8)
        .unwrap();
    if let Err(e) = snapshot::check("render_label", &px, 240, 120) {
        panic!("{e} (adapter: {})", gpu.adapter_summary());
    }
}

#[test]
fn read_rgba_returns_tightly_packed_rows() {
    let gpu = gpu();
    // 100 px rows are 400 bytes, padded to 512 on the GPU.
    let px = render(&gpu, &scene(), &camera(), 100, 30);
    assert_eq!(px.len(), 100 * 30 * 4);
    // Every pixel is opaque, and the frame is not blank.
    assert!(px.chunks_exact(4).all(|p| p[3] == 255));
    assert!(px.chunks_exact(4).any(|p| p[..3] != px[..3]));
}

#[test]
fn non_finite_items_render_without_panic() {
    let gpu = gpu();
    let mut list = scene();
    let nan = f64::NAN;
    list.glyphs.push(Glyph {
        kind: GlyphKind::Car { wheelbase: 2.0, steer: nan },
        p_in_world: DVec3::new(nan, 0.0, 0.0),
        world_from_body: DQuat::from_xyzw(nan, 0.0, 0.0, 1.0),
        color: palette::BLUE,
    });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Aircraft { span: f64::INFINITY },
        p_in_world: DVec3::ZERO,
        world_from_body: DQuat::IDENTITY,
        color: palette::PURPLE,
    });
    list.lines.push(Polyline {
        points: vec![DVec3::ZERO, DVec3::new(nan, 1.0, 0.0), DVec3::X, DVec3::new(1.0, 1.0, f64::INFINITY), DVec3::Y],
        color: palette::GREY,
        width: f32::NAN,
        dashed: true,
    });
    list.labels.push(Label { p_in_world: DVec3::splat(nan), text: "lost".into(), color: palette::BLACK });
    list.surfaces.push(Surface::HeightField {
        origin: [0.0, 0.0],
        step: [1.0, 1.0],
        nx: 2,
        ny: 2,
        heights: vec![0.0, nan, 1.0, 0.5],
        color: palette::GREY,
    });
    let px = render(&gpu, &list, &camera(), 64, 48);
    assert_eq!(px.len(), 64 * 48 * 4);
    // A broken camera draws the background only.
    let bad = Camera { distance: nan, ..camera() };
    let px = render(&gpu, &list, &bad, 64, 48);
    assert_eq!(px.len(), 64 * 48 * 4);
}

#[test]
fn z_down_and_terrain_render() {
    let gpu = gpu();
    let (nx, ny) = (24, 24);
    let heights: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let (i, j) = ((k % nx) as f64, (k / nx) as f64);
            8.0 - 1.5 * ((i * 0.4).sin() + (j * 0.3).cos())
        })
        .collect();
    let list = DrawList {
        frame: WorldFrame::ZDown,
        surfaces: vec![Surface::HeightField {
            origin: [-12.0, -12.0],
            step: [1.0, 1.0],
            nx,
            ny,
            heights,
            color: [0.76, 0.7, 0.55, 1.0],
        }],
        glyphs: vec![Glyph {
            kind: GlyphKind::Auv { length: 3.0 },
            p_in_world: DVec3::new(0.0, 0.0, 4.0),
            world_from_body: DQuat::IDENTITY,
            color: palette::ORANGE,
        }],
        ..DrawList::default()
    };
    let cam = Camera { target: DVec3::new(0.0, 0.0, -5.0), distance: 25.0, ..Camera::default() };
    let px = render(&gpu, &list, &cam, 64, 48);
    // The centre is not the background: terrain or vehicle was drawn.
    let c = ((24 * 64 + 32) * 4) as usize;
    let top = 4 * 32;
    assert_ne!(&px[c..c + 3], &px[top..top + 3]);
}

#[test]
fn camera_projects_its_target_to_the_centre() {
    let cam = camera();
    let p = cam.project(cam.target, 320.0, 240.0).unwrap();
    assert!((p[0] - 160.0).abs() < 1e-6 && (p[1] - 120.0).abs() < 1e-6, "{p:?}");
}

/// Without an adapter a GPU test fails and prints one line, which names the package to install:
/// a GPU test of this binary runs as a child process with Vulkan's drivers hidden.
#[test]
fn without_an_adapter_a_gpu_test_fails_with_one_line() {
    let test = "read_rgba_returns_tightly_packed_rows";
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe)
        .args(["--exact", test, "--test-threads=1"])
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/nhsim-no-driver.json")
        .env("VK_DRIVER_FILES", "/nonexistent/nhsim-no-driver.json")
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!out.status.success(), "the test passed without an adapter:\n{stdout}");
    // What the harness shows for the failed test: the lines after its header, to a blank line.
    let header = format!("---- {test} stdout ----");
    let shown: Vec<&str> =
        stdout.lines().skip_while(|l| *l != header).skip(1).take_while(|l| !l.trim().is_empty()).collect();
    assert_eq!(shown.len(), 1, "{stdout}");
    assert!(shown[0].contains("mesa-vulkan-drivers"), "{}", shown[0]);
    assert!(!stdout.contains("panicked") && !stderr.contains("panicked"), "{stdout}\n{stderr}");
    assert!(!stdout.contains("stack backtrace") && !stderr.contains("stack backtrace"), "{stdout}\n{stderr}");
}

#[test]
fn no_adapter_error_names_the_package() {
    let e = RenderError::NoAdapter { detail: "no backends".into() };
    assert!(e.to_string().contains("mesa-vulkan-drivers"), "{e}");
}

/// An elliptic-paraboloid hill of (6.1.3) (z down): apex depth `zp` at (xp, yp), seabed at
/// `depth`, s = z − zp − ((x − xp)/m)² − ((y − yp)/n)² = 0 on its surface; tessellated on
/// rings of its seabed ellipse.
fn hill_mesh(xp: f64, yp: f64, zp: f64, m: f64, n: f64, depth: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let (rings, seg) = (12u32, 32u32);
    let r_max = (depth - zp).sqrt();
    let mut pos = vec![[xp, yp, zp]];
    for i in 1..=rings {
        let r = r_max * f64::from(i) / f64::from(rings);
        for k in 0..seg {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(seg);
            pos.push([xp + m * r * a.cos(), yp + n * r * a.sin(), zp + r * r]);
        }
    }
    let mut idx = Vec::new();
    for k in 0..seg {
        idx.push([0, 1 + k, 1 + (k + 1) % seg]);
    }
    for i in 1..rings {
        let (a0, b0) = (1 + (i - 1) * seg, 1 + i * seg);
        for k in 0..seg {
            let k1 = (k + 1) % seg;
            idx.push([a0 + k, b0 + k, b0 + k1]);
            idx.push([a0 + k, b0 + k1, a0 + k1]);
        }
    }
    (pos, idx)
}

/// A rectangle at depth `z` as two triangles.
fn plane(x: [f64; 2], y: [f64; 2], z: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    (vec![[x[0], y[0], z], [x[1], y[0], z], [x[1], y[1], z], [x[0], y[1], z]], vec![[0, 1, 2], [0, 2, 3]])
}

/// The underwater scene: z down, seabed at 100, one hill, an AUV pitched nose down and turned
/// towards +y (east), its translucent sensing sphere, the translucent sea surface, a plan.
pub fn underwater_scene() -> DrawList {
    use nhsim::sim::draw::Environment;
    let mut list = DrawList {
        frame: WorldFrame::ZDown,
        environment: Environment::Underwater { depth: 100.0 },
        ..DrawList::default()
    };
    let (p, i) = plane([0.0, 100.0], [0.0, 100.0], 100.0);
    list.surfaces.push(Surface::Mesh { positions: p, indices: i, color: [0.55, 0.5, 0.38, 1.0] });
    let (p, i) = hill_mesh(50.0, 50.0, 40.0, 4.0, 2.0, 100.0);
    list.surfaces.push(Surface::Mesh { positions: p, indices: i, color: [0.62, 0.55, 0.4, 1.0] });
    let (p, i) = plane([0.0, 100.0], [0.0, 100.0], 0.0);
    list.surfaces.push(Surface::Mesh { positions: p, indices: i, color: [0.5, 0.75, 0.9, 0.25] });
    // Body z down (NED): yaw ψ about z, then pitch θ about y, as (6.1.1)'s Euler angles.
    let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.6, -0.25, 0.0);
    list.glyphs.push(Glyph {
        kind: GlyphKind::Auv { length: 8.0 },
        p_in_world: DVec3::new(25.0, 20.0, 30.0),
        world_from_body: q,
        color: [0.95, 0.75, 0.1, 1.0],
    });
    list.glyphs.push(Glyph {
        kind: GlyphKind::Marker { radius: 20.0 },
        p_in_world: DVec3::new(25.0, 20.0, 30.0),
        world_from_body: DQuat::IDENTITY,
        color: [0.6, 0.9, 1.0, 0.18],
    });
    let plan: Vec<DVec3> = (0..=50)
        .map(|k| {
            let t = f64::from(k) / 50.0;
            DVec3::new(25.0 + 60.0 * t, 20.0 + 70.0 * t * t, 30.0 + 40.0 * t)
        })
        .collect();
    list.lines.push(Polyline { points: plan, color: palette::RED, width: 2.0, dashed: true });
    list
}

/// A camera over the underwater scene, looking north-east and down.
pub fn underwater_camera() -> Camera {
    Camera { target: DVec3::new(50.0, -50.0, -60.0), distance: 190.0, yaw: -2.3, pitch: 0.45, fov_y: 0.8 }
}

#[test]
fn render_underwater_matches_the_snapshot() {
    let gpu = gpu();
    let (list, cam) = (underwater_scene(), underwater_camera());
    let px = render(&gpu, &list, &cam, 320, 240);
    let big = render(&gpu, &list, &cam, 800, 600);
    let path = std::env::temp_dir().join("render_underwater_check.png");
    image::save_buffer(&path, &big, 800, 600, image::ExtendedColorType::Rgba8).unwrap();
    // Water, not the light sky of the air scenes: the frame is bluish everywhere.
    let (mut blue, mut total) = (0usize, 0usize);
    for p in px.chunks_exact(4) {
        total += 1;
        if p[2] > p[0] {
            blue += 1;
        }
    }
    assert!(blue * 2 > total, "{blue} of {total} pixels bluish");
    if let Err(e) = snapshot::check("render_underwater", &px, 320, 240) {
        panic!("{e} (adapter: {})", gpu.adapter_summary());
    }
}

#[test]
fn translucent_sphere_and_sea_surface_blend() {
    let gpu = gpu();
    let cam = underwater_camera();
    let with = render(&gpu, &underwater_scene(), &cam, 160, 120);
    let mut bare = underwater_scene();
    bare.glyphs.retain(|g| !matches!(g.kind, GlyphKind::Marker { .. }));
    let without = render(&gpu, &bare, &cam, 160, 120);
    // The sphere changes the pixels it covers, but not to its own colour: they are blended.
    let (changed, _) = snapshot::count_differences(&with, &without);
    assert!(changed > 100, "the sensing sphere changed only {changed} pixels");
    let sphere = [0.6f32, 0.9, 1.0].map(|c| (c * 255.0) as i32);
    let opaque = with.chunks_exact(4).filter(|p| (0..3).all(|k| (i32::from(p[k]) - sphere[k]).abs() < 6)).count();
    assert!(opaque < changed / 10, "{opaque} pixels show the sphere opaque");
}

#[test]
fn batched_darts_draw_what_instanced_darts_draw() {
    use nhsim::sim::draw::Environment;
    let gpu = gpu();
    let mut list = DrawList { environment: Environment::Air, ..DrawList::default() };
    list.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 12.0, spacing: 1.0 });
    for i in 0..400 {
        let (x, y) = (f64::from(i % 20) - 9.5, f64::from(i / 20) - 9.5);
        list.glyphs.push(Glyph {
            kind: GlyphKind::Aircraft { span: 0.6 },
            p_in_world: DVec3::new(x, y, 0.5),
            world_from_body: yaw(0.3 * f64::from(i)),
            color: palette::vehicle(i as usize),
        });
    }
    // At 60 the aircraft are about 2.8 px wide (one-triangle darts), at 30 about 5.7 px (darts).
    for (distance, least) in [(60.0, 500), (30.0, 2000)] {
        let cam = Camera { target: DVec3::ZERO, distance, yaw: -1.2, pitch: 1.0, fov_y: 0.8 };
        let (w, h) = (320, 240);
        let target = Target::new(&gpu.device, w, h);
        let mut px = Vec::new();
        for batch_min in [usize::MAX, 1] {
            let mut r = Renderer::new(&gpu.device, COLOR_FORMAT);
            r.dart_batch_min = batch_min;
            r.render(&gpu.device, &gpu.queue, &target, &list, &cam);
            px.push(target.read_rgba(&gpu.device, &gpu.queue).unwrap());
        }
        let (differ, worst) = snapshot::count_differences(&px[0], &px[1]);
        let covered = px[0].chunks_exact(4).filter(|p| p[2].abs_diff(p[0]) > 40).count();
        assert!(covered > least, "at {distance}: darts cover only {covered} pixels");
        assert!(differ * 50 < covered, "at {distance}: {differ} pixels differ (worst {worst}) of {covered}");
    }
}
