//! Properties that must hold for every input, checked on generated ones (proptest; a failure is
//! shrunk to a small case and printed). Coordinates and directions come as raw f32 bit patterns
//! half of the time, so NaN, +-Inf, subnormals, -0.0 and 1e38 all turn up; textures are 1 to 7
//! texels a side in every format; every filter, wrap pair, weight precision and matrix.
//!
//! - No call panics; bad parameters are typed errors, never partial results.
//! - A lookup (1D, 2D, 3D, carving, cube) is a convex blend: every channel lies between the smallest and largest value of
//!   the texels and the border (to within 4 ulps of their magnitude), so it is never NaN when they
//!   are finite, whatever the query.
//! - The AVX2 lanes and the one-at-a-time path agree bit for bit.
//! - Bilinear lookups within |q| <= 4 stay within a stated bound of the f64 reference.
//! - Cube face coordinates and sphere-map uv lie in [0, 1]^2; a face exactly for finite,
//!   nonzero directions.
//! - Barycentrics are finite, and zeros for every status but Inside and Outside.
//! - Procedural colors are the two colors (stripes, checker), a blend of them (noise), or zero
//!   for a non-finite point.
//! - GPU = CPU where the design fixes every index and weight on every device (2D and 3D lookups
//!   without a texture matrix: fixed-point positions, no division), on generated textures, modes
//!   and raw bit-pattern queries: nearest bit for bit; linear within 16 ulps of the texels'
//!   magnitude, as a device may fuse the blend's multiply-adds (lavapipe does not: asserted bit
//!   for bit there). Stripes and checker bit for bit (exact integer decisions, no blend). (With a matrix
//!   a device may split the fma, and cube face coordinates divide, which Vulkan allows to 2.5
//!   ulp: those have stated tolerances in their own tests.)

use crate::common;

use glam::{Mat3, Vec2, Vec3, Vec4};
use proptest::prelude::*;
use texsample::prelude::*;
use texsample::{
    reference, Cpu, Filter, Format, Procedural, Sampler, Texture2d, TextureCube, Wrap,
};

/// `cases` per property (PROPTEST_CASES overrides), failures kept in
/// `tests/properties.proptest-regressions` and replayed first.
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(
                "tests/all/properties.proptest-regressions",
            ),
        )),
        ..ProptestConfig::default()
    }
}

/// An f32 that is often special: raw bits (any value at all) or a moderate finite one.
fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<u32>().prop_map(f32::from_bits),
        -3.0f32..4.0,
        -1e7f32..1e7,
        Just(-1e-9f32),
        Just(-0.0f32),
    ]
}

fn format() -> impl Strategy<Value = Format> {
    prop::sample::select(Format::ALL.to_vec())
}

fn wrap() -> impl Strategy<Value = Wrap> {
    prop::sample::select(Wrap::ALL.to_vec())
}

/// Nearest and linear: the properties below are those of convex blends, and the cubic filters'
/// weights can be negative (tests/all/cubic.rs has theirs).
fn filter() -> impl Strategy<Value = Filter> {
    prop::sample::select(Filter::HARDWARE.to_vec())
}

/// A w x h texture of `format` with texel values from the seed (floats in [-100, 100]).
fn texture(format: Format, w: u32, h: u32, seed: u64) -> Texture2d {
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = (w * h) as usize;
    match format {
        Format::Rgba8Unorm => {
            let b: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture2d::from_rgba8(w, h, &b).unwrap()
        }
        Format::Rgba8UnormSrgb => {
            let b: Vec<u8> = (0..n * 4).map(|_| rng.u8(..)).collect();
            Texture2d::from_srgba8(w, h, &b).unwrap()
        }
        Format::Rgba32Float => {
            let v: Vec<f32> = (0..n * 4).map(|_| rng.f32() * 200.0 - 100.0).collect();
            Texture2d::from_rgba32f_flat(w, h, &v).unwrap()
        }
        Format::R32Float => {
            let v: Vec<f32> = (0..n).map(|_| rng.f32() * 200.0 - 100.0).collect();
            Texture2d::from_r32f(w, h, &v).unwrap()
        }
        Format::R8Unorm => {
            let b: Vec<u8> = (0..n).map(|_| rng.u8(..)).collect();
            Texture2d::from_r8(w, h, &b).unwrap()
        }
        Format::Rgba16Float => {
            let v: Vec<Vec4> = (0..n)
                .map(|_| Vec4::from_array([0; 4].map(|_| rng.f32() * 200.0 - 100.0)))
                .collect();
            Texture2d::from_rgba16f(w, h, &v).unwrap()
        }
    }
}

/// Per channel, the least and greatest of the texels (one-channel textures: red only).
fn hull(texels: impl Iterator<Item = Vec4>) -> (Vec4, Vec4) {
    texels.fold(
        (Vec4::splat(f32::MAX), Vec4::splat(f32::MIN)),
        |(lo, hi), t| (lo.min(t), hi.max(t)),
    )
}

fn texels_of(t: &Texture2d) -> impl Iterator<Item = Vec4> + '_ {
    (0..t.height()).flat_map(move |y| (0..t.width()).map(move |x| t.texel(x, y).unwrap()))
}

/// `v` within [lo, hi] per channel, to 4 ulps of the larger magnitude (the blend's rounding).
fn within(v: Vec4, lo: Vec4, hi: Vec4) -> bool {
    (0..4).all(|c| {
        let slack = 4.0 * f32::EPSILON * lo[c].abs().max(hi[c].abs()).max(1.0);
        v[c] >= lo[c] - slack && v[c] <= hi[c] + slack
    })
}

/// GPU against CPU: nearest bit for bit; linear within 16 ulps of `scale` (the largest texel or
/// border magnitude), for a device that fuses the blend's multiply-adds, but bit for bit on
/// lavapipe, which does not (so CI holds that too). Prints the first miss.
fn close(g: &texsample::Gpu, cpu: &[f32], gpu: &[f32], filter: Filter, scale: f32) -> bool {
    let fuses = !g.adapter().name.contains("llvmpipe");
    let tol = if filter == Filter::Nearest || !fuses {
        0.0
    } else {
        16.0 * f32::EPSILON * scale.max(1.0)
    };
    for (i, (a, b)) in cpu.iter().zip(gpu).enumerate() {
        let same = a.to_bits() == b.to_bits() || (a - b).abs() <= tol;
        if !same {
            eprintln!("value {i}: cpu {a:e}, gpu {b:e}, tolerance {tol:e}");
            return false;
        }
    }
    cpu.len() == gpu.len()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[derive(Debug, Clone)]
struct Case2d {
    format: Format,
    w: u32,
    h: u32,
    seed: u64,
    filter: Filter,
    wrap_u: Wrap,
    wrap_v: Wrap,
    bits: u32,
    matrix: Option<[f32; 6]>,
    border: [f32; 4],
    queries: Vec<(f32, f32)>,
}

fn case2d() -> impl Strategy<Value = Case2d> {
    (
        (format(), 1u32..8, 1u32..8, any::<u64>()),
        (
            filter(),
            wrap(),
            wrap(),
            prop::sample::select(vec![1u32, 8, 24]),
        ),
        prop::option::of(prop::array::uniform6(-8.0f32..8.0)),
        prop::array::uniform4(-2.0f32..2.0),
        prop::collection::vec((coord(), coord()), 1..80),
    )
        .prop_map(
            |((format, w, h, seed), (filter, wrap_u, wrap_v, bits), matrix, border, queries)| {
                Case2d {
                    format,
                    w,
                    h,
                    seed,
                    filter,
                    wrap_u,
                    wrap_v,
                    bits,
                    matrix,
                    border,
                    queries,
                }
            },
        )
}

impl Case2d {
    fn sampler(&self) -> Sampler {
        let mut s = Sampler::new(self.filter, self.wrap_u)
            .with_wrap_v(self.wrap_v)
            .with_weight_bits(self.bits)
            .with_border(Vec4::from_array(self.border));
        if let Some(m) = self.matrix {
            s = s.with_matrix(Mat3::from_cols(
                Vec3::new(m[0], m[1], 0.0),
                Vec3::new(m[2], m[3], 0.0),
                Vec3::new(m[4], m[5], 1.0),
            ));
        }
        s
    }
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn lookup_2d_is_a_convex_blend_and_lanes_equal_scalar(c in case2d()) {
        let tex = texture(c.format, c.w, c.h, c.seed);
        let s = c.sampler();
        let q: Vec<Vec2> = c.queries.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let ch = c.format.channels();
        let mut a = vec![0.0f32; q.len() * ch];
        let mut b = vec![0.0f32; q.len() * ch];
        Cpu::new().sample_2d_into(&tex, &s, &q, &mut a).unwrap();
        Cpu::new().without_simd().sample_2d_into(&tex, &s, &q, &mut b).unwrap();
        prop_assert_eq!(bits(&a), bits(&b));
        let (mut lo, mut hi) = hull(texels_of(&tex));
        let border = Vec4::from_array(c.border);
        (lo, hi) = (lo.min(border), hi.max(border));
        for (i, o) in a.chunks_exact(ch).enumerate() {
            let v = if ch == 4 { Vec4::from_slice(o) } else { Vec4::new(o[0], lo.y, lo.z, lo.w) };
            prop_assert!(within(v, lo, hi), "query {:?} gave {v} outside [{lo}, {hi}]", q[i]);
        }
    }

    #[test]
    fn bilinear_2d_stays_within_its_bound_of_f64(
        (format, w, h, seed) in (format(), 1u32..8, 1u32..8, any::<u64>()),
        (wrap_u, wrap_v) in (wrap(), wrap()),
        q in prop::collection::vec((-4.0f32..4.0, -4.0f32..4.0), 1..80),
    ) {
        let tex = texture(format, w, h, seed);
        let s = Sampler::new(Filter::Linear, wrap_u).with_wrap_v(wrap_v);
        let q: Vec<Vec2> = q.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
        let got = Cpu::new().sample_2d(&tex, &s, &q).unwrap();
        let (lo, hi) = hull(texels_of(&tex));
        let range = (hi - lo).max_element().max(hi.abs().max_element()).max(1.0) as f64;
        // Positions: 29-bit fixed point (n 2^-29 texel), weights to 2^-24, the blend's three
        // roundings of values up to `range`: well inside 2e-6 of the range for n <= 7.
        let bound = 2e-6 * range;
        for (g, p) in got.iter().zip(&q) {
            let want = reference::sample_2d(&tex, &s, *p);
            // One-channel results are red only (their g, b, a are the fixed 0, 0, 1).
            let d = (g.as_dvec4() - want).abs();
            let e = if format.channels() == 1 { d.x } else { d.max_element() };
            prop_assert!(e <= bound, "{format:?} {w}x{h} {wrap_u:?}/{wrap_v:?} at {p}: |cpu - f64| = {e:e} > {bound:e}");
        }
    }

    #[test]
    fn lookup_1d_is_a_convex_blend_and_lanes_equal_scalar(
        (format, w, seed) in (format(), 1u32..12, any::<u64>()),
        (filter, wrap, weight_bits) in (filter(), wrap(), prop::sample::select(vec![1u32, 8, 24])),
        u in prop::collection::vec(coord(), 1..100),
    ) {
        let t2 = texture(format, w, 1, seed);
        let (mut lo, mut hi) = hull(texels_of(&t2));
        let tex = texsample::Texture1d::from_bytes(w, format, t2.as_bytes()).unwrap();
        let border = Vec4::new(-5.0, 5.0, 0.25, 1.0);
        (lo, hi) = (lo.min(border), hi.max(border));
        let s = Sampler::new(filter, wrap).with_weight_bits(weight_bits).with_border(border);
        let a = Cpu::new().sample_1d(&tex, &s, &u).unwrap();
        let b = Cpu::new().without_simd().sample_1d(&tex, &s, &u).unwrap();
        let flat = |v: &[Vec4]| -> Vec<f32> { v.iter().flat_map(|c| c.to_array()).collect() };
        prop_assert_eq!(bits(&flat(&a)), bits(&flat(&b)));
        for (v, x) in a.iter().zip(&u) {
            let v = if format.channels() == 1 { Vec4::new(v.x, lo.y, lo.z, lo.w) } else { *v };
            prop_assert!(within(v, lo, hi), "u = {x} gave {v} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn cube_lookup_is_a_convex_blend_and_lanes_equal_scalar(
        (format, n, seed) in (format(), 1u32..6, any::<u64>()),
        (filter, seamless) in (filter(), any::<bool>()),
        d in prop::collection::vec((coord(), coord(), coord()), 1..80),
    ) {
        let faces: [Texture2d; 6] = std::array::from_fn(|i| texture(format, n, n, seed.wrapping_add(i as u64)));
        let (mut lo, mut hi) = hull(faces.iter().flat_map(texels_of));
        let cube = TextureCube::from_faces(faces).unwrap();
        let none = Vec4::new(-7.0, 7.0, 0.5, 1.0);
        (lo, hi) = (lo.min(none), hi.max(none));
        let d: Vec<Vec3> = d.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        let a = Cpu::new().sample_cube(&cube, filter, seamless, none, &d).unwrap();
        let b = Cpu::new().without_simd().sample_cube(&cube, filter, seamless, none, &d).unwrap();
        let flat = |v: &[Vec4]| -> Vec<f32> { v.iter().flat_map(|c| c.to_array()).collect() };
        prop_assert_eq!(bits(&flat(&a)), bits(&flat(&b)));
        for (v, dir) in a.iter().zip(&d) {
            prop_assert!(within(*v, lo, hi), "direction {dir} gave {v} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn lookup_3d_and_carving_are_convex_blends_and_lanes_equal_scalar(
        (format, w, h, d, seed) in (format(), 1u32..5, 1u32..5, 1u32..5, any::<u64>()),
        (filter, wraps, weight_bits) in (filter(), prop::array::uniform3(wrap()), prop::sample::select(vec![1u32, 8, 24])),
        matrix in prop::option::of(prop::array::uniform12(-8.0f32..8.0)),
        carve in prop::option::of((prop::array::uniform3(-5.0f32..5.0), prop::array::uniform3(0.0f32..3.0))),
        q in prop::collection::vec((coord(), coord(), coord()), 1..60),
    ) {
        use texsample::{Bounds, Sampler3d, Texture3d};
        let slices: Vec<Texture2d> = (0..d).map(|k| texture(format, w, h, seed.wrapping_add(k as u64))).collect();
        let (mut lo, mut hi) = hull(slices.iter().flat_map(texels_of));
        let vol = Texture3d::from_slices(&slices).unwrap();
        let border = Vec4::new(3.0, -3.0, 0.0, 1.0);
        (lo, hi) = (lo.min(border), hi.max(border));
        let mut s = Sampler3d::new(filter, wraps[0])
            .with_wrap(1, wraps[1])
            .with_wrap(2, wraps[2])
            .with_weight_bits(weight_bits)
            .with_border(border);
        if let Some(m) = matrix {
            s = s.with_matrix(glam::Mat4::from_cols(
                Vec4::new(m[0], m[1], m[2], 0.0),
                Vec4::new(m[3], m[4], m[5], 0.0),
                Vec4::new(m[6], m[7], m[8], 0.0),
                Vec4::new(m[9], m[10], m[11], 1.0),
            ));
        }
        let q: Vec<Vec3> = q.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        let (a, b) = match carve {
            None => (
                Cpu::new().sample_3d(&vol, &s, &q).unwrap(),
                Cpu::new().without_simd().sample_3d(&vol, &s, &q).unwrap(),
            ),
            Some((min, size)) => {
                let (min, max) = (Vec3::from_array(min), Vec3::from_array(min) + Vec3::from_array(size));
                let bounds = Bounds::new(min, max);
                match Cpu::new().carve(&vol, &s, bounds, &q) {
                    // A box whose size's reciprocal is not a normal f32 is refused, typed.
                    Err(e) => {
                        prop_assert!(matches!(e, texsample::Error::BadBounds(_)), "{e}");
                        return Ok(());
                    }
                    Ok(a) => (a, Cpu::new().without_simd().carve(&vol, &s, bounds, &q).unwrap()),
                }
            }
        };
        let flat = |v: &[Vec4]| -> Vec<f32> { v.iter().flat_map(|c| c.to_array()).collect() };
        prop_assert_eq!(bits(&flat(&a)), bits(&flat(&b)));
        for (v, p) in a.iter().zip(&q) {
            let v = if format.channels() == 1 { Vec4::new(v.x, lo.y, lo.z, lo.w) } else { *v };
            prop_assert!(within(v, lo, hi), "query {p} gave {v} outside [{lo}, {hi}]");
        }
    }

    #[test]
    fn barycentrics_are_finite_and_zero_unless_inside_or_outside(
        verts in prop::collection::vec(prop::array::uniform4(coord()), 3..10),
        q in prop::collection::vec((coord(), coord(), 0u32..4), 1..60),
        perspective in any::<bool>(),
    ) {
        use texsample::{BaryQuery, BaryStatus, Interpolation, Vertex, Viewport};
        let tris: Vec<[Vertex; 3]> = verts
            .chunks_exact(3)
            .map(|t| std::array::from_fn(|k| Vertex { clip: Vec4::from_array(t[k]), uv: Vec2::new(k as f32, 1.0) }))
            .collect();
        let queries: Vec<BaryQuery> = q.iter().map(|&(x, y, tri)| BaryQuery { p: Vec2::new(x, y), tri }).collect();
        let interp = if perspective { Interpolation::Perspective } else { Interpolation::Affine };
        let r = Cpu::new().barycentric(&tris, Viewport { width: 640.0, height: 480.0 }, &queries, interp).unwrap();
        for (r, q) in r.iter().zip(&queries) {
            prop_assert!(r.b.is_finite() && r.uv.is_finite(), "{q:?} gave {r:?}");
            if !matches!(r.status, BaryStatus::Inside | BaryStatus::Outside) {
                prop_assert!(r.b == Vec3::ZERO && r.uv == Vec2::ZERO, "{q:?} gave {r:?}");
            }
            if q.tri as usize >= tris.len() {
                prop_assert_eq!(r.status, BaryStatus::NoTriangle);
            }
        }
    }

    #[test]
    fn procedural_colors_are_the_two_colors_or_a_blend(
        omega in prop_oneof![any::<u32>().prop_map(f32::from_bits), 1e-3f32..1e4],
        kind in 0u32..3,
        p in prop::collection::vec((coord(), coord(), coord()), 1..60),
    ) {
        let (bright, dark) = (Vec4::new(1.0, 0.5, 0.25, 1.0), Vec4::new(-1.0, 0.0, 2.0, 0.5));
        let proc = match kind {
            0 => Procedural::stripes(omega, texsample::Along::X),
            1 => Procedural::checker(omega),
            _ => Procedural::noise(omega, 7),
        }
        .with_colors(bright, dark);
        let pts: Vec<Vec3> = p.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        match Cpu::new().procedural(&proc, &pts) {
            Err(e) => {
                // Only a bad frequency is refused (not finite, zero or subnormal).
                prop_assert!(!omega.is_normal(), "{omega:e} refused: {e}");
                prop_assert!(matches!(e, texsample::Error::BadProcedural(_)));
            }
            Ok(out) => {
                prop_assert!(omega.is_normal());
                let (lo, hi) = (bright.min(dark), bright.max(dark));
                for (c, x) in out.iter().zip(&pts) {
                    if !x.is_finite() {
                        prop_assert_eq!(*c, Vec4::ZERO);
                    } else if kind < 2 {
                        prop_assert!(*c == bright || *c == dark, "{x} gave {c}");
                    } else {
                        prop_assert!(within(*c, lo, hi), "{x} gave {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn face_and_sphere_coordinates_stay_in_the_unit_square(
        d in prop::collection::vec((coord(), coord(), coord()), 1..80),
        v in prop::collection::vec((coord(), coord(), coord()), 80),
    ) {
        let d: Vec<Vec3> = d.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        let v: Vec<Vec3> = v[..d.len()].iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
        let unit = |p: Vec2| (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y);
        for (c, dir) in Cpu::new().cube_coords(&d).unwrap().iter().zip(&d) {
            prop_assert!(unit(Vec2::new(c.s, c.t)), "{dir} gave {c:?}");
            // A face exactly when the direction is finite and not zero (after the flush).
            let flushed = dir.to_array().map(|x| if x.is_subnormal() { 0.0 } else { x });
            let some = dir.is_finite() && flushed != [0.0; 3];
            prop_assert_eq!(c.face.is_some(), some, "{} gave {:?}", dir, c);
        }
        for views in [None, Some(&v[..])] {
            for (uv, n) in Cpu::new().sphere_uv(&d, views).unwrap().iter().zip(&d) {
                prop_assert!(unit(*uv), "{n} gave {uv}");
            }
        }
    }

    #[test]
    fn texture_constructors_check_their_sizes(w in 0u32..6, h in 0u32..6, len in 0usize..150) {
        let v = vec![0.5f32; len];
        match Texture2d::from_rgba32f_flat(w, h, &v) {
            Ok(t) => prop_assert!(w > 0 && h > 0 && len == (w * h * 4) as usize && t.width() == w),
            Err(texsample::Error::ZeroSize { .. }) => prop_assert!(w == 0 || h == 0),
            Err(texsample::Error::DataLength { .. }) => prop_assert!(w > 0 && h > 0 && len != (w * h * 4) as usize),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
        let b = vec![7u8; len];
        let r = Texture2d::from_rgba8(w, h, &b);
        prop_assert_eq!(r.is_ok(), w > 0 && h > 0 && len == (w * h * 4) as usize);
    }
}

proptest! {
    // Each case compiles at most a few pipelines on a first use; 64 cases keep lavapipe quick.
    #![proptest_config(config(64))]

    #[test]
    fn gpu_matches_cpu_in_2d_without_a_matrix(c in case2d()) {
        let Some(g) = common::gpu() else { return Ok(()) };
        let tex = texture(c.format, c.w, c.h, c.seed);
        let mut s = c.sampler();
        s.matrix = None;
        let q: Vec<Vec2> = c.queries.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let ch = c.format.channels();
        let mut a = vec![0.0f32; q.len() * ch];
        let mut b = vec![0.0f32; q.len() * ch];
        Cpu::new().sample_2d_into(&tex, &s, &q, &mut a).unwrap();
        g.sample_2d_into(&g.upload_2d(&tex).unwrap(), &s, &q, &mut b).unwrap();
        let (lo, hi) = hull(texels_of(&tex));
        let scale = lo.abs().max(hi.abs()).max_element().max(c.border.iter().fold(1.0f32, |m, x| m.max(x.abs())));
        prop_assert!(close(g, &a, &b, c.filter, scale), "{:?}", c);
    }

    #[test]
    fn gpu_matches_cpu_in_3d_without_a_matrix(
        (format, w, h, d, seed) in (format(), 1u32..5, 1u32..5, 1u32..5, any::<u64>()),
        (filter, wraps, weight_bits) in (filter(), prop::array::uniform3(wrap()), prop::sample::select(vec![1u32, 8, 24])),
        q in prop::collection::vec((coord(), coord(), coord()), 1..60),
    ) {
        use texsample::{Sampler3d, Texture3d};
        let Some(g) = common::gpu() else { return Ok(()) };
        let slices: Vec<Texture2d> = (0..d).map(|k| texture(format, w, h, seed.wrapping_add(k as u64))).collect();
        let vol = Texture3d::from_slices(&slices).unwrap();
        let s = Sampler3d::new(filter, wraps[0])
            .with_wrap(1, wraps[1])
            .with_wrap(2, wraps[2])
            .with_weight_bits(weight_bits)
            .with_border(Vec4::new(3.0, -3.0, 0.0, 1.0));
        let q: Vec<Vec3> = q.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        let a = Cpu::new().sample_3d(&vol, &s, &q).unwrap();
        let b = g.sample_3d(&g.upload_3d(&vol).unwrap(), &s, &q).unwrap();
        let flat = |v: &[Vec4]| -> Vec<f32> { v.iter().flat_map(|c| c.to_array()).collect() };
        let (lo, hi) = hull(slices.iter().flat_map(texels_of));
        let scale = lo.abs().max(hi.abs()).max_element().max(3.0);
        prop_assert!(close(g, &flat(&a), &flat(&b), filter, scale));
    }

    #[test]
    fn gpu_equals_cpu_bit_for_bit_for_stripes_and_checker(
        omega in prop_oneof![any::<u32>().prop_map(f32::from_bits), 1e-3f32..1e4],
        checker in any::<bool>(),
        axis in 0usize..3,
        p in prop::collection::vec((coord(), coord(), coord()), 1..60),
    ) {
        let Some(g) = common::gpu() else { return Ok(()) };
        prop_assume!(omega.is_normal());
        let along = [texsample::Along::X, texsample::Along::Y, texsample::Along::Z][axis];
        let proc = if checker { Procedural::checker(omega) } else { Procedural::stripes(omega, along) };
        let pts: Vec<Vec3> = p.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
        let a = Cpu::new().procedural(&proc, &pts).unwrap();
        let b = g.procedural(&proc, &pts).unwrap();
        prop_assert_eq!(a, b);
    }
}
