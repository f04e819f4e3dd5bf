// The app's compositing onto egui's target, drawn in egui's own render pass
// through paint callbacks (app::compose): the 3D view's texture copied 1:1
// into the view's rectangle, the panels' cached pixels copied in place, and
// a flat fill behind the panels. They replace egui's textured, blended
// quads, which on a software rasteriser cost about as much per pixel as
// drawing the scene. No camera, no prelude.

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

// One triangle covering the viewport (egui sets it to the callback's rect).
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Out {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: Out;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

@group(0) @binding(0) var view_texture: texture_2d<f32>;
@group(0) @binding(1) var view_sampler: sampler;

// The view texture holds sRGB-encoded values, as egui's non-sRGB targets do.
@fragment
fn fs_copy(in: Out) -> @location(0) vec4<f32> {
    return textureSample(view_texture, view_sampler, in.uv);
}

// A texture of the target's size and format, copied pixel for pixel (a
// panel's cache): each fragment reads the texel at its own position.
@fragment
fn fs_copy_pixel(in: Out) -> @location(0) vec4<f32> {
    return textureLoad(view_texture, vec2<i32>(in.clip.xy), 0);
}

fn linear_from_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// For an sRGB target, which encodes on store.
@fragment
fn fs_copy_decode(in: Out) -> @location(0) vec4<f32> {
    let c = textureSample(view_texture, view_sampler, in.uv);
    return vec4<f32>(linear_from_srgb(c.rgb), c.a);
}

// A flat fill: the pipeline's blend takes the colour from the blend constant,
// which the paint callback sets (encoded for non-sRGB targets, linear for
// sRGB ones), so every fill in a frame has its own colour without a buffer.
@fragment
fn fs_fill(in: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}
