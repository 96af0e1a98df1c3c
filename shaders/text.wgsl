// Labels: one screen-facing quad per character at the projected, pixel-snapped anchor.
// The atlas holds glyph coverage in R and a one-pixel dilation (halo) in G.

@group(0) @binding(1) var atlas: texture_2d<f32>;

struct TextIn {
    // Anchor (xyz), relative to the render origin.
    @location(0) anchor: vec4<f32>,
    // xy = top-left of the cell relative to the anchor pixel (pixels, y down), zw = atlas
    // texel of the cell's top-left corner.
    @location(1) offset: vec4<f32>,
    // Text colour, linear.
    @location(2) color: vec4<f32>,
    // Halo colour, linear.
    @location(3) halo: vec4<f32>,
};

struct TextOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(linear) texel: vec2<f32>,
    @location(1) color: vec4<f32>,
    @location(2) halo: vec4<f32>,
};

// CELL, the cell size in atlas texels, is a constant the renderer prepends (from the baked
// font); the scale (integer) is frame.params.w rounded.

@vertex
fn vs_text(@builtin(vertex_index) vi: u32, in: TextIn) -> TextOut {
    var out: TextOut;
    // Corner of the quad (drawn indexed, vertices 0..4), y down.
    let corner = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u));
    let clip = frame.view_proj * vec4<f32>(in.anchor.xyz, 1.0);
    if (clip.w <= 1e-6) {
        out.pos = vec4<f32>(0.0, 0.0, -2.0, 1.0);
        return out;
    }
    let scale = max(round(frame.params.w), 1.0);
    let ndc = clip.xy / clip.w;
    // Pixel of the anchor, y down, snapped so that texels land on pixels.
    let px = floor(vec2<f32>((ndc.x * 0.5 + 0.5) * frame.viewport.x, (0.5 - ndc.y * 0.5) * frame.viewport.y));
    let p = px + (in.offset.xy + corner * CELL) * scale;
    out.pos = vec4<f32>(p.x * frame.viewport.z * 2.0 - 1.0, 1.0 - p.y * frame.viewport.w * 2.0, 0.0, 1.0);
    out.texel = in.offset.zw + corner * CELL;
    out.color = in.color;
    out.halo = in.halo;
    return out;
}

@fragment
fn fs_text(in: TextOut) -> @location(0) vec4<f32> {
    let t = textureLoad(atlas, vec2<i32>(floor(in.texel)), 0);
    let ink = t.r;
    let halo = t.g * in.halo.a;
    let a = max(ink, halo) * in.color.a;
    if (a < 0.004) {
        discard;
    }
    let c = mix(in.halo.rgb, in.color.rgb, ink);
    return vec4<f32>(finish(c), a);
}
