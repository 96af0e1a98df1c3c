// Instanced lit meshes: glyph primitives and surfaces.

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
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) grid: f32,
};

fn qrot(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

@vertex
fn vs_mesh(in: MeshIn) -> MeshOut {
    let world = qrot(in.i_rot, in.pos * in.i_scale.xyz) + in.i_pos.xyz;
    var out: MeshOut;
    out.pos = frame.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = qrot(in.i_rot, in.normal / in.i_scale.xyz);
    out.uv = in.uv;
    out.color = vec4<f32>(in.i_color.rgb * in.aux.x, in.i_color.a);
    out.grid = in.aux.y;
    return out;
}

// Anti-aliased grid lines about one pixel wide: 1 on a line, 0 between.
fn grid_lines(g: vec2<f32>) -> f32 {
    let w = max(fwidth(g), vec2<f32>(1e-6));
    let d = abs(fract(g - 0.5) - 0.5) / w;
    let line = 1.0 - min(min(d.x, d.y), 1.0);
    // Fade lines out where cells shrink below a few pixels (no moire).
    let fade = 1.0 - smoothstep(0.12, 0.4, max(w.x, w.y));
    return line * fade;
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    var base = in.color.rgb;
    if (in.grid > 0.0) {
        let minor = grid_lines(in.uv);
        let major = grid_lines(in.uv / 5.0);
        let k = clamp((0.45 * minor + 0.8 * major) * frame.grid.a * in.grid, 0.0, 1.0);
        base = mix(base, frame.grid.rgb, k);
    }
    let l = normalize(frame.light.xyz);
    let ambient = frame.light.w;
    let sky = mix(0.7, 1.0, n.z * 0.5 + 0.5);
    let diffuse = max(dot(n, l), 0.0);
    let v = normalize(frame.eye.xyz - in.world);
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.12 * select(1.0, 0.0, in.grid > 0.0);
    var c = base * (ambient * sky + (1.0 - ambient) * diffuse) + vec3<f32>(spec);
    c = apply_fog(c, in.world);
    return vec4<f32>(finish(c), in.color.a);
}
