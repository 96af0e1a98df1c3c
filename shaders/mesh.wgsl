// Instanced lit meshes: glyph primitives and surfaces.
// Lighting and fog are computed per vertex (software rasterisers pay per fragment), so the
// fragment shader of glyphs and terrain is a pass-through; only the ground adds its grid.

struct MeshIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) aux: vec2<f32>,
    // Instance: rotation quaternion (x, y, z, w), translation, scale, colour (linear).
    @location(4) i_rot: vec4<f32>,
    @location(5) i_pos: vec4<f32>,
    @location(6) i_scale: vec4<f32>,
    @location(7) i_color: vec4<f32>,
};

struct MeshOut {
    @builtin(position) pos: vec4<f32>,
    // Lit and fogged colour (rgb) and alpha: all shading is per vertex.
    @location(0) color: vec4<f32>,
};

fn qrot(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

// Lit, fogged colour of a vertex at `world` with normal `n_in` (two-sided), base colour `base`
// (linear rgb) times `tint`; no specular highlight when `matte`.
fn shade(world: vec3<f32>, n_in: vec3<f32>, base: vec3<f32>, tint: f32, matte: bool) -> vec3<f32> {
    var n = n_in;
    let to_eye = frame.eye.xyz - world;
    // Two-sided: light the side that faces the eye.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let l = normalize(frame.light.xyz);
    let ambient = frame.light.w;
    let sky = mix(0.7, 1.0, n.z * 0.5 + 0.5);
    let diffuse = max(dot(n, l), 0.0);
    let light = ambient * sky + (1.0 - ambient) * diffuse;
    // Specular x^40 by squaring (pow is slow on software rasterisers).
    let h = normalize(l + normalize(to_eye));
    let x = max(dot(n, h), 0.0);
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x32 = (x8 * x8) * (x8 * x8);
    let spec = x32 * x8 * 0.12 * select(1.0, 0.0, matte);
    var fog = 0.0;
    if (frame.fog.a > 0.0) {
        fog = clamp(1.0 - exp(-frame.fog.a * length(to_eye)), 0.0, 1.0);
    }
    let lit = base * tint * light + vec3<f32>(spec);
    return mix(lit, frame.fog.rgb, fog);
}

@vertex
fn vs_mesh(in: MeshIn) -> MeshOut {
    let world = qrot(in.i_rot, in.pos * in.i_scale.xyz) + in.i_pos.xyz;
    let n = normalize(qrot(in.i_rot, in.normal / in.i_scale.xyz));
    // No specular on the ground (aux.y > 0).
    let c = shade(world, n, in.i_color.rgb, in.aux.x, in.aux.y > 0.0);
    var out: MeshOut;
    out.pos = frame.view_proj * vec4<f32>(world, 1.0);
    out.color = vec4<f32>(c, in.i_color.a);
    return out;
}

// Batched small glyphs (10,000 aircraft): vertices already in the world (relative to the
// render origin), one draw for all; software rasterisers pay their front end per instance.
struct BatchIn {
    // xyz: position, w: tint.
    @location(0) pos: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_batch(in: BatchIn) -> MeshOut {
    let c = shade(in.pos.xyz, normalize(in.normal.xyz), in.color.rgb, in.pos.w, false);
    var out: MeshOut;
    out.pos = frame.view_proj * vec4<f32>(in.pos.xyz, 1.0);
    out.color = vec4<f32>(c, in.color.a);
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    return vec4<f32>(finish(in.color.rgb), in.color.a);
}

// The ground plane: flat lit colour with a procedural anti-aliased grid. The fragment stage
// is the most-filled one (most of the screen), so what can be is done per vertex.
struct GroundOut {
    @builtin(position) pos: vec4<f32>,
    // Lit colour (rgb) and the light factor (a) that the grid lines get too: the same at every
    // vertex of the flat ground, so not interpolated.
    @location(0) @interpolate(flat) color: vec4<f32>,
    // Grid coordinates (xy, cells) and fog amount (z).
    @location(1) uv: vec3<f32>,
};

@vertex
fn vs_ground(in: MeshIn) -> GroundOut {
    let world = qrot(in.i_rot, in.pos * in.i_scale.xyz) + in.i_pos.xyz;
    let to_eye = frame.eye.xyz - world;
    let n = vec3<f32>(0.0, 0.0, select(-1.0, 1.0, to_eye.z >= 0.0));
    let ambient = frame.light.w;
    let light = ambient + (1.0 - ambient) * max(dot(n, normalize(frame.light.xyz)), 0.0);
    var fog = 0.0;
    if (frame.fog.a > 0.0) {
        fog = clamp(1.0 - exp(-frame.fog.a * length(to_eye)), 0.0, 1.0);
    }
    var out: GroundOut;
    out.pos = frame.view_proj * vec4<f32>(world, 1.0);
    out.color = vec4<f32>(in.i_color.rgb * in.aux.x * light, light);
    out.uv = vec3<f32>(in.uv, fog);
    return out;
}

// Distance to the nearest grid line in pixels, per axis; `inv_w` = 1 / fwidth(g).
fn line_px(g: vec2<f32>, inv_w: vec2<f32>) -> f32 {
    let d = abs(fract(g - 0.5) - 0.5) * inv_w;
    return min(d.x, d.y);
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    // Lines about one pixel wide: 1 on a line, 0 a pixel away. Each set fades out where its
    // cells shrink below a few pixels (no moire): fade = 1 - smoothstep(0.12, 0.4, cells/px).
    let w = max(fwidth(in.uv.xy), vec2<f32>(1e-6));
    let inv_w = 1.0 / w;
    let m = max(w.x, w.y);
    let minor = (1.0 - min(line_px(in.uv.xy, inv_w), 1.0)) * (1.0 - smoothstep(0.12, 0.4, m));
    let major = (1.0 - min(line_px(in.uv.xy * 0.2, inv_w * 5.0), 1.0)) * (1.0 - smoothstep(0.6, 2.0, m));
    let k = clamp((0.45 * minor + 0.8 * major) * frame.grid.a, 0.0, 1.0);
    let c = mix(in.color.rgb, frame.grid.rgb * in.color.a, k);
    return vec4<f32>(finish(mix(c, frame.fog.rgb, in.uv.z)), 1.0);
}
