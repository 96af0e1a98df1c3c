// Background: a vertical gradient over a full-screen triangle.

struct SkyOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) t: f32,
};

@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: SkyOut;
    out.pos = vec4<f32>(x, y, 0.0, 1.0);
    out.t = y * 0.5 + 0.5;
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let t = clamp(in.t, 0.0, 1.0);
    let c = mix(frame.sky_bottom.rgb, frame.sky_top.rgb, t * t * (3.0 - 2.0 * t));
    return vec4<f32>(finish(c), 1.0);
}
