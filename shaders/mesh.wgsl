// Instanced lit meshes: glyph primitives and surfaces.
// Lighting and fog are computed per vertex (software rasterisers pay per fragment); the
// fragment shader only adds the ground grid.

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
    // Lit colour (rgb) and alpha.
    @location(0) color: vec4<f32>,
    @location(1) uv: vec2<f32>,
    // x = grid strength, y = light factor (for the grid lines), z = fog amount.
    @location(2) shade: vec3<f32>,
};

fn qrot(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

@vertex
fn vs_mesh(in: MeshIn) -> MeshOut {
    let world = qrot(in.i_rot, in.pos * in.i_scale.xyz) + in.i_pos.xyz;
    var n = normalize(qrot(in.i_rot, in.normal / in.i_scale.xyz));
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
    // Specular x^40 by squaring (pow is slow on software rasterisers); none on surfaces.
    let h = normalize(l + normalize(to_eye));
    let x = max(dot(n, h), 0.0);
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x32 = (x8 * x8) * (x8 * x8);
    let spec = x32 * x8 * 0.12 * select(1.0, 0.0, in.aux.y > 0.0);
    var fog = 0.0;
    if (frame.fog.a > 0.0) {
        fog = clamp(1.0 - exp(-frame.fog.a * length(to_eye)), 0.0, 1.0);
    }
    var out: MeshOut;
    out.pos = frame.view_proj * vec4<f32>(world, 1.0);
    out.color = vec4<f32>(in.i_color.rgb * in.aux.x * light + vec3<f32>(spec), in.i_color.a);
    out.uv = in.uv;
    out.shade = vec3<f32>(in.aux.y, light, fog);
    return out;
}

// Anti-aliased grid lines about one pixel wide: 1 on a line, 0 between; `w` = fwidth(g).
fn grid_lines(g: vec2<f32>, w: vec2<f32>) -> f32 {
    let d = abs(fract(g - 0.5) - 0.5) / w;
    let line = 1.0 - min(min(d.x, d.y), 1.0);
    // Fade lines out where cells shrink below a few pixels (no moire).
    let fade = 1.0 - smoothstep(0.12, 0.4, max(w.x, w.y));
    return line * fade;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    var c = in.color.rgb;
    if (in.shade.x > 0.0) {
        let w = max(fwidth(in.uv), vec2<f32>(1e-6));
        let minor = grid_lines(in.uv, w);
        let major = grid_lines(in.uv * 0.2, w * 0.2);
        let k = clamp((0.45 * minor + 0.8 * major) * frame.grid.a * in.shade.x, 0.0, 1.0);
        c = mix(c, frame.grid.rgb * in.shade.y, k);
    }
    c = mix(c, frame.fog.rgb, in.shade.z);
    return vec4<f32>(finish(c), in.color.a);
}
