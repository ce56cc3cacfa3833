// mipmap2d.wgsl: one level of a 2D mip chain from the level above it, one destination texel
// per invocation: the area-weighted box filter, separable, its per-axis taps read from a table
// the host builds once (src/kernels/mipmap2d.rs, `axis_taps`: the same table the CPU reads).
// CPU mirror: src/cpu/mipmap2d.rs (same steps, same order).
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the format prelude + this file; the prelude
// gives `load_texel(x, y)` (RGBA f32 of the level above). Results are RGBA f32 per destination
// texel; the host stores them in the level's format (src/texture/mip.rs, `Texture2d::from_filtered`).

// Keep in sync with `Uniforms` in src/kernels/mipmap2d.rs (tests/all/kernels_validate.rs checks the
// offsets).
struct Params {
    src: vec2<i32>,
    dst: vec2<i32>,
}

@group(0) @binding(0) var<uniform> params: Params;
// Query k is the destination texel's index, y * dst.x + x.
@group(0) @binding(2) var<storage, read> queries: array<u32>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;
// dst.x taps for x, then dst.y taps for y.
@group(0) @binding(4) var<storage, read> taps: array<Tap>; // `Tap`: common.wgsl

fn filtered(d: u32) -> vec4<f32> {
    let w = u32(params.dst.x);
    let tx = taps[d % w];
    let ty = taps[w + d / w];
    var acc = vec4<f32>(0.0f);
    for (var ky = 0u; ky < ty.count; ky++) {
        var row = vec4<f32>(0.0f);
        for (var kx = 0u; kx < tx.count; kx++) {
            row = row + load_texel(tx.start + i32(kx), ty.start + i32(ky)) * tx.w[kx];
        }
        acc = acc + row * ty.w[ky];
    }
    return acc;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= arrayLength(&queries)) {
        return;
    }
    results[idx] = filtered(queries[idx]);
}
