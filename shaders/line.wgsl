// Polylines as instanced segment quads with a width in pixels, round caps, anti-aliased edges
// and optional dashes. One instance per segment; four indexed vertices per quad.

struct LineIn {
    // Endpoints (xyz) with the arc length at each end (w), world units.
    @location(0) p0: vec4<f32>,
    @location(1) p1: vec4<f32>,
    // Linear colour.
    @location(2) color: vec4<f32>,
    // x = width (pixels), y = 1 for dashed.
    @location(3) params: vec4<f32>,
};

struct LineOut {
    @builtin(position) pos: vec4<f32>,
    // Pixel coordinates along (x) and across (y) the segment, from its start.
    @location(0) @interpolate(linear) local: vec2<f32>,
    // Segment length (pixels), half width (pixels).
    @location(1) @interpolate(flat) size: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) arc: f32,
    @location(4) @interpolate(flat) dashed: f32,
    // Fog amount (0 = none), per vertex.
    @location(5) fog: f32,
};

fn pull(p: vec3<f32>) -> vec3<f32> {
    return p + (frame.eye.xyz - p) * frame.params.z;
}

@vertex
fn vs_line(@builtin(vertex_index) vi: u32, in: LineIn) -> LineOut {
    var out: LineOut;
    // Corner of the quad (drawn indexed, vertices 0..4): along in {0, 1}, side in {-1, 1}.
    let corner = vec2<f32>(f32(vi & 1u), f32(vi & 2u) - 1.0);
    let w0 = pull(in.p0.xyz);
    let w1 = pull(in.p1.xyz);
    var c0 = frame.view_proj * vec4<f32>(w0, 1.0);
    var c1 = frame.view_proj * vec4<f32>(w1, 1.0);
    var a0 = in.p0.w;
    var a1 = in.p1.w;
    // Clip against a plane just in front of the eye so that both ends have w > 0.
    let eps = 1e-5;
    if (c0.w < eps && c1.w < eps) {
        out.pos = vec4<f32>(0.0, 0.0, -2.0, 1.0);
        return out;
    }
    if (c0.w < eps) {
        let t = (eps - c0.w) / (c1.w - c0.w);
        c0 = mix(c0, c1, t);
        a0 = mix(a0, a1, t);
    } else if (c1.w < eps) {
        let t = (eps - c1.w) / (c0.w - c1.w);
        c1 = mix(c1, c0, t);
        a1 = mix(a1, a0, t);
    }
    let half_vp = frame.viewport.xy * 0.5;
    let s0 = c0.xy / c0.w * half_vp;
    let s1 = c1.xy / c1.w * half_vp;
    var dir = s1 - s0;
    let len = length(dir);
    if (len > 1e-4) {
        dir = dir / len;
    } else {
        dir = vec2<f32>(1.0, 0.0);
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let hw = max(in.params.x * frame.params.w, 1.0) * 0.5;
    let r = hw + 1.0;
    let c = select(c0, c1, corner.x > 0.5);
    let base = select(s0 - dir * r, s1 + dir * r, corner.x > 0.5);
    let screen = base + nrm * corner.y * r;
    out.pos = vec4<f32>(screen / half_vp * c.w, c.z, c.w);
    out.local = vec2<f32>(select(-r, len + r, corner.x > 0.5), corner.y * r);
    out.size = vec2<f32>(len, hw);
    out.color = in.color;
    out.arc = select(a0, a1, corner.x > 0.5);
    out.dashed = in.params.y;
    var fog = 0.0;
    if (frame.fog.a > 0.0) {
        let d = length(select(w0, w1, corner.x > 0.5) - frame.eye.xyz);
        fog = clamp(1.0 - exp(-frame.fog.a * d), 0.0, 1.0);
    }
    out.fog = fog;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    let along = clamp(in.local.x, 0.0, in.size.x);
    let d = length(vec2<f32>(in.local.x - along, in.local.y));
    var cover = clamp(in.size.y + 0.5 - d, 0.0, 1.0);
    // Derivatives in uniform control flow (WebGPU's rule): before the branch on `dashed`.
    let period = max(frame.params.x, 1e-12);
    let fw = max(fwidth(in.arc / period), 1e-6);
    if (in.dashed > 0.5) {
        let phase = fract(in.arc / period);
        // 60 % on, 40 % off, with soft ends.
        cover = cover * (1.0 - smoothstep(0.6 - fw, 0.6 + fw, phase)) * smoothstep(-fw, fw, phase);
    }
    let a = in.color.a * cover;
    if (a < 0.004) {
        discard;
    }
    let c = mix(in.color.rgb, frame.fog.rgb, in.fog);
    return vec4<f32>(finish(c), a);
}

// Hairlines: native 1-px lines (no width, caps, dashes or anti-aliasing), per-vertex fog.
struct HairIn {
    @location(0) pos: vec4<f32>,
    @location(1) color: vec4<f32>,
};

struct HairOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_hair(in: HairIn) -> HairOut {
    var out: HairOut;
    let w = pull(in.pos.xyz);
    out.pos = frame.view_proj * vec4<f32>(w, 1.0);
    var fog = 0.0;
    if (frame.fog.a > 0.0) {
        fog = clamp(1.0 - exp(-frame.fog.a * length(w - frame.eye.xyz)), 0.0, 1.0);
    }
    out.color = vec4<f32>(mix(in.color.rgb, frame.fog.rgb, fog), in.color.a);
    return out;
}

@fragment
fn fs_hair(in: HairOut) -> @location(0) vec4<f32> {
    return vec4<f32>(finish(in.color.rgb), 1.0);
}
