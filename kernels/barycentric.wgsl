// barycentric.wgsl: perspective-correct (or affine) barycentrics and interpolated uv for points
// in screen space, one query per invocation. CPU mirror: src/cpu/barycentric.rs.
// `KernelKey::source` (src/kernels/mod.rs) builds the module as common.wgsl + this file.
//
// Clip space maps to pixels as WebGPU does: px = (x/w + 1)/2 * W, py = (1 - y/w)/2 * H.
// Edge functions in screen space give the screen-linear weights l_i = E_i / A; the
// perspective-correct weights interpolate l_i / w_i and divide by their sum.

override PERSPECTIVE: bool = true;

// Reason codes. Keep in sync with `BaryStatus` in src/barycentric.rs.
const BARY_INSIDE: u32 = 0u;
const BARY_OUTSIDE: u32 = 1u;
const BARY_DEGENERATE: u32 = 2u;
const BARY_BEHIND: u32 = 3u;
const BARY_NONFINITE: u32 = 4u;
const BARY_NO_TRIANGLE: u32 = 5u;

// Keep in sync with `GpuVertex` in src/kernels/barycentric.rs.
struct Vertex {
    clip: vec4<f32>,
    uv: vec2<f32>,
    pad: vec2<f32>,
}

// Keep in sync with `GpuBaryQuery` in src/kernels/barycentric.rs.
struct Query {
    p: vec2<f32>,
    tri: u32,
    pad: u32,
}

// Keep in sync with `GpuBaryResult` in src/kernels/barycentric.rs.
struct Result {
    b: vec3<f32>,
    status: u32,
    uv: vec2<f32>,
    pad: vec2<f32>,
}

// Keep in sync with `BaryUniforms` in src/kernels/barycentric.rs.
struct BaryParams {
    viewport: vec2<f32>,
    triangles: u32,
    pad: u32,
}

@group(0) @binding(0) var<uniform> bp: BaryParams;
@group(0) @binding(1) var<storage, read> vertices: array<Vertex>;
@group(0) @binding(2) var<storage, read> bqueries: array<Query>;
@group(0) @binding(3) var<storage, read_write> bresults: array<Result>;
// The interpolated uv again, packed as the 2D lookup's queries, so it can chain on the GPU.
@group(0) @binding(4) var<storage, read_write> uvs: array<vec2<f32>>;

fn to_screen(c: vec4<f32>) -> vec2<f32> {
    return vec2<f32>((c.x / c.w + 1.0f) * 0.5f * bp.viewport.x, (1.0f - c.y / c.w) * 0.5f * bp.viewport.y);
}

// (b - a) x (p - a): twice the signed area of (a, b, p).
fn edge(a: vec2<f32>, b: vec2<f32>, p: vec2<f32>) -> f32 {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

fn vec4_nonfinite(v: vec4<f32>) -> bool {
    return is_nonfinite(v.x) || is_nonfinite(v.y) || is_nonfinite(v.z) || is_nonfinite(v.w);
}

fn invalid(status: u32) -> Result {
    return Result(vec3<f32>(0.0f), status, vec2<f32>(0.0f), vec2<f32>(0.0f));
}

fn barycentric(q: Query) -> Result {
    if (q.tri >= bp.triangles) {
        return invalid(BARY_NO_TRIANGLE);
    }
    let v0 = vertices[3u * q.tri];
    let v1 = vertices[3u * q.tri + 1u];
    let v2 = vertices[3u * q.tri + 2u];
    if (is_nonfinite(q.p.x) || is_nonfinite(q.p.y) || vec4_nonfinite(v0.clip) || vec4_nonfinite(v1.clip)
        || vec4_nonfinite(v2.clip)) {
        return invalid(BARY_NONFINITE);
    }
    if (v0.clip.w <= 0.0f || v1.clip.w <= 0.0f || v2.clip.w <= 0.0f) {
        return invalid(BARY_BEHIND);
    }
    let s0 = to_screen(v0.clip);
    let s1 = to_screen(v1.clip);
    let s2 = to_screen(v2.clip);
    let area = edge(s0, s1, s2);
    if (is_nonfinite(area) || area == 0.0f) {
        return invalid(BARY_DEGENERATE);
    }
    let l = vec3<f32>(edge(s1, s2, q.p), edge(s2, s0, q.p), edge(s0, s1, q.p)) / area;
    var b = l;
    if (PERSPECTIVE) {
        let r = l / vec3<f32>(v0.clip.w, v1.clip.w, v2.clip.w);
        // r.x + r.y + r.z is 1/w of the triangle's plane at this pixel: at or below zero, that
        // point is at or behind the eye (a pixel beyond the plane's horizon).
        let sum = r.x + r.y + r.z;
        if (sum <= 0.0f) {
            return invalid(BARY_BEHIND);
        }
        b = r / sum;
    }
    if (is_nonfinite(b.x) || is_nonfinite(b.y) || is_nonfinite(b.z)) {
        return invalid(BARY_DEGENERATE);
    }
    let uv = b.x * v0.uv + b.y * v1.uv + b.z * v2.uv;
    let inside = l.x >= 0.0f && l.y >= 0.0f && l.z >= 0.0f;
    return Result(b, select(BARY_OUTSIDE, BARY_INSIDE, inside), uv, vec2<f32>(0.0f));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&bqueries)) {
        return;
    }
    let r = barycentric(bqueries[i]);
    bresults[i] = r;
    uvs[i] = r.uv;
}
