//! Cube-map lookups (nearest, bilinear within the face, seamless), mirrors and sphere lookups:
//! GPU vs CPU, CPU vs the f64 reference, known answers, the GPU-resident form, and the CPU's
//! fused two-step calls.

use crate::common;

use glam::Vec3;
use texsample::prelude::*;
use texsample::{reference, Backend, Cpu};

fn faces(format: texsample::Format, n: u32, seed: u64) -> texsample::TextureCube {
    texsample::TextureCube::from_faces(std::array::from_fn(|i| {
        common::random_texture(format, n, n, seed + i as u64)
    }))
    .unwrap()
}

/// Cube lookups, GPU vs CPU: the face is the same everywhere; s and t may differ by 2.4e-7
/// (`ST_TOL` in tests/all/cube_face.rs), which moves a texel position by size * 2.4e-7 texel: on 32-texel faces that is
/// 7.7e-6 texel, so linear results (texels in [0, 1]) differ by at most that plus the blend's
/// 2e-6, and nearest ones only within 1e-5 texel of a texel boundary.
#[test]
fn cube_lookup_gpu_matches_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let dirs = common::cube_directions(1 << 20);
    for format in texsample::Format::ALL {
        let cube = faces(format, 32, 7);
        let g = gpu.upload_cube(&cube).unwrap();
        for (filter, seamless) in [
            (texsample::Filter::Nearest, false),
            (texsample::Filter::Linear, false),
            (texsample::Filter::Linear, true),
        ] {
            let none = glam::Vec4::new(9.0, 9.0, 9.0, 9.0);
            let a = Cpu::new()
                .sample_cube(&cube, filter, seamless, none, &dirs)
                .unwrap();
            let b = gpu.sample_cube(&g, filter, seamless, none, &dirs).unwrap();
            let (mut worst, mut differing) = (0.0f32, 0usize);
            for (x, y) in a.iter().zip(&b) {
                let d = (*x - *y).abs().max_element();
                worst = worst.max(d);
                differing += (d > 0.0) as usize;
            }
            println!(
                "cube {} {:?} seamless {seamless}: max |gpu - cpu| {worst:.2e}, differing {differing} of {}",
                format.name(),
                filter,
                dirs.len()
            );
            match filter {
                texsample::Filter::Nearest => assert!(differing <= dirs.len() / 10_000),
                _ => assert!(worst <= 1e-5), // linear (cube lookups have no cubic filter)
            }
            assert!(a.iter().any(|c| *c != a[0]), "vacuous comparison");
        }
    }
}

/// Each face one color: every direction reads its face's color; the corner (1, 1, 1) reads the
/// +Z face's texel (n-1, 0) with nearest; the zero vector reads `none`; faces that do not match
/// are a typed error.
fn cube_lookup_known<B: Backend>(b: &B) {
    let n = 4;
    let faces: [texsample::Texture2d; 6] = std::array::from_fn(|i| {
        let v: Vec<f32> = (0..n * n).map(|k| i as f32 * 100.0 + k as f32).collect();
        texsample::Texture2d::from_r32f(n, n, &v).unwrap()
    });
    let cube = texsample::TextureCube::from_faces(faces.clone()).unwrap();
    let c = b.upload_cube(&cube).unwrap();
    let none = glam::Vec4::splat(-1.0);
    let d = [
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        -Vec3::Y,
        Vec3::Z,
        -Vec3::Z,
        Vec3::ONE,
        Vec3::ZERO,
    ];
    let got = b
        .sample_cube(&c, texsample::Filter::Nearest, false, none, &d)
        .unwrap();
    // Face centers: s = t = 0.5 -> texel (2, 2) = 10 in a 4x4 face.
    for (i, g) in got[..6].iter().enumerate() {
        assert_eq!(g.x, i as f32 * 100.0 + 10.0, "face {i}");
    }
    assert_eq!(got[6].x, 400.0 + (n - 1) as f32); // +Z, s = 1, t = 0: texel (3, 0)
    assert_eq!(got[7], none);
    let mut bad = faces.clone();
    bad[3] = texsample::Texture2d::from_r32f(4, 2, &[0.0; 8]).unwrap();
    assert!(matches!(
        texsample::TextureCube::from_faces(bad),
        Err(texsample::Error::BadTexture(_))
    ));
    let mut bad = faces;
    bad[5] = texsample::Texture2d::from_r32f(8, 8, &[0.0; 64]).unwrap();
    let e = texsample::TextureCube::from_faces(bad).unwrap_err();
    assert!(e.to_string().contains("one size and format"), "{e}");
}

/// Seamless filtering on faces of one color each (face i holds i + 1): on the +X/+Z edge the
/// footprint is half +Z, half +X; at the corner (1, 1, 1) the +Z texel, the +X and +Y
/// neighbours and the missing fourth (their average) give the mean of the three faces. Without
/// seamless both read +Z alone. Just inside either face, values are close on both sides.
fn seamless_known<B: Backend>(b: &B) {
    let faces: [texsample::Texture2d; 6] = std::array::from_fn(|i| {
        texsample::Texture2d::from_r32f(8, 8, &[i as f32 + 1.0; 64]).unwrap()
    });
    let cube = b
        .upload_cube(&texsample::TextureCube::from_faces(faces).unwrap())
        .unwrap();
    let lin = texsample::Filter::Linear;
    let d = [
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.3, 1.0001),
        Vec3::new(1.0001, 0.3, 1.0),
    ];
    let s = b
        .sample_cube(&cube, lin, true, glam::Vec4::ZERO, &d)
        .unwrap();
    let p = b
        .sample_cube(&cube, lin, false, glam::Vec4::ZERO, &d)
        .unwrap();
    println!(
        "{}: seamless {:?} plain {:?}",
        b.describe(),
        s.iter().map(|c| c.x).collect::<Vec<_>>(),
        p.iter().map(|c| c.x).collect::<Vec<_>>()
    );
    let (px, py, pz) = (1.0f32, 3.0, 5.0);
    assert!((s[0].x - (pz + px) / 2.0).abs() < 1e-5, "{}", s[0].x);
    assert!((s[1].x - (px + py + pz) / 3.0).abs() < 1e-5, "{}", s[1].x);
    assert_eq!((p[0].x, p[1].x), (pz, pz));
    assert!(
        (s[2].x - s[3].x).abs() < 0.05,
        "continuous across the edge: {} vs {}",
        s[2].x,
        s[3].x
    );
    assert!(
        (p[2].x - p[3].x).abs() > 3.0,
        "without seamless the edge jumps: {} vs {}",
        p[2].x,
        p[3].x
    );
}

/// Mirror objects: a normal facing the viewer reflects the view back (the view's opposite face);
/// a normal at 45 degrees turns it by 90; a zero normal reflects nothing. The lit-sphere and
/// mirror-ball lookups go through the sphere map.
fn mirrors<B: Backend>(b: &B) {
    let faces: [texsample::Texture2d; 6] = std::array::from_fn(|i| {
        texsample::Texture2d::from_r32f(4, 4, &[i as f32 + 1.0; 16]).unwrap()
    });
    let cube = b
        .upload_cube(&texsample::TextureCube::from_faces(faces).unwrap())
        .unwrap();
    let v = -Vec3::Z; // looking down -z
    let n = [Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::ZERO];
    let got = b
        .mirror_cube(
            &cube,
            texsample::Filter::Nearest,
            false,
            glam::Vec4::ZERO,
            &n,
            &[v, v, v],
        )
        .unwrap();
    // Reflected: +Z (face 4 -> 5.0); +X (face 0 -> 1.0); unreflected -Z (face 5 -> 6.0).
    assert_eq!((got[0].x, got[1].x, got[2].x), (5.0, 1.0, 6.0), "{got:?}");
    assert!(b
        .mirror_cube(
            &cube,
            texsample::Filter::Nearest,
            false,
            glam::Vec4::ZERO,
            &n,
            &[v]
        )
        .is_err());
    // A 2x2 sphere map: the ball's center reads texel (1, 1) with nearest.
    let tex = b
        .upload_2d(&texsample::Texture2d::from_r32f(2, 2, &[1.0, 2.0, 3.0, 4.0]).unwrap())
        .unwrap();
    let lit = b
        .sphere_lookup(&tex, texsample::Filter::Nearest, &[Vec3::Z], None)
        .unwrap();
    let ball = b
        .sphere_lookup(&tex, texsample::Filter::Nearest, &[Vec3::Z], Some(&[v]))
        .unwrap();
    assert_eq!((lit[0].x, ball[0].x), (4.0, 4.0));
}

on_both_backends!(cube_lookup_known, seamless_known, mirrors);

/// Cube lookups, CPU vs the f64 reference (`reference::sample_cube`), every format, face sizes
/// 1, 5 and 32, nearest, bilinear and seamless, over corner/edge/axis directions, their ulp
/// neighbours and random ones (1e-30..1e30 long) plus NaN/Inf/zero. The CPU's s, t are within
/// ST_REF = 1.2e-7 of f64 (one rounding of the quotient, one of the sum; 4.5e-8 measured above)
/// and fixed point floors them to 2^-29, so a texel position is off by at most
/// n (1.2e-7 + 2^-29) texel; a bilinear result moves by at most that per weight times the
/// largest texel step (texels in [0, 1]), plus the f32 blend's rounding (1e-6 allowed):
/// bound 2 n (1.2e-7 + 2^-29) + 1e-6. Nearest picks may differ only where the f64 position lies
/// within n (1.2e-7 + 2^-29) of a texel boundary; each differing pick is checked to be one.
#[test]
fn cube_lookup_cpu_matches_f64() {
    use texsample::{Filter, Format};
    let mut dirs = common::cube_directions(200_000);
    dirs.extend([
        Vec3::ZERO,
        Vec3::new(f32::NAN, 1.0, 0.0),
        Vec3::new(0.0, f32::INFINITY, 1.0),
        Vec3::new(1e-40, -1e-40, 0.0),
    ]);
    let none = glam::Vec4::new(0.25, 0.5, 0.75, 1.0);
    let cpu = Cpu::new();
    for format in Format::ALL {
        for n in [1u32, 5, 32] {
            let cube = faces(format, n, 11);
            let pos_tol = n as f64 * (1.2e-7 + 2f64.powi(-29));
            for (filter, seamless) in [
                (Filter::Nearest, false),
                (Filter::Linear, false),
                (Filter::Linear, true),
            ] {
                let got = cpu
                    .sample_cube(&cube, filter, seamless, none, &dirs)
                    .unwrap();
                let (mut worst, mut differing) = (0.0f64, 0usize);
                for (g, d) in got.iter().zip(&dirs) {
                    let want = reference::sample_cube(&cube, filter, seamless, none, *d);
                    let e = (g.as_dvec4() - want).abs().max_element();
                    // (rgba8 texels unpack to k * f32(1/255), within 3e-8 of k/255: not a pick.)
                    if filter == Filter::Nearest && e > 1e-7 {
                        // Allowed only next to a texel boundary.
                        let (_, s, t) = reference::cube_face(*d);
                        let near = |c: f64| {
                            let p = c * n as f64;
                            (p - p.round()).abs() <= pos_tol
                        };
                        assert!(
                            near(s) || near(t),
                            "{format:?} {n} nearest: {d:?} picks another texel away from a boundary"
                        );
                        differing += 1;
                    } else {
                        worst = worst.max(e);
                    }
                }
                let bound = 2.0 * pos_tol + 1e-6;
                println!(
                    "cube {} {n}x{n} {filter:?} seamless {seamless}: max |cpu - f64| {worst:.2e} (bound {bound:.1e}), nearest picks differing {differing} of {}",
                    format.name(),
                    dirs.len()
                );
                assert!(worst <= bound, "{format:?} {n} {filter:?} {seamless}");
                assert!(differing <= dirs.len() / 1000);
            }
        }
    }
}

/// A cube lookup recorded on caller buffers (`Gpu::record_sample_cube`), two modes in one
/// submission: equal to the CPU within the one-shot test's tolerance (1e-5, see
/// `cube_lookup_gpu_matches_cpu`); a result buffer too small for the count is a typed error.
#[test]
fn gpu_resident_cube_lookup() {
    use texsample::Filter;
    use wgpu::util::DeviceExt;
    let Some(g) = common::gpu() else { return };
    let cube = faces(texsample::Format::Rgba8Unorm, 16, 3);
    let t = g.upload_cube(&cube).unwrap();
    let dirs = common::cube_directions(50_000);
    let padded: Vec<[f32; 4]> = dirs.iter().map(|d| d.extend(0.0).to_array()).collect();
    let dev = g.device();
    use wgpu::BufferUsages as U;
    let db = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&padded),
        usage: U::STORAGE,
    });
    let n = dirs.len() as u64;
    let mk = |size, usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let none = glam::Vec4::splat(-1.0);
    let modes = [(Filter::Nearest, false), (Filter::Linear, true)];
    let results: Vec<_> = modes
        .iter()
        .map(|_| mk(n * 16, U::STORAGE | U::COPY_SRC))
        .collect();
    let reads: Vec<_> = modes
        .iter()
        .map(|_| mk(n * 16, U::MAP_READ | U::COPY_DST))
        .collect();
    let mut enc = dev.create_command_encoder(&Default::default());
    for ((filter, seamless), r) in modes.iter().zip(&results) {
        g.record_sample_cube(&mut enc, &t, *filter, *seamless, none, &db, r, n)
            .unwrap();
    }
    for (r, read) in results.iter().zip(&reads) {
        enc.copy_buffer_to_buffer(r, 0, read, 0, n * 16);
    }
    g.queue().submit([enc.finish()]);
    for ((filter, seamless), read) in modes.iter().zip(&reads) {
        let w = g.read_buffer(read).unwrap();
        let got: Vec<glam::Vec4> = bytemuck::cast_slice::<u32, f32>(&w)
            .chunks(4)
            .map(glam::Vec4::from_slice)
            .collect();
        let want = Cpu::new()
            .sample_cube(&cube, *filter, *seamless, none, &dirs)
            .unwrap();
        let worst = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (*a - *b).abs().max_element())
            .fold(0.0f32, f32::max);
        println!("recorded cube lookup {filter:?} seamless {seamless}: max |gpu - cpu| {worst:.2e} over {n} directions (tolerance 1e-5)");
        assert!(worst <= 1e-5);
        assert!(want.iter().any(|c| *c != want[0]), "vacuous comparison");
    }
    let small = mk(64, U::STORAGE);
    let mut enc = dev.create_command_encoder(&Default::default());
    let e = g
        .record_sample_cube(&mut enc, &t, Filter::Linear, false, none, &db, &small, n)
        .unwrap_err();
    assert!(e.to_string().contains("bytes for 50000 queries"), "{e}");
}

/// The CPU fuses the two-step calls (each task reflects or computes uv into a local buffer and
/// looks up at once): the results equal the two steps done one after the other, bit for bit,
/// for every mode and format, over a count that is no multiple of the task size.
#[test]
fn cpu_fused_two_step_calls_equal_their_steps() {
    use texsample::{Filter, Format, Sampler, Wrap};
    let mut rng = fastrand::Rng::with_seed(77);
    let mut v3 = |k: usize| -> Vec<Vec3> {
        let mut v: Vec<Vec3> = (0..k)
            .map(|_| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 2.0 - Vec3::ONE)
            .collect();
        v[3] = Vec3::ZERO;
        v[5] = Vec3::new(f32::NAN, 0.0, 1.0);
        v[6] = Vec3::new(1e-40, -1e-39, 0.5);
        v[7] = Vec3::new(-0.0, 1e-40, -1e-38);
        v[8] = Vec3::new(1e30, -3e38, 1.0);
        v
    };
    let (normals, views) = (v3(10_007), v3(10_007));
    let cpu = Cpu::new();
    let bits = |v: &[glam::Vec4]| -> Vec<[u32; 4]> {
        v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
    };
    let none = glam::Vec4::new(0.1, 0.2, 0.3, 0.4);
    for format in Format::ALL {
        let cube = faces(format, 8, 5);
        let r: Vec<Vec3> = normals
            .iter()
            .zip(&views)
            .map(|(n, v)| texsample::cpu::common::reflect_dir(*n, *v))
            .collect();
        for (filter, seamless) in [
            (Filter::Nearest, false),
            (Filter::Linear, false),
            (Filter::Linear, true),
        ] {
            let fused = cpu
                .mirror_cube(&cube, filter, seamless, none, &normals, &views)
                .unwrap();
            let steps = cpu.sample_cube(&cube, filter, seamless, none, &r).unwrap();
            assert_eq!(
                bits(&fused),
                bits(&steps),
                "mirror_cube {format:?} {filter:?} {seamless}"
            );
        }
        let tex = common::random_texture(format, 16, 16, 6);
        for filter in Filter::HARDWARE {
            for v in [None, Some(&views[..])] {
                let fused = cpu.sphere_lookup(&tex, filter, &normals, v).unwrap();
                let uv = cpu.sphere_uv(&normals, v).unwrap();
                let steps = cpu
                    .sample_2d(&tex, &Sampler::new(filter, Wrap::Clamp), &uv)
                    .unwrap();
                assert_eq!(
                    bits(&fused),
                    bits(&steps),
                    "sphere_lookup {format:?} {filter:?} views {}",
                    v.is_some()
                );
            }
        }
    }
    // The `_into` forms want one output per query: anything else is a typed error.
    let cube = faces(Format::Rgba32Float, 4, 1);
    let tex = common::random_texture(Format::Rgba32Float, 4, 4, 2);
    let mut short = vec![glam::Vec4::ZERO; normals.len() - 1];
    let e = cpu
        .mirror_cube_into(
            &cube,
            Filter::Linear,
            true,
            none,
            &normals,
            &views,
            &mut short,
        )
        .unwrap_err();
    assert!(matches!(e, texsample::Error::OutputLength { .. }), "{e}");
    let e = cpu
        .sphere_lookup_into(&tex, Filter::Linear, &normals, None, &mut short)
        .unwrap_err();
    assert!(matches!(e, texsample::Error::OutputLength { .. }), "{e}");
    println!("mirror_cube and sphere_lookup on the CPU: fused = two steps, bit for bit ({} queries x 3 formats)", normals.len());
}
