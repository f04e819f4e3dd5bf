// Screen-space thick anti-aliased line segments, one instance per segment,
// six vertices per instance (two triangles). Width in physical pixels.

// The camera uniform and to_target() come from prelude.wgsl, prepended by the renderer.

struct SegmentIn {
    @location(0) a_width: vec4<f32>,
    @location(1) b_pad: vec4<f32>,
    @location(2) color_a: vec4<f32>,
    @location(3) color_b: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) across_px: f32,
    @location(2) @interpolate(flat) half_width_px: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, s: SegmentIn) -> VertexOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let c = corners[vi];
    var ca = cam.view_proj * vec4<f32>(s.a_width.xyz, 1.0);
    var cb = cam.view_proj * vec4<f32>(s.b_pad.xyz, 1.0);
    var out: VertexOut;
    // Clip against the near plane (w > eps) so segments crossing it stay sane.
    let eps = 1e-3;
    if (ca.w < eps && cb.w < eps) {
        out.clip = vec4<f32>(0.0, 0.0, 2.0, 1.0);
        out.color = vec4<f32>(0.0);
        out.across_px = 0.0;
        out.half_width_px = 0.0;
        return out;
    }
    if (ca.w < eps) {
        ca = mix(ca, cb, (eps - ca.w) / (cb.w - ca.w));
    } else if (cb.w < eps) {
        cb = mix(cb, ca, (eps - cb.w) / (ca.w - cb.w));
    }
    let half_vp = 0.5 * cam.viewport.xy;
    let sa = ca.xy / ca.w * half_vp;
    let sb = cb.xy / cb.w * half_vp;
    var dir = sb - sa;
    if (length(dir) < 1e-4) {
        dir = vec2<f32>(1.0, 0.0);
    }
    dir = normalize(dir);
    let normal = vec2<f32>(-dir.y, dir.x);
    // One extra pixel on each side for the anti-aliased fringe.
    let half_w = 0.5 * s.a_width.w + 1.0;
    // No end caps: widening only across the segment keeps every segment's depth
    // a function of the position along it alone, so overlapping collinear
    // segments (a leader over its agent, the climb under the start marker)
    // get equal depths and pass the LessEqual test instead of z-fighting.
    let at_b = c.x > 0.5;
    let base = select(ca, cb, at_b);
    let offset_px = normal * (c.y * half_w);
    out.clip = vec4<f32>(base.xy + offset_px / half_vp * base.w, base.z, base.w);
    out.color = select(s.color_a, s.color_b, at_b);
    out.across_px = c.y * half_w;
    out.half_width_px = half_w;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.half_width_px - abs(in.across_px), 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    return to_target(vec4<f32>(in.color.rgb, in.color.a * coverage));
}
