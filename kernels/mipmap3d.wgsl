// mipmap3d.wgsl: one level of a 3D mip chain from the level above it, one destination texel
// per invocation: the area-weighted box filter of mipmap2d.wgsl on three axes, its per-axis taps
// read from a table the host builds once (src/kernels/mipmap2d.rs, `axis_taps`).
// CPU mirror: src/cpu/mipmap3d.rs (same steps, same order).
//
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + the format prelude (3D: `load_texel3`) + this
// file. Results are RGBA f32 per destination texel; the host stores them in the level's format.

// Keep in sync with `Uniforms` in src/kernels/mipmap3d.rs (tests/all/kernels_validate.rs checks the
// offsets).
struct Params {
    src: vec4<i32>,
    dst: vec4<i32>,
}

@group(0) @binding(0) var<uniform> params: Params;
// Query k is the destination texel's index, (z * dst.y + y) * dst.x + x.
@group(0) @binding(2) var<storage, read> queries: array<u32>;
@group(0) @binding(3) var<storage, read_write> results: array<vec4<f32>>;
// dst.x taps for x, then dst.y for y, then dst.z for z.
@group(0) @binding(4) var<storage, read> taps: array<Tap>; // `Tap`: common.wgsl

fn filtered(d: u32) -> vec4<f32> {
    let w = u32(params.dst.x);
    let h = u32(params.dst.y);
    let tx = taps[d % w];
    let ty = taps[w + (d / w) % h];
    let tz = taps[w + h + d / (w * h)];
    var acc = vec4<f32>(0.0f);
    for (var kz = 0u; kz < tz.count; kz++) {
        var plane = vec4<f32>(0.0f);
        for (var ky = 0u; ky < ty.count; ky++) {
            var row = vec4<f32>(0.0f);
            for (var kx = 0u; kx < tx.count; kx++) {
                let x = tx.start + i32(kx);
                row = row + load_texel3(x, ty.start + i32(ky), tz.start + i32(kz)) * tx.w[kx];
            }
            plane = plane + row * ty.w[ky];
        }
        acc = acc + plane * tz.w[kz];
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
