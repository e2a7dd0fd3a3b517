// Lit geometry: hemisphere ambient plus a key light with a shadow map.

struct Globals {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    // xyz: direction the key light travels; w unused.
    light_dir: vec4<f32>,
    // x: shadow bias; y: shadows on (1) or off (0).
    params: vec4<f32>,
    // xyz: unit vector towards the (orthographic) eye; w unused.
    to_eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

struct VsIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
    @location(2) light_clip: vec4<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = g.view_proj * vec4<f32>(v.pos, 1.0);
    out.normal = v.normal;
    out.color = v.color;
    out.light_clip = g.light_view_proj * vec4<f32>(v.pos, 1.0);
    return out;
}

@fragment
fn fs_main(f: VsOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(f.normal);
    if (!front) {
        n = -n;
    }
    let to_light = normalize(-g.light_dir.xyz);
    let ndl = max(dot(n, to_light), 0.0);
    let p = f.light_clip.xyz / f.light_clip.w;
    let uv = vec2<f32>(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5);
    let inside = uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0 && p.z <= 1.0;
    let lit = textureSampleCompareLevel(shadow_map, shadow_sampler, clamp(uv, vec2<f32>(0.0), vec2<f32>(1.0)), p.z - g.params.x);
    let shadow = select(1.0, lit, inside && g.params.y > 0.5);
    let sky = vec3<f32>(0.58, 0.62, 0.70);
    let ground = vec3<f32>(0.30, 0.28, 0.26);
    let hemi = mix(ground, sky, n.z * 0.5 + 0.5);
    // Edge shading: darken towards the silhouette so that overlapping segments read apart.
    let facing = abs(dot(n, g.to_eye.xyz));
    let edge = mix(0.45, 1.0, smoothstep(0.05, 0.45, facing));
    let rgb = f.color.rgb * (hemi + vec3<f32>(0.72) * ndl * (0.25 + 0.75 * shadow)) * edge;
    return vec4<f32>(rgb, f.color.a);
}
