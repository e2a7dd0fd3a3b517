// Copies the viewport's off-screen image into egui's render pass, texel for texel: one
// triangle covering the callback's viewport. `fs_linear` for sRGB targets (the hardware
// encodes), `fs_encode` for linear-format targets (egui's usual choice: encode here).

@group(0) @binding(0) var image: texture_2d<f32>;

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: VsOut;
    out.pos = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

fn texel(uv: vec2<f32>) -> vec4<f32> {
    let dims = vec2<f32>(textureDimensions(image));
    let p = clamp(floor(uv * dims), vec2<f32>(0.0), dims - vec2<f32>(1.0));
    return textureLoad(image, vec2<i32>(p), 0);
}

fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_linear(in: VsOut) -> @location(0) vec4<f32> {
    return texel(in.uv);
}

@fragment
fn fs_encode(in: VsOut) -> @location(0) vec4<f32> {
    let c = texel(in.uv);
    return vec4<f32>(encode_srgb(c.rgb), c.a);
}
