//! The CPU's AVX2 lanes (src/cpu/simd.rs) against its one-query-at-a-time path: bit-identical
//! results for every format, filter, wrap pair, matrix and weight precision, on inputs that
//! include every special value. (On a CPU without AVX2 both sides run the scalar path and the
//! test says so.)

mod common;

use common::*;
use glam::{Mat3, Vec2, Vec4};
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

#[test]
fn avx2_lanes_equal_the_scalar_path_bit_for_bit() {
    let avx2 = cfg!(target_arch = "x86_64") && {
        #[cfg(target_arch = "x86_64")]
        {
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    };
    println!("AVX2 + FMA on this CPU: {avx2}");
    let q = queries();
    let (lanes, scalar) = (Cpu::new(), Cpu::new().without_simd());
    let matrix = Mat3::from_scale_angle_translation(Vec2::new(1.3, 0.7), 0.4, Vec2::new(0.1, -0.2));
    let mut cases = 0;
    for format in Format::ALL {
        for (w, h) in [(61, 37), (1, 1), (1024, 3)] {
            let tex = random_texture(format, w, h, 5);
            for filter in Filter::ALL {
                for wu in Wrap::ALL {
                    for wv in Wrap::ALL {
                        for (m, bits) in [(None, 24), (Some(matrix), 24), (None, 8)] {
                            let mut s = Sampler::new(filter, wu)
                                .with_wrap_v(wv)
                                .with_weight_bits(bits);
                            s.border = Vec4::new(0.1, 0.2, 0.3, 0.4);
                            s.matrix = m;
                            let a = lanes.sample_2d(&tex, &s, &q).unwrap();
                            let b = scalar.sample_2d(&tex, &s, &q).unwrap();
                            let diff = a
                                .iter()
                                .zip(&b)
                                .filter(|(x, y)| {
                                    x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits)
                                })
                                .count();
                            assert_eq!(
                                diff,
                                0,
                                "{} {w}x{h} {s:?}: {diff} queries differ",
                                format.name()
                            );
                            cases += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "{cases} sampler/texture cases x {} queries: identical",
        q.len()
    );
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
        for filter in Filter::ALL {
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
        for filter in Filter::ALL {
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
/// enables is one that `lanes::has_avx2` checks before any AVX2 path runs. A feature enabled but
/// not checked would let the compiler use instructions the CPU may lack (undefined behaviour).
#[test]
fn every_enabled_target_feature_is_checked_at_run_time() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cpu");
    let checked = texsample::cpu::lanes::CHECKED_FEATURES;
    let (mut sites, mut unchecked) = (0, Vec::new());
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let src = std::fs::read_to_string(&path).unwrap();
        for (at, _) in src.match_indices("target_feature(enable = \"") {
            let rest = &src[at + "target_feature(enable = \"".len()..];
            let list = &rest[..rest.find('"').unwrap()];
            sites += 1;
            for f in list.split(',') {
                if !checked.contains(&f.trim()) {
                    unchecked.push(format!("{}: {f}", path.display()));
                }
            }
        }
    }
    println!("{sites} target_feature sites under src/cpu, checked features {checked:?}");
    assert!(
        sites >= 10,
        "found only {sites} sites: has the layout moved?"
    );
    assert!(
        unchecked.is_empty(),
        "enabled but never checked: {unchecked:?}"
    );
}
