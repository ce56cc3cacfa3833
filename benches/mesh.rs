//! Meshes in scenes: the BVH's ray throughput (`src/scene/bvh.rs`) against testing every
//! triangle, on a UV sphere of 2 x 512 x 256 triangles, a 64 x 32 one, and PyVista's globe
//! (980 triangles; when `bash scenes/assets/fetch.sh` has run), rays from a camera at distance
//! 3 through a 256 x 256 grid over the sphere's disc (coherent) and from random points towards
//! random points (incoherent); one thread and all threads. And what a mesh costs a render: the
//! earth scene's globe as the mesh against the analytic sphere, the whole render (rays,
//! barycentric kernel, lookups, shading) timed alike.
//!
//! `cargo bench --bench mesh`; writes `bench-results/mesh.md`.

mod common;

use glam::DVec3;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use texsample::scene::{Mesh, Scene};
use texsample::{AnyBackend, Cpu};

/// A UV sphere as OBJ text (positions, vt, vn; `nu x nv` quads).
fn uv_sphere(nu: usize, nv: usize) -> String {
    let mut s = String::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let (ph, th) = (
                std::f64::consts::TAU * i as f64 / nu as f64,
                std::f64::consts::PI * j as f64 / nv as f64,
            );
            let p = DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            let (u, v) = (i as f64 / nu as f64, 1.0 - j as f64 / nv as f64);
            writeln!(
                s,
                "v {} {} {}\nvt {u} {v}\nvn {} {} {}",
                p.x, p.y, p.z, p.x, p.y, p.z
            )
            .unwrap();
        }
    }
    for j in 0..nv {
        for i in 0..nu {
            let k = |i: usize, j: usize| j * (nu + 1) + i + 1;
            let c = [k(i, j), k(i, j + 1), k(i + 1, j + 1), k(i + 1, j)];
            writeln!(
                s,
                "f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2} {3}/{3}/{3}",
                c[0], c[1], c[2], c[3]
            )
            .unwrap();
        }
    }
    s
}

/// Rays a second of `cast` over `rays`, the best of 3 runs.
fn rate(
    rays: &[(DVec3, DVec3)],
    threads: bool,
    cast: &(dyn Fn(DVec3, DVec3) -> bool + Sync),
) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut hits = 0;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        hits = if threads {
            rays.par_iter().filter(|(o, d)| cast(*o, *d)).count()
        } else {
            rays.iter().filter(|(o, d)| cast(*o, *d)).count()
        };
        best = best.min(t.elapsed().as_secs_f64());
    }
    (rays.len() as f64 / best, hits)
}

fn main() {
    let dir = std::env::temp_dir().join(format!("texsample-bench-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut meshes: Vec<(String, Mesh)> = Vec::new();
    for (nu, nv) in [(512, 256), (64, 32)] {
        let p = dir.join(format!("sphere{nu}.obj"));
        std::fs::write(&p, uv_sphere(nu, nv)).unwrap();
        meshes.push((format!("UV sphere {nu} x {nv}"), Mesh::load(&p).unwrap()));
    }
    let globe = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/globe.obj");
    if globe.exists() {
        meshes.push(("PyVista globe".into(), Mesh::load(&globe).unwrap()));
    }
    let n = 256;
    let coherent: Vec<(DVec3, DVec3)> = (0..n * n)
        .map(|i| {
            let (x, y) = (
                (i % n) as f64 / n as f64 * 2.2 - 1.1,
                (i / n) as f64 / n as f64 * 2.2 - 1.1,
            );
            let o = DVec3::new(0.0, 0.0, -3.0);
            (o, (DVec3::new(x, y, 0.0) - o).normalize())
        })
        .collect();
    let mut rng = fastrand::Rng::with_seed(3);
    let mut r = || DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5);
    let incoherent: Vec<(DVec3, DVec3)> = (0..n * n)
        .map(|_| {
            let o = r() * 6.0;
            (o, (r() * 1.5 - o).normalize())
        })
        .collect();
    let cpu = common::cpu_name();
    let threads = rayon::current_num_threads();
    let mut md = format!(
        "# Meshes: BVH ray throughput\n\n`cargo bench --bench mesh` on {cpu}, {threads} threads. \
         Rays a second (millions), the best of 3 runs over 65,536 rays; nearest hit with its \
         distance (`Mesh::nearest`, f64). Brute force tests every triangle (one thread, a \
         quarter of the rays at the largest mesh).\n\n\
         | mesh | triangles | rays | hits | BVH 1 thread | BVH {threads} threads | brute force 1 thread | BVH / brute force |\n\
         |---|---:|---|---:|---:|---:|---:|---:|\n"
    );
    for (name, m) in &meshes {
        for (kind, rays) in [("coherent", &coherent), ("incoherent", &incoherent)] {
            let bvh = |o, d| m.nearest(o, d).is_some();
            let (one, hits) = rate(rays, false, &bvh);
            let (all, _) = rate(rays, true, &bvh);
            let take = if m.triangles() > 100_000 {
                rays.len() / 64
            } else {
                rays.len()
            };
            let (brute, _) = rate(&rays[..take], false, &|o, d| {
                m.nearest_brute_force(o, d).is_some()
            });
            writeln!(
                md,
                "| {name} | {} | {kind} | {hits} | {:.2} | {:.2} | {:.4} | {:.0}x |",
                m.triangles(),
                one / 1e6,
                all / 1e6,
                brute / 1e6,
                one / brute
            )
            .unwrap();
            println!(
                "{name} {kind}: BVH {:.2} Mrays/s (1 thread), {:.2} ({threads}), brute force {:.4}",
                one / 1e6,
                all / 1e6,
                brute / 1e6
            );
        }
    }
    let earth = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/earth.toml");
    if globe.exists() {
        let text = std::fs::read_to_string(&earth).unwrap();
        let analytic = text.replace(
            "shape = \"mesh\"\npath = \"assets/globe.obj\"",
            "shape = \"sphere\"\nradius = 1.0",
        );
        let b = AnyBackend::Cpu(Cpu::new());
        let dir = earth.parent().unwrap();
        let time = |t: &str| {
            let s = Scene::from_toml(t, dir).unwrap();
            s.render(&b).unwrap();
            (0..5)
                .map(|_| {
                    let t = std::time::Instant::now();
                    s.render(&b).unwrap();
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min)
        };
        let (mesh_s, sphere_s) = (time(&text), time(&analytic));
        writeln!(
            md,
            "\nThe earth scene (480 x 270, 1 sample a pixel, CPU backend), the whole render \
             (rays, the barycentric kernel, lookups, shading), the best of 5: globe as the mesh \
             {:.1} ms, as the analytic sphere {:.1} ms ({:.2}x).",
            mesh_s * 1e3,
            sphere_s * 1e3,
            mesh_s / sphere_s
        )
        .unwrap();
    }
    md.push_str(
        "\nWhy our own BVH and not the `bvh` crate: that one builds on nalgebra (a dependency \
         larger to compile than our 200 lines) and the scene traces in f64, so that footprints \
         and the reference agree; `tests/all/mesh.rs` holds ours equal to brute force on 10^5 \
         rays.\n",
    );
    std::fs::write(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("bench-results/mesh.md"),
        &md,
    )
    .unwrap();
    print!("{md}");
    std::fs::remove_dir_all(&dir).ok();
}
