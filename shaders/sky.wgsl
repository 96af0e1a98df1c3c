// Background: a vertical gradient from the horizon (bottom colour) up to the top colour, drawn
// first without depth as a quad that covers only the screen above the horizon
// (frame.params.y = horizon height in NDC); below it the clear colour (bottom colour) shows.

struct SkyOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) t: f32,
};

@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    // Corner of the quad (drawn indexed, vertices 0..4).
    let c = vec2<f32>(f32(i & 1u) * 2.0 - 1.0, f32((i >> 1u) & 1u));
    let horizon = clamp(frame.params.y, -1.0, 1.0);
    let y = mix(horizon, 1.0, c.y);
    var out: SkyOut;
    out.pos = vec4<f32>(c.x, y, 0.0, 1.0);
    out.t = (y - frame.params.y) / 1.2;
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let t = clamp(in.t, 0.0, 1.0);
    let c = mix(frame.sky_bottom.rgb, frame.sky_top.rgb, t * (2.0 - t));
    return vec4<f32>(finish(c), 1.0);
}
