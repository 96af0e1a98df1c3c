// Shared by every nhsim pipeline: the per-frame uniform block and colour helpers.
// Positions are relative to the camera target (the render origin), in display-world units.

struct Frame {
    view_proj: mat4x4<f32>,
    // Eye position (xyz), w unused.
    eye: vec4<f32>,
    // Unit direction towards the light (xyz), w = ambient fraction.
    light: vec4<f32>,
    // Fog colour (linear rgb), a = density per world unit (0 = off).
    fog: vec4<f32>,
    // Viewport width, height, 1/width, 1/height (pixels).
    viewport: vec4<f32>,
    // x = dash period (world units), y = horizon height (NDC), z = line pull towards
    // the eye (fraction of the distance), w = pixel scale.
    params: vec4<f32>,
    // Background gradient, linear rgb: top and bottom of the viewport.
    sky_top: vec4<f32>,
    sky_bottom: vec4<f32>,
    // Grid line colour (linear rgb), a = strength.
    grid: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

// Final colour for the target: the hardware encodes sRGB targets, otherwise we do.
// ENCODE_SRGB is a constant that the renderer prepends, so the unused path compiles away.
fn finish(c: vec3<f32>) -> vec3<f32> {
    if (ENCODE_SRGB) {
        return linear_to_srgb(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)));
    }
    return c;
}

fn apply_fog(c: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let density = frame.fog.a;
    if (density <= 0.0) {
        return c;
    }
    let d = length(world - frame.eye.xyz);
    let f = 1.0 - exp(-density * d);
    return mix(c, frame.fog.rgb, clamp(f, 0.0, 1.0));
}
