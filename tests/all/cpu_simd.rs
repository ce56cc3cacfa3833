//! The CPU's vector lanes (AVX2: src/cpu/lanes.rs, AVX-512: src/cpu/lanes512.rs, used by the
//! twins) against its one-query-at-a-time path: bit-identical results for every format, filter,
//! wrap pair, matrix and weight precision, on inputs that include every special value. (On a CPU
//! without a path, that side runs the next narrower one and the test says so.)

use crate::common;

use common::*;
use glam::{Mat3, Vec2, Vec4};
use texsample::cpu::Lanes;
use texsample::prelude::*;
use texsample::{Cpu, Filter, Format, Sampler, Wrap};

fn queries() -> Vec<Vec2> {
    let specials = [
        0.0,
        -0.0,
        1e-40,
        -1e-40,
        -1e-9,
        1e-9,
        0.5,
        1.0,
        -1.0,
        1.0 - f32::EPSILON / 2.0,
        2.0,
        -2.0,
        1e4 + 0.37,
        -1e6 - 0.8125,
        8388607.5,
        1e30,
        -3e38,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    let mut q = random_queries(100_003, -3.0, 4.0, 21); // not a multiple of 8
    let mut rng = fastrand::Rng::with_seed(22);
    for _ in 0..20_000 {
        let a = specials[rng.usize(..specials.len())];
        let b = if rng.bool() {
            specials[rng.usize(..specials.len())]
        } else {
            rng.f32()
        };
        q.push(if rng.bool() {
            Vec2::new(a, b)
        } else {
            Vec2::new(b, a)
        });
    }
    q
}

/// The 2D lookup on each path: AVX-512 (sixteen lanes), AVX2 (eight) and scalar.
fn paths_2d() -> [(&'static str, Cpu); 3] {
    [
        ("avx512", Cpu::new().with_lanes_at_most(Lanes::Avx512)),
        ("avx2", Cpu::new().with_lanes_at_most(Lanes::Avx2)),
        ("scalar", Cpu::new().without_simd()),
    ]
}

fn say_paths() {
    println!(
        "on this CPU: avx512 path {:?}, avx2 path {:?}",
        Lanes::Avx512.widest(),
        Lanes::Avx2.widest()
    );
}

/// Queries (of 16 results each) whose bits differ between two outputs.
fn differing(a: &[f32], b: &[f32], per_query: usize) -> usize {
    a.chunks(per_query)
        .zip(b.chunks(per_query))
        .filter(|(x, y)| {
            x.iter()
                .zip(y.iter())
                .any(|(x, y)| x.to_bits() != y.to_bits())
        })
        .count()
}

#[test]
fn vector_lanes_of_the_2d_lookup_equal_the_scalar_path_bit_for_bit() {
    say_paths();
    let q = queries();
    let paths = paths_2d();
    let matrix = Mat3::from_scale_angle_translation(Vec2::new(1.3, 0.7), 0.4, Vec2::new(0.1, -0.2));
    let mut cases = 0;
    for format in Format::ALL {
        for (w, h) in [(61, 37), (1, 1), (1024, 3)] {
            let tex = random_texture(format, w, h, 5);
            for filter in Filter::HARDWARE {
                for wu in Wrap::ALL {
                    for wv in Wrap::ALL {
                        for (m, bits) in [(None, 24), (Some(matrix), 24), (None, 8)] {
                            let mut s = Sampler::new(filter, wu)
                                .with_wrap_v(wv)
                                .with_weight_bits(bits);
                            s.border = Vec4::new(0.1, 0.2, 0.3, 0.4);
                            s.matrix = m;
                            let ch = format.channels();
                            let run = |cpu: &Cpu| {
                                let mut out = vec![0.0f32; q.len() * ch];
                                cpu.sample_2d_into(&tex, &s, &q, &mut out).unwrap();
                                out
                            };
                            let scalar = run(&paths[2].1);
                            for (name, cpu) in &paths[..2] {
                                let diff = differing(&run(cpu), &scalar, ch);
                                assert_eq!(
                                    diff,
                                    0,
                                    "{name}: {} {w}x{h} {s:?}: {diff} queries differ",
                                    format.name()
                                );
                            }
                            cases += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "{cases} sampler/texture cases x {} queries: avx512, avx2 and scalar identical",
        q.len()
    );
}

/// Outputs of 8 MiB and more take streaming stores on the AVX-512 path, from the first 64-byte
/// aligned result on (the ones before it through the scalar path): bit-identical too, at every
/// offset of the output from a 64-byte boundary, one- and four-channel.
#[test]
fn large_and_misaligned_outputs_of_the_2d_lookup_equal_the_scalar_path() {
    say_paths();
    let n = (1 << 21) + 13; // 8 MiB of one-channel results
    let mut q = random_queries(n, -0.7, 1.9, 31);
    q[77] = Vec2::new(f32::NAN, 0.5);
    let paths = paths_2d();
    let mut cases = 0;
    for format in [
        Format::Rgba32Float,
        Format::Rgba8Unorm,
        Format::R32Float,
        Format::R8Unorm,
    ] {
        let tex = random_texture(format, 300, 200, 6);
        let ch = format.channels();
        for (filter, wrap) in [
            (Filter::Linear, Wrap::Repeat),
            (Filter::Nearest, Wrap::Clamp),
        ] {
            let s = Sampler::new(filter, wrap);
            let mut buf = vec![0.0f32; (n + 16) * ch + 16];
            let mut want = vec![0.0f32; n * ch];
            paths[2].1.sample_2d_into(&tex, &s, &q, &mut want).unwrap();
            for offset in [0usize, 1, 3, 4, 7] {
                let at = buf.as_ptr() as usize;
                // Start `offset` floats past a 64-byte boundary (4-channel results stay 16-byte
                // aligned only for offsets of 4; the others take plain stores).
                let start = ((64 - at % 64) % 64) / 4 + offset;
                let out = &mut buf[start..start + n * ch];
                for (name, cpu) in &paths[..2] {
                    out.fill(-1.0);
                    cpu.sample_2d_into(&tex, &s, &q, out).unwrap();
                    let diff = differing(out, &want, ch);
                    assert_eq!(
                        diff,
                        0,
                        "{name} {} {s:?} offset {offset}: {diff} differ",
                        format.name()
                    );
                }
                cases += 1;
            }
        }
    }
    println!("{cases} cases x {n} queries: identical on every path");
}

#[test]
fn avx2_lanes_of_the_3d_lookup_equal_the_scalar_path_bit_for_bit() {
    use glam::{Mat4, Vec3};
    use texsample::{Bounds, Sampler3d, Texture3d};
    let q2 = queries();
    // Three coordinates from the 2D set's pairs, shifted so that every special value meets
    // every axis; 120,003 queries (not a multiple of 8).
    let q: Vec<Vec3> = (0..q2.len())
        .map(|i| Vec3::new(q2[i].x, q2[i].y, q2[(i * 7 + 3) % q2.len()].x))
        .collect();
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    let m = Mat4::from_rotation_y(0.4) * Mat4::from_scale(Vec3::new(1.7, 0.6, 2.2));
    let bounds = Bounds::new(Vec3::new(-1.5, 0.25, 3.0), Vec3::new(2.5, 0.25, 9.0)); // flat y
    let mut cases = 0;
    for format in Format::ALL {
        let t = random_texture(format, 7, 5 * 3, 9);
        let v = Texture3d::from_bytes(7, 5, 3, format, t.as_bytes()).unwrap();
        for filter in Filter::HARDWARE {
            for wrap in Wrap::ALL {
                for (matrix, carve) in [(false, false), (true, false), (false, true)] {
                    let mut s = Sampler3d::new(filter, wrap)
                        .with_wrap(1, Wrap::Mirror)
                        .with_border(Vec4::new(0.1, f32::NAN, 3.0, -1.0));
                    if matrix {
                        s = s.with_matrix(m);
                    }
                    let (a, b) = if carve {
                        (
                            lanes.carve(&v, &s, bounds, &q).unwrap(),
                            scalar.carve(&v, &s, bounds, &q).unwrap(),
                        )
                    } else {
                        (
                            lanes.sample_3d(&v, &s, &q).unwrap(),
                            scalar.sample_3d(&v, &s, &q).unwrap(),
                        )
                    };
                    let differ = a
                        .iter()
                        .zip(&b)
                        .filter(|(x, y)| {
                            x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits)
                        })
                        .count();
                    assert_eq!(
                        differ, 0,
                        "{format:?} {filter:?} {wrap:?} matrix {matrix} carve {carve}"
                    );
                    cases += 1;
                }
            }
        }
    }
    println!(
        "3D: {cases} cases x {} queries: AVX2 lanes and scalar path bit-identical",
        q.len()
    );
}

#[test]
fn avx2_lanes_of_the_1d_lookup_equal_the_scalar_path_bit_for_bit() {
    use texsample::Texture1d;
    let q: Vec<f32> = queries().iter().flat_map(|p| [p.x, p.y]).collect(); // 240,006
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    for format in Format::ALL {
        let t = random_texture(format, 13, 1, 4);
        let r = Texture1d::from_bytes(13, format, t.as_bytes()).unwrap();
        for filter in Filter::HARDWARE {
            for wrap in Wrap::ALL {
                for bits in [24, 8] {
                    let s = Sampler::new(filter, wrap)
                        .with_weight_bits(bits)
                        .with_border(Vec4::new(0.1, f32::NAN, 3.0, -1.0));
                    let (a, b) = (
                        lanes.sample_1d(&r, &s, &q).unwrap(),
                        scalar.sample_1d(&r, &s, &q).unwrap(),
                    );
                    let differ = a
                        .iter()
                        .zip(&b)
                        .filter(|(x, y)| {
                            x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits)
                        })
                        .count();
                    assert_eq!(differ, 0, "{format:?} {filter:?} {wrap:?} bits {bits}");
                }
            }
        }
    }
    println!(
        "1D: 48 cases x {} queries: AVX2 lanes and scalar path bit-identical",
        q.len()
    );
}

#[test]
fn avx2_lanes_of_the_procedurals_equal_the_scalar_path_bit_for_bit() {
    use glam::Vec3;
    use texsample::{Along, Procedural};
    let q2 = queries();
    let mut rng = fastrand::Rng::with_seed(77);
    // The 2D set's specials on every axis, plus log-uniform magnitudes from 1e-30 to 1e30 and
    // random bit patterns: every exponent the exact products meet.
    let mut q: Vec<Vec3> = (0..q2.len())
        .map(|i| Vec3::new(q2[i].x, q2[i].y, q2[(i * 7 + 3) % q2.len()].x))
        .collect();
    for _ in 0..60_000 {
        let mag = 10f32.powf(rng.f32() * 60.0 - 30.0);
        q.push(Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * mag);
        q.push(Vec3::new(
            f32::from_bits(rng.u32(..)),
            f32::from_bits(rng.u32(..)),
            f32::from_bits(rng.u32(..)),
        ));
    }
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    let procs = [
        Procedural::stripes(1.0, Along::X),
        Procedural::stripes(-37.5, Along::Y),
        Procedural::stripes(3.1e-20, Along::Z),
        Procedural::stripes(6.02e23, Along::X),
        Procedural::stripes(0.7, Along::Direction(Vec3::new(0.3, -2.0, 1e-3))),
        Procedural::checker(1.0),
        Procedural::checker(0.37),
        Procedural::checker(7.9e4),
        Procedural::checker(1e-30),
        Procedural::noise(1.0, 0),
        Procedural::noise(8.0, 12345),
        Procedural::noise(3e-5, 7)
            .with_colors(Vec4::new(1.0, 0.5, 0.0, 1.0), Vec4::new(0.0, 0.2, 0.9, 0.5)),
    ];
    for p in procs {
        let (a, b) = (
            lanes.procedural(&p, &q).unwrap(),
            scalar.procedural(&p, &q).unwrap(),
        );
        let differ = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits))
            .count();
        assert_eq!(differ, 0, "{p:?}");
        assert!(a.iter().any(|c| *c != a[0]), "vacuous: {p:?}");
    }
    println!(
        "procedurals: 12 cases x {} points: AVX2 lanes and scalar path bit-identical",
        q.len()
    );
}

#[test]
fn avx2_lanes_of_the_cube_lookup_equal_the_scalar_path_bit_for_bit() {
    use texsample::TextureCube;
    // Corners, edges, axes and their ulp neighbours, random lengths 1e-30..1e30, then the
    // special values on every component (zero, subnormal, NaN, Inf): 120,003 directions.
    let mut d = common::cube_directions(100_003);
    let specials = [
        0.0,
        -0.0,
        1e-40,
        -1e-40,
        f32::NAN,
        f32::INFINITY,
        -3e38,
        1.0,
        -1.0,
    ];
    let mut rng = fastrand::Rng::with_seed(31);
    for _ in 0..20_000 {
        let mut v = d[rng.usize(..d.len())];
        v[rng.usize(..3)] = specials[rng.usize(..specials.len())];
        d.push(v);
    }
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    let none = Vec4::new(f32::NAN, -1.0, 2.0, 0.5);
    let mut cases = 0;
    for format in Format::ALL {
        for n in [1, 2, 5, 16] {
            let cube = TextureCube::from_faces(std::array::from_fn(|i| {
                random_texture(format, n, n, 40 + i as u64)
            }))
            .unwrap();
            for (filter, seamless) in [
                (Filter::Nearest, false),
                (Filter::Linear, false),
                (Filter::Linear, true),
            ] {
                let a = lanes
                    .sample_cube(&cube, filter, seamless, none, &d)
                    .unwrap();
                let b = scalar
                    .sample_cube(&cube, filter, seamless, none, &d)
                    .unwrap();
                let differ = a
                    .iter()
                    .zip(&b)
                    .filter(|(x, y)| {
                        x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits)
                    })
                    .count();
                assert_eq!(
                    differ, 0,
                    "{format:?} {n}x{n} {filter:?} seamless {seamless}"
                );
                let distinct = a.iter().filter(|c| **c != a[0]).count();
                assert!(n == 1 || distinct > d.len() / 2, "vacuous comparison");
                cases += 1;
            }
        }
    }
    println!(
        "cube: {cases} cases x {} directions: AVX2 lanes and scalar path bit-identical",
        d.len()
    );
}

#[test]
fn avx2_lanes_of_the_sphere_map_equal_the_scalar_path_bit_for_bit() {
    use glam::Vec3;
    // Normals and views from the cube set (corners, edges, axes and their ulp neighbours, lengths
    // 1e-30..1e30), with special values on every component, and views next to the singular
    // reflection r = (0, 0, -1) (normal +X, view -Z, nudged).
    let mut n = common::cube_directions(100_003);
    let specials = [0.0, -0.0, 1e-40, f32::NAN, f32::INFINITY, -3e38, 1.0, -1.0];
    let mut rng = fastrand::Rng::with_seed(41);
    for _ in 0..20_000 {
        let mut v = n[rng.usize(..n.len())];
        v[rng.usize(..3)] = specials[rng.usize(..specials.len())];
        n.push(v);
    }
    let mut v: Vec<Vec3> = n.iter().rev().copied().collect();
    for k in 0..1000 {
        n[k] = Vec3::X;
        v[k] = Vec3::new(0.0, k as f32 * 1e-7, -1.0);
    }
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    let uv_bits = |u: &[Vec2]| -> Vec<[u32; 2]> {
        u.iter().map(|p| [p.x.to_bits(), p.y.to_bits()]).collect()
    };
    for views in [None, Some(&v[..])] {
        let a = lanes.sphere_uv(&n, views).unwrap();
        let b = scalar.sphere_uv(&n, views).unwrap();
        assert_eq!(uv_bits(&a), uv_bits(&b), "views {}", views.is_some());
        assert!(
            a.iter().filter(|p| **p != a[0]).count() > n.len() / 2,
            "vacuous"
        );
        let tex = random_texture(Format::Rgba32Float, 9, 7, 3);
        let fa = lanes
            .sphere_lookup(&tex, Filter::Linear, &n, views)
            .unwrap();
        let fb = scalar
            .sphere_lookup(&tex, Filter::Linear, &n, views)
            .unwrap();
        assert!(fa
            .iter()
            .zip(&fb)
            .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits)));
    }
    println!("sphere map: 2 forms x {} normals: AVX2 lanes and scalar path bit-identical (uv and lookup)", n.len());
}

/// Soundness of the run-time dispatch: every `target_feature` that a function under `src/cpu/`
/// enables is one that `lanes::has_avx2` (or, for the AVX-512 features, `lanes512::has_avx512`)
/// checks before any such path runs, and the functions that enable AVX-512 features are named
/// `*_avx512` (they run only where `Lanes::widest` gave `Avx512`). A feature enabled but not
/// checked would let the compiler use instructions the CPU may lack (undefined behaviour).
#[test]
fn every_enabled_target_feature_is_checked_at_run_time() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cpu");
    let avx2 = texsample::cpu::lanes::CHECKED_FEATURES;
    let avx512 = texsample::cpu::lanes512::CHECKED_FEATURES;
    let (mut sites, mut wide, mut wrong) = (0, 0, Vec::new());
    // Every .rs file below src/cpu, sub-folders (src/cpu/sample2d/) included.
    let mut files = Vec::new();
    let mut dirs = vec![dir];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    for path in files {
        let src = std::fs::read_to_string(&path).unwrap();
        for (at, _) in src.match_indices("target_feature(") {
            let rest = &src[at + "target_feature(".len()..];
            let open = rest.find('"').unwrap();
            assert!(
                rest[..open].split_whitespace().collect::<String>() == "enable=",
                "{}: unexpected target_feature form {:?}",
                path.display(),
                &rest[..open]
            );
            let rest = &rest[open + 1..];
            let list = &rest[..rest.find('"').unwrap()];
            let after = &rest[rest.find(" fn ").unwrap() + 4..];
            let name = &after[..after.find(['<', '(']).unwrap()];
            sites += 1;
            let mut uses_512 = false;
            for f in list.split(',').map(str::trim) {
                if avx512.contains(&f) {
                    uses_512 = true;
                } else if !avx2.contains(&f) {
                    wrong.push(format!("{}: {name}: {f} is never checked", path.display()));
                }
            }
            if uses_512 {
                wide += 1;
                if !name.ends_with("_avx512") {
                    wrong.push(format!(
                        "{}: {name} enables AVX-512 but is not *_avx512",
                        path.display()
                    ));
                }
            }
        }
    }
    println!("{sites} target_feature sites under src/cpu ({wide} with AVX-512), checked features {avx2:?} + {avx512:?}");
    assert!(
        sites >= 10,
        "found only {sites} sites: has the layout moved?"
    );
    assert!(wrong.is_empty(), "{wrong:?}");
}
