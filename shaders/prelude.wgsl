// Shared by every pipeline; the renderer prepends it to sphere.wgsl and
// line.wgsl (render::renderer::SPHERE_WGSL / LINE_WGSL). The Rust side of the
// uniform is render::renderer::CameraUniform; the sRGB curve matches
// scene::palette::linear_to_srgb.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light_dir: vec4<f32>,
    viewport: vec4<f32>,
    fog: vec4<f32>,
    background: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;

// Shading is in linear colour. On a non-sRGB target (cam.fog.w = 1) the shader
// encodes sRGB itself; sRGB targets encode on store.
fn to_target(c: vec4<f32>) -> vec4<f32> {
    if (cam.fog.w < 0.5) {
        return c;
    }
    let lo = c.rgb * 12.92;
    let hi = 1.055 * pow(max(c.rgb, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return vec4<f32>(select(hi, lo, c.rgb <= vec3<f32>(0.0031308)), c.a);
}
