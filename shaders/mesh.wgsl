// Lit triangle meshes: the terrain (opaque, coloured by height, with contour
// lines every cam.viewport.z metres of height; 0 draws none) and the
// translucent walls of cylinders, boxes and no-fly zones (no contours).
// Both sides are lit: the normal is turned to face the eye.

// The camera uniform and to_target() come from prelude.wgsl, prepended by the renderer.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = cam.view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let to_eye = normalize(cam.eye.xyz - in.world);
    var n = normalize(in.normal);
    n = select(n, -n, dot(n, to_eye) < 0.0);
    let l = normalize(cam.light_dir.xyz);
    let diffuse = max(dot(n, l), 0.0);
    var rgb = in.color.rgb * (0.42 + 0.58 * diffuse);
    // Contours: a line a pixel and a half wide where the height crosses a
    // multiple of the interval (derivatives taken in uniform control flow).
    let interval = cam.viewport.z;
    let f = in.world.z / max(interval, 1e-6);
    let px = abs(fract(f + 0.5) - 0.5) / max(fwidth(f), 1e-6);
    let line = 1.0 - smoothstep(0.25, 1.25, px);
    let on = select(0.0, line * 0.45, interval > 0.0 && in.color.a > 0.999);
    rgb = mix(rgb, rgb * 0.45, on);
    // Depth cue, as the spheres have it.
    let d = distance(cam.eye.xyz, in.world);
    let fog = clamp((d - cam.fog.x) / max(cam.fog.y - cam.fog.x, 1e-3), 0.0, 1.0) * cam.fog.z;
    rgb = mix(rgb, cam.background.rgb, fog);
    return to_target(vec4<f32>(rgb, in.color.a));
}
