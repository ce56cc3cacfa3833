//! Perspective-correct barycentrics: GPU vs CPU, CPU vs f64, known answers under a glam
//! perspective matrix, extremes, the affine-vs-perspective trade against its closed-form bound,
//! and the chain barycentrics -> uv -> 2D lookup in one GPU submission.

use crate::common;

use glam::{Mat4, Vec2, Vec3, Vec4};
use texsample::prelude::*;
use texsample::{
    reference, Backend, BaryQuery, BaryStatus, Cpu, Filter, Interpolation, Sampler, Triangle,
    Vertex, Viewport, Wrap,
};

const VP: Viewport = Viewport {
    width: 1920.0,
    height: 1080.0,
};

fn proj() -> Mat4 {
    Mat4::perspective_rh(60f32.to_radians(), VP.width / VP.height, 0.1, 100.0)
}

fn tri_from_view(p: [Vec3; 3], uv: [Vec2; 3]) -> Triangle {
    let m = proj();
    [0, 1, 2].map(|i| Vertex {
        clip: m * p[i].extend(1.0),
        uv: uv[i],
    })
}

fn to_pixel(c: Vec4) -> Vec2 {
    Vec2::new(
        (c.x / c.w + 1.0) * 0.5 * VP.width,
        (1.0 - c.y / c.w) * 0.5 * VP.height,
    )
}

/// Random triangles 2 to 20 units in front of the eye, and queries in and around each.
fn scene(n_tris: usize, n_queries: usize, seed: u64) -> (Vec<Triangle>, Vec<BaryQuery>) {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut tris = Vec::new();
    while tris.len() < n_tris {
        let c = Vec3::new(
            rng.f32() * 8.0 - 4.0,
            rng.f32() * 4.0 - 2.0,
            -2.0 - rng.f32() * 18.0,
        );
        let p =
            [0; 3].map(|_| c + Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * 3.0);
        let uv = [0; 3].map(|_| Vec2::new(rng.f32(), rng.f32()));
        let t = tri_from_view(p, uv);
        let s = t.map(|v| to_pixel(v.clip));
        let area = (s[1] - s[0]).perp_dot(s[2] - s[0]).abs();
        if area > 100.0 && t.iter().all(|v| v.clip.w > 0.5) {
            tris.push(t);
        }
    }
    let queries = (0..n_queries)
        .map(|k| {
            let tri = (k % n_tris) as u32;
            let s = tris[tri as usize].map(|v| to_pixel(v.clip));
            let lo = s[0].min(s[1]).min(s[2]);
            let hi = s[0].max(s[1]).max(s[2]);
            let span = hi - lo;
            let p = lo - span * 0.1 + Vec2::new(rng.f32(), rng.f32()) * span * 1.2;
            BaryQuery { p, tri }
        })
        .collect();
    (tris, queries)
}

/// GPU vs CPU. A device may fuse products into the edge functions' differences and its division
/// is accurate to 2.5 ulp, not 0.5; for these well-conditioned triangles (area > 100 px^2,
/// queries within 10% of the bounding box) the weights then differ by a few times 1e-7. Bound
/// 2e-5 on b and uv (uv in [0, 1]). The inside/outside verdict may differ only where a
/// screen-space weight is within 1e-5 of 0.
const GPU_TOL: f32 = 2e-5;

#[test]
fn gpu_matches_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let (tris, q) = scene(1000, 1 << 20, 1);
    for interp in [Interpolation::Perspective, Interpolation::Affine] {
        let a = Cpu::new().barycentric(&tris, VP, &q, interp).unwrap();
        let b = gpu.barycentric(&tris, VP, &q, interp).unwrap();
        let (mut worst, mut verdicts, mut inside) = (0.0f32, 0, 0);
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            inside += x.valid() as usize;
            if x.status != y.status {
                verdicts += 1;
                let l = reference::barycentric(&tris, VP, q[i], Interpolation::Affine).0;
                assert!(
                    l.abs().min_element() < 1e-5,
                    "status differs off an edge: {x:?} {y:?}"
                );
                continue;
            }
            worst = worst
                .max((x.b - y.b).abs().max_element())
                .max((x.uv - y.uv).abs().max_element());
        }
        println!("{interp:?}: {} queries ({inside} inside), max |gpu-cpu| {worst:.2e} (tolerance {GPU_TOL:e}), verdicts differing {verdicts}", q.len());
        assert!(
            inside > q.len() / 10 && inside < q.len(),
            "the scene must mix inside and outside"
        );
        assert!(worst <= GPU_TOL);
        assert!(verdicts <= q.len() / 10_000);
    }
}

/// CPU vs f64, for points inside their triangle. Each weight is (products of pixel differences)
/// / area in f32: for the scene's triangles the relative rounding is amplified by at most the
/// ratio of the edge functions' terms to the area; bound 1e-4 on b and uv. (Outside the
/// triangle, perspective weights are extrapolated through 1/w of the plane, which grows without
/// bound towards the plane's horizon: no absolute bound holds there, so they are not compared.)
#[test]
fn cpu_matches_f64_reference() {
    let (tris, q) = scene(1000, 1 << 18, 2);
    for interp in [Interpolation::Perspective, Interpolation::Affine] {
        let a = Cpu::new().barycentric(&tris, VP, &q, interp).unwrap();
        let mut worst = 0.0f64;
        for (x, qq) in a.iter().zip(&q) {
            let (b, uv, st) = reference::barycentric(&tris, VP, *qq, interp);
            if st == x.status && st == BaryStatus::Inside {
                worst = worst
                    .max((x.b.as_dvec3() - b).abs().max_element())
                    .max((x.uv.as_dvec2() - uv).abs().max_element());
            }
        }
        println!("{interp:?}: max |cpu - f64| {worst:.2e} (bound 1e-4)");
        assert!(worst < 1e-4);
    }
}

/// Under a perspective matrix: at the vertices b is (1,0,0), (0,1,0), (0,0,1); at the projection
/// of a 3D edge midpoint it is (1/2, 1/2, 0) (perspective-correct, not the screen midpoint); at
/// the projected 3D centroid (1/3, 1/3, 1/3). Affine weights at the same pixels differ.
fn known_answers<B: Backend>(b: &B) {
    let p = [
        Vec3::new(-1.0, -1.0, -2.0),
        Vec3::new(1.5, -0.5, -8.0),
        Vec3::new(0.0, 1.0, -4.0),
    ];
    let uv = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
    ];
    let t = tri_from_view(p, uv);
    let m = proj();
    let pix = |x: Vec3| to_pixel(m * x.extend(1.0));
    let cases: [(Vec3, Vec3); 7] = [
        (p[0], Vec3::X),
        (p[1], Vec3::Y),
        (p[2], Vec3::Z),
        ((p[0] + p[1]) / 2.0, Vec3::new(0.5, 0.5, 0.0)),
        ((p[1] + p[2]) / 2.0, Vec3::new(0.0, 0.5, 0.5)),
        ((p[2] + p[0]) / 2.0, Vec3::new(0.5, 0.0, 0.5)),
        ((p[0] + p[1] + p[2]) / 3.0, Vec3::splat(1.0 / 3.0)),
    ];
    let q: Vec<BaryQuery> = cases
        .iter()
        .map(|(x, _)| BaryQuery { p: pix(*x), tri: 0 })
        .collect();
    let got = b
        .barycentric(&[t], VP, &q, Interpolation::Perspective)
        .unwrap();
    let aff = b.barycentric(&[t], VP, &q, Interpolation::Affine).unwrap();
    for ((g, a), (_, want)) in got.iter().zip(&aff).zip(&cases) {
        println!(
            "{}: perspective {:?} affine {:?} want {want}",
            b.describe(),
            g.b,
            a.b
        );
        assert!(
            (g.b - *want).abs().max_element() < 1e-4,
            "{:?} vs {want}",
            g.b
        );
        assert!(matches!(g.status, BaryStatus::Inside | BaryStatus::Outside));
        let uv_want = uv[0] * want.x + uv[1] * want.y + uv[2] * want.z;
        assert!((g.uv - uv_want).abs().max_element() < 1e-4);
    }
    // Depths 2, 8, 4: the affine midpoint of edge 0-1 is far from (1/2, 1/2).
    assert!((aff[3].b - Vec3::new(0.5, 0.5, 0.0)).abs().max_element() > 0.1);
    // The centroid is inside.
    assert_eq!(got[6].status, BaryStatus::Inside);
}

/// Extremes, each with its documented status.
fn extremes<B: Backend>(b: &B) {
    let good = tri_from_view(
        [
            Vec3::new(-1.0, -1.0, -3.0),
            Vec3::new(1.0, -1.0, -3.0),
            Vec3::new(0.0, 1.0, -3.0),
        ],
        [Vec2::ZERO, Vec2::X, Vec2::Y],
    );
    let center = to_pixel(good[0].clip / 3.0 + good[1].clip / 3.0 + good[2].clip / 3.0);
    let mut behind = good;
    behind[1].clip.w = -0.5;
    let mut zero_w = good;
    zero_w[2].clip.w = 0.0;
    let degenerate = [good[0], good[0], good[1]];
    let sliver = [
        good[0],
        good[1],
        Vertex {
            clip: (good[0].clip + good[1].clip) / 2.0 + Vec4::new(0.0, 1e-6, 0.0, 0.0),
            uv: Vec2::Y,
        },
    ];
    let mut nan = good;
    nan[0].clip.x = f32::NAN;
    // w = 1e-7 on every vertex (points very close to the eye): valid.
    let tiny_w = good.map(|v| Vertex {
        clip: v.clip / v.clip.w * 1e-7,
        uv: v.uv,
    });
    // Depth ratio 1e6 along the triangle.
    let deep = tri_from_view(
        [
            Vec3::new(-1e-4, -1e-4, -0.1),
            Vec3::new(1e5, -1e5, -1e5),
            Vec3::new(0.0, 1e-4, -0.1),
        ],
        [Vec2::ZERO, Vec2::X, Vec2::Y],
    );
    // The neighbour across edge 0-1 (wound the other way round, as a mesh would have it).
    let below = tri_from_view(
        [
            Vec3::new(1.0, -1.0, -3.0),
            Vec3::new(-1.0, -1.0, -3.0),
            Vec3::new(0.0, -2.0, -3.0),
        ],
        [Vec2::X, Vec2::ZERO, Vec2::Y],
    );
    let tris = [
        good, behind, zero_w, degenerate, sliver, nan, tiny_w, deep, below,
    ];
    let q = |p: Vec2, tri: u32| BaryQuery { p, tri };
    let s = good.map(|v| to_pixel(v.clip));
    let cases = [
        (q(center, 0), BaryStatus::Inside),
        (q(Vec2::new(1e7, -1e7), 0), BaryStatus::Outside),
        (q(center, 1), BaryStatus::Behind),
        (q(center, 2), BaryStatus::Behind),
        (q(center, 3), BaryStatus::Degenerate),
        (q(center, 5), BaryStatus::NonFinite),
        (q(Vec2::new(f32::NAN, 0.0), 0), BaryStatus::NonFinite),
        (q(center, 99), BaryStatus::NoTriangle),
        (q(center, 6), BaryStatus::Inside),
        // Exactly on the edge shared by triangles 0 and 8 (its midpoint in screen space): inside
        // both (weights >= 0 count as inside; a renderer's tie rule would pick one).
        (q((s[0] + s[1]) / 2.0, 0), BaryStatus::Inside),
        (q((s[0] + s[1]) / 2.0, 8), BaryStatus::Inside),
        (q(s[2], 0), BaryStatus::Inside),
    ];
    let got = b
        .barycentric(
            &tris,
            VP,
            &cases.iter().map(|c| c.0).collect::<Vec<_>>(),
            Interpolation::Perspective,
        )
        .unwrap();
    for (g, (qq, want)) in got.iter().zip(&cases) {
        println!("{}: {qq:?} -> {g:?}", b.describe());
        assert_eq!(g.status, *want, "{qq:?}");
        assert!(
            g.b.is_finite() && g.uv.is_finite(),
            "no NaN passed on: {g:?}"
        );
        if !matches!(g.status, BaryStatus::Inside | BaryStatus::Outside) {
            assert_eq!((g.b, g.uv), (Vec3::ZERO, Vec2::ZERO));
        } else {
            assert!((g.b.x + g.b.y + g.b.z - 1.0).abs() < 1e-3, "{g:?}");
        }
    }
    // The sliver and the deep triangle give finite, flagged answers (whatever they are).
    let sp = to_pixel(sliver[2].clip);
    let dp = to_pixel(deep[0].clip / 2.0 + deep[2].clip / 2.0);
    for r in b
        .barycentric(&tris, VP, &[q(sp, 4), q(dp, 7)], Interpolation::Perspective)
        .unwrap()
    {
        println!("{}: sliver/deep -> {r:?}", b.describe());
        assert!(r.b.is_finite() && r.uv.is_finite());
    }
}

on_both_backends!(known_answers, extremes);

/// The trade: the affine parameter's error along a span of depth ratio rho, in texels of a 1024
/// texture, measured against the bound (sqrt(rho) - 1) / (sqrt(rho) + 1) of the uv range
/// (derivation in the rustdoc of `texsample::barycentric`).
#[test]
fn affine_error_against_its_closed_form_bound() {
    println!("| depth ratio | max affine error (texels of 1024) | bound (texels) |");
    println!("|---:|---:|---:|");
    for rho in [1.0f32, 1.01, 1.1, 2.0, 10.0, 100.0] {
        // A triangle whose edge 0-1 runs from depth 1 to depth rho; u goes 0 -> 1 along it.
        let (z0, z1) = (-1.0f32, -rho);
        let x0 = Vec3::new(-0.5 * -z0, 0.0, z0);
        let x1 = Vec3::new(0.5 * -z1, 0.0, z1);
        let x2 = Vec3::new(0.0, 0.5, -1.0);
        let t = tri_from_view([x0, x1, x2], [Vec2::ZERO, Vec2::X, Vec2::ZERO]);
        let (s0, s1) = (to_pixel(t[0].clip), to_pixel(t[1].clip));
        let q: Vec<BaryQuery> = (0..=2000)
            .map(|k| BaryQuery {
                p: s0 + (s1 - s0) * (k as f32 / 2000.0),
                tri: 0,
            })
            .collect();
        let cpu = Cpu::new();
        let p = cpu
            .barycentric(&[t], VP, &q, Interpolation::Perspective)
            .unwrap();
        let a = cpu
            .barycentric(&[t], VP, &q, Interpolation::Affine)
            .unwrap();
        let worst = p
            .iter()
            .zip(&a)
            .map(|(p, a)| (p.uv.x - a.uv.x).abs())
            .fold(0.0f32, f32::max)
            * 1024.0;
        let r = rho.sqrt();
        let bound = (r - 1.0) / (r + 1.0) * 1024.0;
        println!("| {rho} | {worst:.3} | {bound:.3} |");
        assert!(
            worst <= bound * 1.001 + 0.01,
            "rho {rho}: {worst} > {bound}"
        );
        assert!(
            worst >= bound * 0.99 - 0.01,
            "rho {rho}: the peak {worst} should reach the bound {bound}"
        );
    }
}

/// Barycentrics -> uv -> 2D lookup, recorded into one encoder and submitted once, equals the CPU
/// doing the same two steps.
#[test]
fn chained_on_the_gpu() {
    let Some(gpu) = common::gpu() else { return };
    use wgpu::util::DeviceExt;
    use wgpu::BufferUsages as U;
    let (tris, q) = scene(100, 50_000, 3);
    let tex = common::random_texture(texsample::Format::Rgba32Float, 64, 32, 4);
    let s = Sampler::new(Filter::Linear, Wrap::Repeat);
    let dev = gpu.device();
    let verts = texsample::kernels::barycentric::GpuVertex::from_triangles(&tris);
    let qs = texsample::kernels::barycentric::GpuBaryQuery::from_queries(&q);
    let init = |c: &[u8]| {
        dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: c,
            usage: U::STORAGE,
        })
    };
    let mk = |size: u64, usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let n = q.len() as u64;
    let (vb, qb) = (
        init(bytemuck::cast_slice(&verts)),
        init(bytemuck::cast_slice(&qs)),
    );
    let (rb, ub, out, read) = (
        mk(n * 32, U::STORAGE),
        mk(n * 8, U::STORAGE),
        mk(n * 16, U::STORAGE | U::COPY_SRC),
        mk(n * 16, U::MAP_READ | U::COPY_DST),
    );
    let gt = gpu.upload_2d(&tex).unwrap();
    let mut enc = dev.create_command_encoder(&Default::default());
    gpu.record_barycentric(
        &mut enc,
        &vb,
        tris.len() as u32,
        VP,
        Interpolation::Perspective,
        &qb,
        &rb,
        &ub,
        n,
    )
    .unwrap();
    gpu.record_sample_2d(&mut enc, &gt, &s, &ub, &out, n)
        .unwrap();
    enc.copy_buffer_to_buffer(&out, 0, &read, 0, None);
    gpu.queue().submit([enc.finish()]);
    let got: Vec<f32> = bytemuck::cast_slice(&gpu.read_buffer(&read).unwrap()).to_vec();
    let cpu = Cpu::new();
    let uvs: Vec<Vec2> = cpu
        .barycentric(&tris, VP, &q, Interpolation::Perspective)
        .unwrap()
        .iter()
        .map(|r| r.uv)
        .collect();
    let want = common::flat(&cpu.sample_2d(&tex, &s, &uvs).unwrap());
    // uv differs by up to GPU_TOL (see gpu_matches_cpu): on a 64-texel axis that moves a linear
    // result by at most GPU_TOL * 64 * (largest texel step, 1).
    let (d, _) = common::max_abs_diff(&got, &want);
    println!(
        "chained lookup: max |gpu - cpu| {d:.2e} (tolerance {:.2e})",
        GPU_TOL * 64.0 * 2.0
    );
    assert!(d <= GPU_TOL * 64.0 * 2.0);
}
