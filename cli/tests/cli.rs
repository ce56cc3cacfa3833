//! The `texsample` command line, run as a user would.

#[path = "../../tests/all/common/mod.rs"]
mod common;

use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use std::process::Command;
use texsample::prelude::*;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("texsample-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_npy<T: npyz::Serialize + npyz::AutoSerialize + Copy>(
    path: &Path,
    shape: &[u64],
    data: &[T],
) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(shape)
        .writer(f)
        .begin_nd()
        .unwrap();
    w.extend(data.iter().copied()).unwrap();
    w.finish().unwrap();
}

fn read_npy(path: &Path) -> (Vec<u64>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec().unwrap())
}

fn texsample(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_texsample"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `texsample sample --texture T --queries Q --out O EXTRA...`
fn sample(texture: &str, queries: &str, out: &str, extra: &[&str]) -> (bool, String, String) {
    let mut args = vec![
        "sample",
        "--texture",
        texture,
        "--queries",
        queries,
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    texsample(&args)
}

/// `texsample backward --texture T --queries Q --grad-out G --out-texture DT EXTRA...`
fn backward(
    texture: &Path,
    queries: &Path,
    grads: &Path,
    out: &Path,
    extra: &[&str],
) -> (bool, String, String) {
    let p = |p: &Path| p.to_str().unwrap().to_string();
    let (t, q, g, o) = (p(texture), p(queries), p(grads), p(out));
    let mut args = vec![
        "backward",
        "--texture",
        &t,
        "--queries",
        &q,
        "--grad-out",
        &g,
        "--out-texture",
        &o,
    ];
    args.extend_from_slice(extra);
    texsample(&args)
}

fn queries(d: &Path, n: usize) -> (PathBuf, Vec<f32>) {
    let q: Vec<f32> = common::random_queries(n, -1.0, 2.0, 3)
        .iter()
        .flat_map(|p| p.to_array())
        .collect();
    let path = d.join("q.npy");
    write_npy(&path, &[n as u64, 2], &q);
    (path, q)
}

#[test]
fn sample_npy_texture_matches_the_library() {
    let d = dir("npy");
    let (h, w) = (5u64, 7u64);
    let tex: Vec<f32> = (0..h * w * 4).map(|i| (i as f32 * 0.37).sin()).collect();
    write_npy(&d.join("tex.npy"), &[h, w, 4], &tex);
    let (qp, q) = queries(&d, 1000);
    let out = d.join("out.npy");
    let (ok, _, err) = sample(
        d.join("tex.npy").to_str().unwrap(),
        qp.to_str().unwrap(),
        out.to_str().unwrap(),
        &[
            "--filter",
            "linear",
            "--wrap-u",
            "mirror",
            "--wrap-v",
            "border",
            "--border",
            "0.5,0,0,1",
            "--backend",
            "cpu",
        ],
    );
    println!("{err}");
    assert!(ok, "{err}");
    assert!(
        err.contains("backend: cpu")
            && err.contains("N = 1000")
            && err.contains("sampling:")
            && err.contains("total:"),
        "{err}"
    );
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, [1000, 4]);

    let t = texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &tex).unwrap();
    let s = texsample::Sampler::new(texsample::Filter::Linear, texsample::Wrap::Mirror)
        .with_wrap_v(texsample::Wrap::Border)
        .with_border(glam::Vec4::new(0.5, 0.0, 0.0, 1.0));
    let qv: Vec<glam::Vec2> = q.chunks(2).map(glam::Vec2::from_slice).collect();
    let want = common::flat(&texsample::Cpu::new().sample_2d(&t, &s, &qv).unwrap());
    assert_eq!(got, want);
}

/// `--filter catmull-rom` (and the other cubic names) and `--out-derivatives`: the library's
/// bits, (N, 4) values and (N, 8) derivatives (d/du of the 4 channels, then d/dv); a cubic
/// filter where it is refused (1D) and derivatives of a 3D lookup are one-line errors.
#[test]
fn cubic_filters_and_derivatives_from_the_command_line() {
    use texsample::prelude::*;
    let d = dir("cubic");
    let (h, w) = (6u64, 9u64);
    let tex: Vec<f32> = (0..h * w * 4).map(|i| (i as f32 * 0.61).cos()).collect();
    write_npy(&d.join("tex.npy"), &[h, w, 4], &tex);
    let (qp, q) = queries(&d, 1000);
    let t = texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &tex).unwrap();
    let qv: Vec<glam::Vec2> = q.chunks(2).map(glam::Vec2::from_slice).collect();
    for filter in texsample::Filter::CUBIC {
        let (out, der) = (d.join("out.npy"), d.join("der.npy"));
        let (ok, _, err) = sample(
            d.join("tex.npy").to_str().unwrap(),
            qp.to_str().unwrap(),
            out.to_str().unwrap(),
            &[
                "--filter",
                filter.name(),
                "--wrap",
                "mirror",
                "--out-derivatives",
                der.to_str().unwrap(),
                "--backend",
                "cpu",
            ],
        );
        assert!(ok, "{err}");
        let s = texsample::Sampler::new(filter, texsample::Wrap::Mirror);
        let cpu = texsample::Cpu::new();
        let (shape, got) = read_npy(&out);
        assert_eq!(shape, [1000, 4]);
        assert_eq!(got, common::flat(&cpu.sample_2d(&t, &s, &qv).unwrap()));
        let (shape, got) = read_npy(&der);
        assert_eq!(shape, [1000, 8]);
        let mut want = vec![0.0; 8000];
        cpu.derivatives_2d_into(&t, &s, &qv, &mut want).unwrap();
        assert_eq!(got, want, "{filter:?}");
    }
    write_npy(&d.join("t1.npy"), &[4, 1], &[0.0f32, 1.0, 2.0, 3.0]);
    write_npy(&d.join("q1.npy"), &[2, 1], &[0.25f32, 0.5]);
    let (ok, _, err) = sample(
        d.join("t1.npy").to_str().unwrap(),
        d.join("q1.npy").to_str().unwrap(),
        d.join("o1.npy").to_str().unwrap(),
        &["--filter", "catmull-rom", "--backend", "cpu"],
    );
    assert!(
        !ok && err.trim().lines().count() == 1 && err.contains("nearest or linear"),
        "{err}"
    );
    let (ok, _, err) = sample(
        d.join("t1.npy").to_str().unwrap(),
        d.join("q1.npy").to_str().unwrap(),
        d.join("o1.npy").to_str().unwrap(),
        &[
            "--out-derivatives",
            d.join("d1.npy").to_str().unwrap(),
            "--backend",
            "cpu",
        ],
    );
    assert!(!ok && err.contains("--out-derivatives is for 2D"), "{err}");
}

#[test]
fn sample_png_and_single_channel() {
    let d = dir("png");
    let img = image::RgbaImage::from_fn(4, 3, |x, y| {
        image::Rgba([x as u8 * 60, y as u8 * 80, 7, 255])
    });
    img.save(d.join("t.png")).unwrap();
    let (qp, _) = queries(&d, 64);
    let out = d.join("o.npy");
    let (ok, _, err) = sample(
        d.join("t.png").to_str().unwrap(),
        qp.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--filter", "nearest", "--wrap", "clamp"],
    );
    assert!(ok, "{err}");
    assert_eq!(read_npy(&out).0, [64, 4]);
    // (H, W, 1) uint8 -> one channel out.
    write_npy(&d.join("g.npy"), &[3, 2, 1], &[0u8, 51, 102, 153, 204, 255]);
    let (ok, _, err) = sample(
        d.join("g.npy").to_str().unwrap(),
        qp.to_str().unwrap(),
        out.to_str().unwrap(),
        &[],
    );
    assert!(ok, "{err}");
    let (shape, v) = read_npy(&out);
    assert_eq!(shape, [64, 1]);
    assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
    // A color PNG is sRGB by default (texel (1, 2) = bytes 60, 160, 7: decoded by the table),
    // the bytes as values with --color linear; an unknown space is a usage error.
    write_npy(&d.join("q1.npy"), &[1, 2], &[0.375f32, 0.8333]);
    let q1 = d.join("q1.npy");
    let nearest = ["--filter", "nearest", "--wrap", "clamp"];
    let at = |extra: &[&str]| {
        let (ok, _, err) = sample(
            d.join("t.png").to_str().unwrap(),
            q1.to_str().unwrap(),
            out.to_str().unwrap(),
            &[&nearest[..], extra].concat(),
        );
        assert!(ok, "{err}");
        read_npy(&out).1
    };
    let dec = texsample::conventions::srgb_decode;
    assert_eq!(at(&[]), vec![dec(60), dec(160), dec(7), 1.0]);
    let lin = at(&["--color", "linear"]);
    assert_eq!(
        lin,
        [60u8, 160, 7, 255]
            .map(texsample::conventions::unpack_unorm8)
            .to_vec()
    );
    let (ok, _, err) = texsample(&["--color", "gamma", "demo"]);
    assert!(!ok && err.contains("auto, srgb or linear"), "{err}");
}

#[test]
fn bad_input_is_one_line_nonzero_exit_and_no_output() {
    let d = dir("bad");
    write_npy(&d.join("tex.npy"), &[2, 2, 4], &[0.5f32; 16]);
    write_npy(&d.join("q3.npy"), &[4, 3], &[0.5f32; 12]);
    write_npy(&d.join("q4.npy"), &[4, 4], &[0.5f32; 16]);
    write_npy(&d.join("q1.npy"), &[4, 1], &[0.5f32; 4]);
    write_npy(&d.join("q64.npy"), &[4, 2], &[0.5f64; 8]);
    write_npy(&d.join("tex3.npy"), &[2, 2, 3], &[0.5f32; 12]);
    std::fs::write(d.join("junk.png"), b"not a png").unwrap();
    let (qp, _) = queries(&d, 4);
    let tex = d.join("tex.npy");
    let out = d.join("out.npy");
    let (t, q, o) = (
        tex.to_str().unwrap(),
        qp.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let cases: [([&str; 2], &str); 4] = [
        (["--wrap", "sideways"], "unknown wrap mode 'sideways'"),
        (["--filter", "cubic"], "unknown filter 'cubic'"),
        (["--border", "1,2"], "border color"),
        (["--backend", "tpu"], "unknown backend"),
    ];
    for (extra, msg) in cases {
        let (ok, _, err) = sample(t, q, o, &extra);
        println!("{err}");
        assert!(
            !ok && err.contains(msg) && err.trim().lines().count() == 1,
            "{err}"
        );
        assert!(!out.exists());
    }
    for (texture, queries, msg) in [
        (p("tex.npy"), p("q4.npy"), "shape [4, 4]"),
        (p("tex.npy"), p("q3.npy"), "(D, H, W, C)"),
        (p("tex.npy"), p("q1.npy"), "(W, C)"),
        (p("tex.npy"), p("q64.npy"), "float32"),
        (p("tex3.npy"), q.to_string(), "3 channels"),
        (p("junk.png"), q.to_string(), "cannot read"),
        (p("missing.npy"), q.to_string(), "cannot open"),
    ] {
        let (ok, _, err) = sample(&texture, &queries, o, &[]);
        println!("{err}");
        assert!(
            !ok && err.contains(msg) && err.trim().lines().count() == 1,
            "{err}"
        );
        assert!(!out.exists());
    }
    // Unwritable output: an error, and no stray temporary file.
    let (ok, _, err) = sample(t, q, "/nonexistent-dir/out.npy", &["--backend", "cpu"]);
    assert!(!ok && err.contains("cannot write"), "{err}");
}

#[test]
fn gpu_backend_from_the_command_line() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("gpu");
    write_npy(
        &d.join("tex.npy"),
        &[3, 3, 1],
        &[0.1f32, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
    );
    let (qp, _) = queries(&d, 5000);
    let (oc, og) = (d.join("c.npy"), d.join("g.npy"));
    for (backend, out) in [("cpu", &oc), ("gpu", &og)] {
        let (ok, _, err) = sample(
            d.join("tex.npy").to_str().unwrap(),
            qp.to_str().unwrap(),
            out.to_str().unwrap(),
            &["--backend", backend],
        );
        println!("{err}");
        assert!(ok && err.contains(&format!("backend: {backend}")), "{err}");
    }
    let (c, g) = (read_npy(&oc).1, read_npy(&og).1);
    assert!(common::max_abs_diff(&c, &g).0 <= 2e-6);
}

#[test]
fn demo_runs_and_writes_a_png() {
    let d = dir("demo");
    let png = d.join("demo.png");
    let (ok, stdout, err) = texsample(&["demo", "--side", "128", "--out", png.to_str().unwrap()]);
    println!("{stdout}{err}");
    assert!(ok, "{err}");
    assert!(
        stdout.contains("M queries/s") && stdout.contains("cpu"),
        "{stdout}"
    );
    if common::gpu().is_some() {
        assert!(stdout.contains("largest |gpu - cpu|"), "{stdout}");
    }
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (128, 128));
}

#[test]
fn barycentric_from_the_command_line() {
    let d = dir("bary");
    // One triangle in clip space (w = 1, 2, 4) and one that is behind the eye.
    #[rustfmt::skip]
    let t: Vec<f32> = vec![
        -0.5, -0.5, 0.5, 1.0, 0.0, 0.0,   1.0, -1.0, 1.0, 2.0, 1.0, 0.0,   0.0, 2.0, 2.0, 4.0, 0.0, 1.0,
        -0.5, -0.5, 0.5, -1.0, 0.0, 0.0,  1.0, -1.0, 1.0, 2.0, 1.0, 0.0,   0.0, 2.0, 2.0, 4.0, 0.0, 1.0,
    ];
    write_npy(&d.join("t.npy"), &[2, 3, 6], &t);
    let q: Vec<f32> = vec![
        100.0, 60.0, 0.0, 0.0, 0.0, 0.0, 100.0, 60.0, 1.0, 100.0, 60.0, 7.0, 100.0, 60.0, 0.5,
    ];
    write_npy(&d.join("q.npy"), &[5, 3], &q);
    let out = d.join("o.npy");
    let (tp, qp, op) = (d.join("t.npy"), d.join("q.npy"), out.clone());
    let args = |extra: &[&str]| {
        let mut a = vec![
            "barycentric",
            "--triangles",
            tp.to_str().unwrap(),
            "--queries",
            qp.to_str().unwrap(),
            "--out",
            op.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        texsample(&a)
    };
    let (ok, _, err) = args(&["--viewport", "200,120", "--backend", "cpu"]);
    println!("{err}");
    assert!(ok && err.contains("N = 5"), "{err}");
    let (shape, v) = read_npy(&out);
    assert_eq!(shape, [5, 7]);
    let rows: Vec<&[f32]> = v.chunks(7).collect();
    // Pixel (100, 60) is the center of a 200x120 viewport, inside triangle 0.
    assert_eq!((rows[0][5], rows[0][6]), (1.0, 0.0));
    assert!((rows[0][0] + rows[0][1] + rows[0][2] - 1.0).abs() < 1e-5);
    assert_eq!((rows[1][5], rows[1][6]), (0.0, 1.0)); // outside
    assert_eq!(rows[2][6], 3.0); // behind the eye
    assert_eq!(rows[3][6], 5.0); // no triangle 7
    assert_eq!(rows[4][6], 5.0); // 0.5 is no index
                                 // Affine differs from perspective inside this triangle (w varies).
    let (ok, _, err) = args(&["--viewport", "200,120", "--affine", "--backend", "cpu"]);
    assert!(ok, "{err}");
    let (_, a) = read_npy(&out);
    assert!((a[0] - v[0]).abs() > 1e-3);
    // Bad input: one line, non-zero exit, no output.
    std::fs::remove_file(&out).unwrap();
    for (extra, msg) in [
        (["--viewport", "200"], "viewport"),
        (["--viewport", "0,10"], "viewport"),
    ] {
        let (ok, _, err) = args(&extra);
        assert!(
            !ok && err.contains(msg) && err.trim().lines().count() == 1,
            "{err}"
        );
        assert!(!out.exists());
    }
    write_npy(&d.join("t.npy"), &[2, 18], &t);
    let (ok, _, err) = args(&["--viewport", "200,120"]);
    assert!(!ok && err.contains("(M, 3, 6)"), "{err}");
    assert!(!out.exists());
}

#[test]
fn spheremap_from_the_command_line() {
    let d = dir("sphere");
    // A 4x4 map whose texel (x, y) holds x + 10 y in red.
    let tex: Vec<f32> = (0..16)
        .flat_map(|i| [(i % 4) as f32 + 10.0 * (i / 4) as f32, 0.0, 0.0, 1.0])
        .collect();
    write_npy(&d.join("m.npy"), &[4, 4, 4], &tex);
    // Facing the viewer -> the center; +x -> the right edge (u = 1, clamped to texel 3).
    write_npy(
        &d.join("n.npy"),
        &[2, 3],
        &[0.0f32, 0.0, 1.0, 1.0, 0.0, 0.0],
    );
    write_npy(
        &d.join("v.npy"),
        &[2, 3],
        &[0.0f32, 0.0, -1.0, 0.0, 0.0, -1.0],
    );
    let out = d.join("o.npy");
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let (ok, _, err) = texsample(&[
        "spheremap",
        "--texture",
        &p("m.npy"),
        "--normals",
        &p("n.npy"),
        "--out",
        &p("o.npy"),
        "--filter",
        "nearest",
        "--backend",
        "cpu",
    ]);
    assert!(ok, "{err}");
    let (shape, v) = read_npy(&out);
    assert_eq!(shape, [2, 4]);
    assert_eq!((v[0], v[4]), (22.0, 23.0)); // uv (0.5, 0.5) -> texel (2, 2); uv (1, 0.5) -> (3, 2)
                                            // View-dependent, seen head-on: the facing normal reflects to the center; the normal at right
                                            // angles to the view is the singular reflection: the center too.
    let (ok, _, err) = texsample(&[
        "spheremap",
        "--texture",
        &p("m.npy"),
        "--normals",
        &p("n.npy"),
        "--view",
        &p("v.npy"),
        "--out",
        &p("o.npy"),
        "--filter",
        "nearest",
        "--backend",
        "cpu",
    ]);
    assert!(ok, "{err}");
    let (_, v) = read_npy(&out);
    assert_eq!((v[0], v[4]), (22.0, 22.0));
    std::fs::remove_file(&out).unwrap();
    write_npy(&d.join("bad.npy"), &[2, 2], &[0.0f32; 4]);
    let (ok, _, err) = texsample(&[
        "spheremap",
        "--texture",
        &p("m.npy"),
        "--normals",
        &p("bad.npy"),
        "--out",
        &p("o.npy"),
    ]);
    assert!(
        !ok && err.contains("(N, 3)") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn cube_from_the_command_line() {
    let d = dir("cube");
    // Six 2x2 faces, face i all i + 1, as .npy files; and the same as one horizontal cross.
    let n = 2usize;
    let mut names = Vec::new();
    for i in 0..6 {
        let name = d.join(format!("f{i}.npy"));
        write_npy(
            &name,
            &[n as u64, n as u64, 1],
            &vec![i as f32 + 1.0; n * n],
        );
        names.push(name.to_str().unwrap().to_string());
    }
    // Cross 4n x 3n: (col, row) of +X, -X, +Y, -Y, +Z, -Z.
    let cells = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];
    let mut cross = vec![0.0f32; 4 * n * 3 * n];
    for (i, (c, r)) in cells.iter().enumerate() {
        for y in 0..n {
            for x in 0..n {
                cross[(r * n + y) * 4 * n + c * n + x] = i as f32 + 1.0;
            }
        }
    }
    write_npy(
        &d.join("cross.npy"),
        &[3 * n as u64, 4 * n as u64, 1],
        &cross,
    );
    write_npy(
        &d.join("dirs.npy"),
        &[3, 3],
        &[1.0f32, 0.0, 0.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0],
    );
    let p = |s: &str| d.join(s).to_str().unwrap().to_string();
    let faces = names.join(",");
    for src in [["--faces", faces.as_str()], ["--cross", &p("cross.npy")]] {
        let (ok, _, err) = texsample(&[
            "cube",
            src[0],
            src[1],
            "--dirs",
            &p("dirs.npy"),
            "--out",
            &p("o.npy"),
            "--filter",
            "nearest",
            "--backend",
            "cpu",
        ]);
        assert!(ok, "{err}");
        let (shape, v) = read_npy(&d.join("o.npy"));
        assert_eq!(shape, [3, 4]);
        // +X -> face 0 (value 1); -Y -> face 3 (value 4); zero vector -> 0, 0, 0, 0.
        assert_eq!(
            (v[0], v[3], v[4], v[8], v[11]),
            (1.0, 1.0, 4.0, 0.0, 0.0),
            "{src:?}"
        );
    }
    std::fs::remove_file(d.join("o.npy")).unwrap();
    write_npy(&d.join("bad.npy"), &[5, 4, 1], &[0.0f32; 20]);
    let (ok, _, err) = texsample(&[
        "cube",
        "--cross",
        &p("bad.npy"),
        "--dirs",
        &p("dirs.npy"),
        "--out",
        &p("o.npy"),
    ]);
    assert!(
        !ok && err.contains("horizontal cross") && err.trim().lines().count() == 1,
        "{err}"
    );
    let (ok, _, err) = texsample(&[
        "cube",
        "--faces",
        &names[..3].join(","),
        "--dirs",
        &p("dirs.npy"),
        "--out",
        &p("o.npy"),
    ]);
    assert!(!ok && err.contains("six"), "{err}");
    assert!(!d.join("o.npy").exists());
}

#[test]
fn sample_1d_and_3d_from_the_command_line() {
    let d = dir("nd");
    let cpu = texsample::Cpu::new();
    // 3D: (D, H, W, C) float32, (N, 3) queries, per-axis wrap.
    let (dd, h, w) = (3u64, 4u64, 5u64);
    let vol: Vec<f32> = (0..dd * h * w * 4)
        .map(|i| (i as f32 * 0.61).cos())
        .collect();
    write_npy(&d.join("vol.npy"), &[dd, h, w, 4], &vol);
    let mut rng = fastrand::Rng::with_seed(4);
    let q3: Vec<f32> = (0..3000).map(|_| rng.f32() * 3.0 - 1.0).collect();
    write_npy(&d.join("q3.npy"), &[1000, 3], &q3);
    let out = d.join("out3.npy");
    let args = [
        "--wrap-u",
        "repeat",
        "--wrap-v",
        "mirror",
        "--wrap-w",
        "clamp",
        "--backend",
        "cpu",
    ];
    let (ok, _, err) = sample(
        d.join("vol.npy").to_str().unwrap(),
        d.join("q3.npy").to_str().unwrap(),
        out.to_str().unwrap(),
        &args,
    );
    println!("{err}");
    assert!(
        ok && err.contains("5x4x3 rgba32float") && err.contains("N = 1000"),
        "{err}"
    );
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, [1000, 4]);
    let t = texsample::Texture3d::from_rgba32f_flat(w as u32, h as u32, dd as u32, &vol).unwrap();
    let mut s = texsample::Sampler3d::new(texsample::Filter::Linear, texsample::Wrap::Repeat);
    s.wrap = [
        texsample::Wrap::Repeat,
        texsample::Wrap::Mirror,
        texsample::Wrap::Clamp,
    ];
    let qv: Vec<glam::Vec3> = q3.chunks(3).map(glam::Vec3::from_slice).collect();
    assert_eq!(got, common::flat(&cpu.sample_3d(&t, &s, &qv).unwrap()));
    // 1D: (W, 1) uint8, (N, 1) queries, one channel out.
    write_npy(&d.join("ramp.npy"), &[4, 1], &[0u8, 85, 170, 255]);
    write_npy(&d.join("q1.npy"), &[3, 1], &[0.125f32, 0.5, 0.875]);
    let out = d.join("out1.npy");
    let (ok, _, err) = sample(
        d.join("ramp.npy").to_str().unwrap(),
        d.join("q1.npy").to_str().unwrap(),
        out.to_str().unwrap(),
        &["--wrap", "clamp", "--backend", "cpu"],
    );
    assert!(ok, "{err}");
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, [3, 1]);
    assert_eq!(got, vec![0.0, 0.5, 1.0]);
}

#[test]
fn procedural_from_the_command_line() {
    let d = dir("proc");
    let pts: Vec<f32> = vec![
        1.0,
        0.0,
        0.0,
        4.0,
        0.0,
        0.0,
        1e6,
        0.0,
        0.0,
        f32::NAN,
        0.0,
        0.0,
    ];
    write_npy(&d.join("p.npy"), &[4, 3], &pts);
    let out = d.join("o.npy");
    let args = |kind: &'static str, extra: &[&'static str]| {
        let mut a = vec!["procedural", "--kind", kind, "--queries", "", "--out", ""];
        a.extend_from_slice(extra);
        a
    };
    let (p, o) = (
        d.join("p.npy").to_str().unwrap().to_string(),
        out.to_str().unwrap().to_string(),
    );
    let run = |kind: &'static str, extra: &[&'static str]| {
        let mut a = args(kind, extra);
        a[4] = &p;
        a[6] = &o;
        texsample(&a)
    };
    let (ok, _, err) = run(
        "stripes",
        &["--omega", "1", "--axis", "x", "--backend", "cpu"],
    );
    println!("{err}");
    assert!(ok && err.contains("N = 4"), "{err}");
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, [4, 4]);
    let r: Vec<f32> = got.chunks(4).map(|c| c[0]).collect();
    assert_eq!(
        r,
        vec![1.0, 0.1, 0.1, 0.0],
        "sin(1) > 0, sin(4) < 0, sin(1e6) < 0, NaN -> 0"
    );
    for kind in ["checker", "noise"] {
        let (ok, _, err) = run(kind, &["--omega", "2.5", "--seed", "3", "--backend", "cpu"]);
        assert!(ok, "{err}");
    }
    std::fs::remove_file(&out).unwrap();
    write_npy(&d.join("p2.npy"), &[2, 2], &[0.0f32; 4]);
    for (extra, msg) in [
        (vec!["--omega", "0"], "frequency is 0"),
        (vec!["--axis", "w"], "unknown axis 'w'"),
    ] {
        let (ok, _, err) = run("stripes", &extra);
        assert!(
            !ok && err.contains(msg) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
    let (ok, _, err) = run("plaid", &[]);
    assert!(!ok && err.contains("stripes, checker or noise"), "{err}");
    let p2 = d.join("p2.npy");
    let (ok, _, err) = texsample(&[
        "procedural",
        "--kind",
        "noise",
        "--queries",
        p2.to_str().unwrap(),
        "--out",
        &o,
    ]);
    assert!(
        !ok && err.contains("(N, 3)") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn mipmap_from_the_command_line() {
    let d = dir("mipmap");
    let (h, w) = (3u64, 5u64);
    let v: Vec<f32> = (0..h * w * 4)
        .map(|i| (i as f32 * 0.37).sin() * 0.5 + 0.5)
        .collect();
    let t = d.join("t.npy");
    write_npy(&t, &[h, w, 4], &v);
    let lib = texsample::Cpu::new()
        .mip_chain_2d(&texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &v).unwrap())
        .unwrap();
    let mut backends = vec!["cpu"];
    if common::gpu().is_some() {
        backends.push("gpu");
    }
    for backend in backends {
        let out = d.join(format!("levels-{backend}"));
        let (ok, _, err) = texsample(&[
            "mipmap",
            "--texture",
            t.to_str().unwrap(),
            "--out-dir",
            out.to_str().unwrap(),
            "--backend",
            backend,
        ]);
        println!("{err}");
        assert!(ok && err.contains("3 levels"), "{err}");
        for (k, l) in lib.levels().iter().enumerate() {
            let (shape, got) = read_npy(&out.join(format!("level_{k}.npy")));
            assert_eq!(shape, [l.height() as u64, l.width() as u64, 4], "level {k}");
            let want: Vec<f32> = (0..l.height())
                .flat_map(|y| (0..l.width()).map(move |x| (x, y)))
                .flat_map(|(x, y)| l.texel(x, y).unwrap().to_array())
                .collect();
            assert_eq!(got, want, "{backend} level {k}: the library's levels");
        }
        assert!(!out.join("level_3.npy").exists());
    }
    let (ok, _, err) = texsample(&["mipmap", "--texture", "missing.png", "--out-dir", "x"]);
    assert!(!ok && err.lines().count() == 1, "{err}");
}

/// `sample --mipmap`: alone it reads level 0 (the plain lookup's bits); with `--lod` of whole
/// levels it reads those levels exactly as `sample` of the level files `mipmap` writes; with
/// `--grads` the library's answer, on both backends the same bits; bad shapes and values are
/// one-line errors naming what to give.
#[test]
fn sample_with_mipmaps_from_the_command_line() {
    let d = dir("sample-mipmap");
    let (h, w) = (12u64, 20u64);
    let v: Vec<f32> = (0..h * w * 4)
        .map(|i| (i as f32 * 0.71).sin() * 0.5 + 0.5)
        .collect();
    let t = d.join("t.npy");
    write_npy(&t, &[h, w, 4], &v);
    let n = 500u64;
    let mut rng = fastrand::Rng::with_seed(3);
    let q: Vec<f32> = (0..2 * n).map(|_| rng.f32() * 2.0 - 0.5).collect();
    let qp = d.join("q.npy");
    write_npy(&qp, &[n, 2], &q);
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    let (ts, qs) = (p("t.npy"), p("q.npy"));
    let run = |out: &str, extra: &[&str]| {
        let (ok, _, err) = sample(&ts, &qs, &p(out), extra);
        assert!(ok, "{err}");
        read_npy(&d.join(out)).1
    };
    let plain = run("plain.npy", &["--wrap", "mirror", "--backend", "cpu"]);
    let level0 = run(
        "l0.npy",
        &["--wrap", "mirror", "--mipmap", "--backend", "cpu"],
    );
    assert_eq!(plain, level0, "--mipmap alone reads level 0");
    // Whole lods read the levels `mipmap` writes.
    let (ok, _, err) = texsample(&["mipmap", "--texture", &ts, "--out-dir", &p("levels")]);
    assert!(ok, "{err}");
    let lods: Vec<f32> = vec![2.0; n as usize];
    write_npy(&d.join("lod.npy"), &[n, 1], &lods);
    let lp = p("lod.npy");
    let at2 = run(
        "at2.npy",
        &[
            "--wrap",
            "mirror",
            "--mipmap",
            "--lod",
            &lp,
            "--backend",
            "cpu",
        ],
    );
    let lvl2 = p("levels/level_2.npy");
    let (ok, _, err) = sample(
        &lvl2,
        &qs,
        &p("lvl2.npy"),
        &["--wrap", "mirror", "--backend", "cpu"],
    );
    assert!(ok, "{err}");
    assert_eq!(at2, read_npy(&d.join("lvl2.npy")).1, "lod 2 reads level 2");
    // Derivatives, anisotropic, biased: the library's answer, and the GPU's the same bits.
    let g: Vec<f32> = (0..4 * n).map(|_| (rng.f32() - 0.5) * 0.2).collect();
    write_npy(&d.join("g.npy"), &[n, 4], &g);
    let gp = p("g.npy");
    let extra = [
        "--mipmap",
        "--grads",
        &gp,
        "--max-aniso",
        "8",
        "--lod-bias",
        "-0.5",
    ];
    let cpu_out = run("g_cpu.npy", &[&extra[..], &["--backend", "cpu"]].concat());
    let tex = texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &v).unwrap();
    let cpu = texsample::Cpu::new();
    let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&tex).unwrap()).unwrap();
    let gq: Vec<texsample::GradQuery> = (0..n as usize)
        .map(|i| texsample::GradQuery {
            uv: glam::Vec2::new(q[2 * i], q[2 * i + 1]),
            dx: glam::Vec2::new(g[4 * i], g[4 * i + 1]),
            dy: glam::Vec2::new(g[4 * i + 2], g[4 * i + 3]),
        })
        .collect();
    let ms = texsample::MipSampler::new(texsample::Sampler::default())
        .with_max_aniso(8)
        .with_lod_bias(-0.5);
    let lib = cpu
        .sample_2d_mip(&chain, &ms, texsample::MipQueries::Grad(&gq))
        .unwrap();
    assert_eq!(cpu_out, common::flat(&lib), "the library's answer");
    if common::gpu().is_some() {
        let gpu_out = run("g_gpu.npy", &[&extra[..], &["--backend", "gpu"]].concat());
        assert_eq!(cpu_out, gpu_out, "GPU = CPU");
    }
    // Errors: one line each, naming what to give.
    write_npy(&d.join("bad.npy"), &[n - 1, 1], &lods[1..]);
    let bad = p("bad.npy");
    for (extra, says) in [
        (vec!["--mipmap", "--lod", bad.as_str()], "(500, 1)"),
        (vec!["--mipmap", "--max-aniso", "17"], "max_aniso"),
        (
            vec!["--mipmap", "--mip-filter", "catmull-rom"],
            "nearest or linear",
        ),
        (vec!["--lod", lp.as_str()], "--mipmap"),
    ] {
        let (ok, _, err) = sample(&ts, &qs, &p("x.npy"), &extra);
        assert!(!ok && err.contains(says), "{extra:?}: {err}");
    }
}

/// `cube --mipmap [--roughness R.npy]`: roughness 0 (and `--mipmap` alone) reads the plain
/// lookup's bits; roughness values give the library's rough lookup, GPU = CPU; a wrong shape is
/// a one-line error.
#[test]
fn cube_by_roughness_from_the_command_line() {
    let d = dir("cube-rough");
    let n = 8u64;
    let mut faces = Vec::new();
    let mut lib_faces = Vec::new();
    for f in 0..6u64 {
        let v: Vec<f32> = (0..n * n * 4)
            .map(|i| ((i + 7 * f) as f32 * 0.37).sin() * 0.5 + 0.5)
            .collect();
        let p = d.join(format!("f{f}.npy"));
        write_npy(&p, &[n, n, 4], &v);
        faces.push(p.to_str().unwrap().to_string());
        lib_faces.push(texsample::Texture2d::from_rgba32f_flat(n as u32, n as u32, &v).unwrap());
    }
    let list = faces.join(",");
    let m = 300u64;
    let mut rng = fastrand::Rng::with_seed(8);
    let dirs: Vec<f32> = (0..3 * m).map(|_| rng.f32() * 2.0 - 1.0).collect();
    write_npy(&d.join("d.npy"), &[m, 3], &dirs);
    let rough: Vec<f32> = (0..m).map(|_| rng.f32()).collect();
    write_npy(&d.join("r.npy"), &[m, 1], &rough);
    let p = |s: &str| d.join(s).to_str().unwrap().to_string();
    let dp = p("d.npy");
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["cube", "--faces", &list, "--dirs", &dp];
        let o = p(out);
        args.extend(["--out", o.as_str(), "--seamless"]);
        args.extend(extra);
        let (ok, _, err) = texsample(&args);
        (
            ok,
            err,
            if ok {
                read_npy(&d.join(out)).1
            } else {
                Vec::new()
            },
        )
    };
    let (ok, err, plain) = run("plain.npy", &["--backend", "cpu"]);
    assert!(ok, "{err}");
    let (ok, err, mirror) = run("mirror.npy", &["--mipmap", "--backend", "cpu"]);
    assert!(ok && err.contains("prefiltered: 4 levels"), "{err}");
    assert_eq!(plain, mirror, "--mipmap alone: roughness 0, the mirror");
    let rp = p("r.npy");
    let (ok, err, cpu_out) = run(
        "rough.npy",
        &["--mipmap", "--roughness", &rp, "--backend", "cpu"],
    );
    assert!(ok, "{err}");
    let cpu = texsample::Cpu::new();
    let cube = texsample::TextureCube::from_faces(lib_faces.try_into().unwrap()).unwrap();
    let env = cpu
        .upload_cube_mip(&cpu.prefilter_cube(&cube).unwrap())
        .unwrap();
    let dv: Vec<glam::Vec3> = dirs.chunks_exact(3).map(glam::Vec3::from_slice).collect();
    let lib = cpu
        .sample_cube_rough(
            &env,
            texsample::Filter::Linear,
            true,
            glam::Vec4::ZERO,
            &dv,
            &rough,
        )
        .unwrap();
    assert_eq!(cpu_out, common::flat(&lib), "the library's rough lookup");
    if common::gpu().is_some() {
        let (ok, err, gpu_out) = run(
            "rough_gpu.npy",
            &["--mipmap", "--roughness", &rp, "--backend", "gpu"],
        );
        assert!(ok, "{err}");
        assert_eq!(cpu_out, gpu_out, "GPU = CPU");
    }
    write_npy(&d.join("bad.npy"), &[m, 2], &dirs[..2 * m as usize]);
    let bad = p("bad.npy");
    let (ok, err, _) = run("x.npy", &["--mipmap", "--roughness", &bad]);
    assert!(
        !ok && err.contains("(300, 1)") && err.trim().lines().count() == 1,
        "{err}"
    );
}

/// `texsample plan` writes the JSON and prints the table; `sample --plan` applies it
/// with the bits of the library's applied plan; bad budgets and a texture the plan was not
/// made for are one-line errors.
#[test]
fn plan_and_sample_with_the_plan() {
    let d = dir("plan");
    let (h, w) = (24u64, 32u64);
    let texels: Vec<f32> = (0..h * w * 4)
        .map(|i| {
            let x = ((i / 4) % w) as f32 / w as f32;
            0.5 + 0.4 * (6.0 * x + (i % 4) as f32).sin()
        })
        .collect();
    let tex_path = d.join("tex.npy");
    write_npy(&tex_path, &[h, w, 4], &texels);
    let (q_path, q) = queries(&d, 3000);
    let plan_path = d.join("plan.json");
    let (ok, stdout, err) = texsample(&[
        "plan",
        "--texture",
        tex_path.to_str().unwrap(),
        "--queries",
        q_path.to_str().unwrap(),
        "--max-error",
        "1e-2",
        "--metric",
        "rms",
        "--wrap",
        "mirror",
        "--calibration-ms",
        "2",
        "--no-cache",
        "--backends",
        "cpu",
        "--out",
        plan_path.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    eprintln!("{stdout}");
    assert!(stdout.contains("<- chosen") && stdout.contains("held-out"));
    let text = std::fs::read_to_string(&plan_path).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["metric"], "rms");
    assert!(v["candidates"].as_array().unwrap().len() >= 3 * 3 * 4);
    let plan = texsample::Plan::from_json(&text).unwrap();
    assert!(plan.chosen().holdout_error <= 1e-2);

    let out = d.join("out.npy");
    let (ok, _, err) = sample(
        tex_path.to_str().unwrap(),
        q_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--plan", plan_path.to_str().unwrap()],
    );
    assert!(ok, "{err}");
    assert!(err.contains("plan: "), "{err}");
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, vec![3000, 4]);
    let tex = texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &texels).unwrap();
    let backend = texsample::AnyBackend::Cpu(texsample::Cpu::new());
    let qs: Vec<glam::Vec2> = q.chunks_exact(2).map(glam::Vec2::from_slice).collect();
    let want = plan.prepare(&backend, &tex).unwrap().sample(&qs).unwrap();
    assert_eq!(got, common::flat(&want));

    // A texture of another size, a negative budget, --plan with --filter: one-line errors.
    let small = d.join("small.npy");
    write_npy(&small, &[2, 2, 4], &[0.5f32; 16]);
    let (ok, _, err) = sample(
        small.to_str().unwrap(),
        q_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--plan", plan_path.to_str().unwrap()],
    );
    assert!(
        !ok && err.contains("plan again") && err.trim().lines().count() == 1,
        "{err}"
    );
    let (ok, _, err) = texsample(&[
        "plan",
        "--texture",
        tex_path.to_str().unwrap(),
        "--queries",
        q_path.to_str().unwrap(),
        "--max-error",
        "-1",
        "--out",
        plan_path.to_str().unwrap(),
        "--no-cache",
    ]);
    assert!(!ok && err.contains("--max-error"), "{err}");
    let (ok, _, err) = sample(
        tex_path.to_str().unwrap(),
        q_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--plan", plan_path.to_str().unwrap(), "--filter", "nearest"],
    );
    assert!(!ok && err.contains("--plan"), "{err}");
}

/// `texsample render` writes a PNG of the scene's size (default, and `--samples`); with
/// `--measure` it prints the error against the reference; `--reference K` writes the reference;
/// with --max-error it prints each material's plan measured against the reference; a bad scene
/// file is a one-line error. (The brick torus at 64 x 36, so that the reference is quick.)
#[test]
fn render_from_the_command_line() {
    let d = dir("render");
    let text: String = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/brick_torus.toml"
    ))
    .unwrap()
    .replace("width = 480", "width = 64")
    .replace("height = 270", "height = 36");
    let scene_path = d.join("torus.toml");
    std::fs::write(&scene_path, text).unwrap();
    let scene = scene_path.to_str().unwrap();
    let png = d.join("torus.png");
    let args = |extra: &[&'static str]| {
        let mut a = vec![
            "render".to_string(),
            scene.to_string(),
            "--out".into(),
            png.to_str().unwrap().into(),
            "--backend".into(),
            "cpu".into(),
        ];
        a.extend(extra.iter().map(|e| e.to_string()));
        a
    };
    let run = |extra: &[&'static str]| {
        let a = args(extra);
        texsample(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let (ok, _, err) = run(&[]);
    assert!(ok, "{err}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (64, 36));
    // sRGB-encoded by default; --linear writes the linear values: each byte of the default is
    // the sRGB code nearest the value the linear byte rounds (within one linear step), so the
    // default is never darker and brighter wherever the value is between 0 and 1.
    let srgb = img.to_rgb8().into_raw();
    let (ok, _, err) = run(&["--linear"]);
    assert!(ok, "{err}");
    let lin = image::open(&png).unwrap().to_rgb8().into_raw();
    let brighter = srgb.iter().zip(&lin).filter(|(s, l)| s > l).count();
    assert!(
        srgb.iter().zip(&lin).all(|(s, l)| s >= l),
        "an sRGB byte below its linear one"
    );
    assert!(
        brighter > srgb.len() / 2,
        "{brighter} of {} brighter",
        srgb.len()
    );
    let (ok, stdout, err) = run(&["--samples", "2", "--measure"]);
    assert!(
        ok && stdout.contains("error vs reference (32 x 32)"),
        "{stdout} {err}"
    );
    let (ok, _, err) = run(&["--reference", "4"]);
    assert!(ok && err.contains("reference (4 x 4"), "{err}");
    assert_eq!(image::open(&png).unwrap().width(), 64);
    let (ok, stdout, err) = run(&["--max-error", "0.05", "--metric", "rms", "--no-cache"]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("<- chosen") && stdout.contains("image error vs reference (32 x 32)"),
        "{stdout}"
    );
    assert!(stdout.contains("from the calibration cache\n"), "{stdout}");
    // With the cache (its own directory here): the second plan times nothing and prints the
    // same plans, table for table.
    let cached = |_: ()| {
        let out = Command::new(env!("CARGO_BIN_EXE_texsample"))
            .args(args(&["--max-error", "0.05", "--metric", "rms"]))
            .env("XDG_CACHE_HOME", d.join("cache"))
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let (a, b) = (cached(()), cached(()));
    let chosen = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.contains("<- chosen"))
            .map(|l| l.to_string())
            .collect()
    };
    assert!(a.contains(" 0 from the calibration cache"), "{a}");
    assert!(b.contains(" 0 timed now"), "{b}");
    assert_eq!(chosen(&a), chosen(&b));
    let bad = d.join("bad.toml");
    std::fs::write(&bad, "[camera]\nwidth = 3\n").unwrap();
    let (ok, _, err) = texsample(&[
        "render",
        bad.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("bad scene") && err.trim().lines().count() == 1,
        "{err}"
    );
}

/// `plan` with (N, 3) queries plans a 3D texture, with `--faces` a cube map; `sample --plan`
/// and `cube --plan` apply them (the 3D one with the library's bits).
#[test]
fn plan_3d_and_cube_from_the_command_line() {
    let d = dir("plan3d");
    let (w, h, z) = (6u64, 5u64, 4u64);
    let texels: Vec<f32> = (0..w * h * z * 4)
        .map(|i| 0.5 + 0.4 * ((i as f32) * 0.37).sin())
        .collect();
    let tex_path = d.join("vol.npy");
    write_npy(&tex_path, &[z, h, w, 4], &texels);
    let q: Vec<f32> = (0..3000 * 3)
        .map(|i| ((i * 7919) % 1000) as f32 / 1000.0)
        .collect();
    let q_path = d.join("q3.npy");
    write_npy(&q_path, &[3000, 3], &q);
    let plan_path = d.join("plan3d.json");
    let args = |extra: &[&str]| {
        let mut v = vec![
            "plan",
            "--queries",
            q_path.to_str().unwrap(),
            "--out",
            plan_path.to_str().unwrap(),
        ];
        v.extend_from_slice(&[
            "--max-error",
            "1e-2",
            "--calibration-ms",
            "1",
            "--no-cache",
            "--backends",
            "cpu",
        ]);
        v.extend_from_slice(extra);
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |v: Vec<String>| texsample(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let (ok, stdout, err) = run(args(&[
        "--texture",
        tex_path.to_str().unwrap(),
        "--wrap",
        "mirror",
    ]));
    assert!(ok, "{err}");
    assert!(stdout.contains("<- chosen"));
    let plan = texsample::Plan::from_json(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    assert_eq!(plan.source.kind, texsample::TextureKind::D3);
    assert!(plan.chosen().holdout_error <= 1e-2);
    let out = d.join("out3d.npy");
    let (ok, _, err) = sample(
        tex_path.to_str().unwrap(),
        q_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--plan", plan_path.to_str().unwrap()],
    );
    assert!(ok, "{err}");
    let (shape, got) = read_npy(&out);
    assert_eq!(shape, vec![3000, 4]);
    let vol =
        texsample::Texture3d::from_rgba32f_flat(w as u32, h as u32, z as u32, &texels).unwrap();
    let qs: Vec<glam::Vec3> = q.chunks_exact(3).map(glam::Vec3::from_slice).collect();
    let backend = texsample::AnyBackend::Cpu(texsample::Cpu::new());
    let want = plan.prepare(&backend, &vol).unwrap().sample(&qs).unwrap();
    assert_eq!(got, common::flat(&want));

    // A cube map from six .npy faces.
    let faces: Vec<String> = (0..6)
        .map(|f| {
            let p = d.join(format!("face{f}.npy"));
            let v: Vec<f32> = (0..4 * 4 * 4)
                .map(|i| 0.1 * f as f32 + 0.01 * (i % 7) as f32)
                .collect();
            write_npy(&p, &[4, 4, 4], &v);
            p.to_str().unwrap().to_string()
        })
        .collect();
    let faces = faces.join(",");
    let dirs: Vec<f32> = common::cube_directions(2000)
        .iter()
        .flat_map(|v| v.to_array())
        .collect();
    let dirs_path = d.join("dirs.npy");
    write_npy(&dirs_path, &[2000, 3], &dirs);
    let cube_plan = d.join("plancube.json");
    let (ok, _, err) = texsample(&[
        "plan",
        "--faces",
        &faces,
        "--queries",
        dirs_path.to_str().unwrap(),
        "--max-error",
        "1e-3",
        "--calibration-ms",
        "1",
        "--no-cache",
        "--backends",
        "cpu",
        "--out",
        cube_plan.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&cube_plan).unwrap();
    assert!(text.contains("\"kind\": \"cube\""));
    let out = d.join("outcube.npy");
    let (ok, _, err) = texsample(&[
        "cube",
        "--faces",
        &faces,
        "--dirs",
        dirs_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plan",
        cube_plan.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(read_npy(&out).0, vec![2000, 4]);
    // `plan --cube --texture CROSS`: the cross layout (4S x 3S).
    let cross = d.join("cross.npy");
    let v: Vec<f32> = (0..12 * 16 * 4).map(|i| (i % 13) as f32 / 13.0).collect();
    write_npy(&cross, &[12, 16, 4], &v);
    let (ok, _, err) = texsample(&[
        "plan",
        "--cube",
        "--texture",
        cross.to_str().unwrap(),
        "--queries",
        dirs_path.to_str().unwrap(),
        "--max-error",
        "1e-1",
        "--calibration-ms",
        "1",
        "--no-cache",
        "--backends",
        "cpu",
        "--out",
        cube_plan.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(std::fs::read_to_string(&cube_plan)
        .unwrap()
        .contains("\"kind\": \"cube\""));
    // A cube plan given to `sample`: a clear error.
    let (ok, _, err) = sample(
        tex_path.to_str().unwrap(),
        q_path.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--plan", cube_plan.to_str().unwrap()],
    );
    assert!(!ok && err.contains("cube --plan"), "{err}");
}

/// `texsample backward`: DT.npy (H, W, C) and DQ.npy (N, 2) are the library's bits, on the CPU
/// and (when there is one) the GPU, which agree with each other; a wrong gradient shape is a
/// one-line error; (N, 3) queries run the 3D backward pass on a (D, H, W, C) volume.
#[test]
fn backward_from_the_command_line() {
    let d = dir("backward");
    let (h, w) = (6u64, 9u64);
    let texels: Vec<f32> = (0..h * w * 4).map(|i| (i as f32 * 0.37).sin()).collect();
    let tp = d.join("t.npy");
    write_npy(&tp, &[h, w, 4], &texels);
    let n = 500;
    let (qp, q) = queries(&d, n);
    let g: Vec<f32> = (0..n * 4).map(|i| (i as f32 * 0.11).cos()).collect();
    let gp = d.join("g.npy");
    write_npy(&gp, &[n as u64, 4], &g);
    let tex = texsample::Texture2d::from_rgba32f_flat(w as u32, h as u32, &texels).unwrap();
    let s = texsample::Sampler::new(texsample::Filter::Linear, texsample::Wrap::Mirror);
    let qv: Vec<glam::Vec2> = q.chunks(2).map(glam::Vec2::from_slice).collect();
    let lib = texsample::Cpu::new()
        .backward_2d(&tex, &s, &qv, &g, texsample::Wrt::TexelsAndQueries)
        .unwrap();
    let mut backends = vec!["cpu"];
    if common::gpu().is_some() {
        backends.push("gpu");
    }
    for b in backends {
        let (dt, dq) = (d.join(format!("dt-{b}.npy")), d.join(format!("dq-{b}.npy")));
        let extra = [
            "--out-queries",
            dq.to_str().unwrap(),
            "--wrap",
            "mirror",
            "--backend",
            b,
        ];
        let (ok, _, err) = backward(&tp, &qp, &gp, &dt, &extra);
        assert!(ok, "{err}");
        let (shape, t) = read_npy(&dt);
        assert_eq!(shape, [h, w, 4]);
        assert_eq!(t, lib.texels, "{b}: texel gradient");
        let (shape, dqv) = read_npy(&dq);
        assert_eq!(shape, [n as u64, 2]);
        let lq: Vec<f32> = lib.queries.iter().flat_map(|v| v.to_array()).collect();
        assert_eq!(dqv, lq, "{b}: coordinate gradient");
    }
    // A gradient file of the wrong shape: one line, nothing written.
    let bad = d.join("g1.npy");
    write_npy(&bad, &[n as u64, 1], &vec![0.0f32; n]);
    let out = d.join("never.npy");
    let (ok, _, err) = backward(&tp, &qp, &bad, &out, &[]);
    assert!(
        !ok && err.lines().count() == 1 && err.contains("(500, 4)"),
        "{err}"
    );
    assert!(!out.exists());
    // 3D: a (D, H, W, C) volume and (N, 3) queries; DT (D, H, W, C), DQ (N, 3), the library's bits.
    let (vd, vh, vw) = (3u64, 4u64, 5u64);
    let vox: Vec<f32> = (0..vd * vh * vw).map(|i| (i as f32 * 0.21).cos()).collect();
    let vp = d.join("v.npy");
    write_npy(&vp, &[vd, vh, vw, 1], &vox);
    let q3: Vec<f32> = (0..n * 3)
        .map(|i| (i as f32 * 0.173).sin() * 1.5 + 0.5)
        .collect();
    let q3p = d.join("q3.npy");
    write_npy(&q3p, &[n as u64, 3], &q3);
    let g1: Vec<f32> = (0..n).map(|i| (i as f32 * 0.07).sin()).collect();
    let g1p = d.join("g1v.npy");
    write_npy(&g1p, &[n as u64, 1], &g1);
    let (dt, dq) = (d.join("dt3.npy"), d.join("dq3.npy"));
    let extra = [
        "--out-queries",
        dq.to_str().unwrap(),
        "--wrap",
        "clamp",
        "--backend",
        "cpu",
    ];
    let (ok, _, err) = backward(&vp, &q3p, &g1p, &dt, &extra);
    assert!(ok, "{err}");
    let vol = texsample::Texture3d::from_r32f(vw as u32, vh as u32, vd as u32, &vox).unwrap();
    let qv: Vec<glam::Vec3> = q3.chunks(3).map(glam::Vec3::from_slice).collect();
    let s3 = texsample::Sampler3d::new(texsample::Filter::Linear, texsample::Wrap::Clamp);
    let lib = texsample::Cpu::new()
        .backward_3d(&vol, &s3, &qv, &g1, texsample::Wrt::TexelsAndQueries)
        .unwrap();
    let (shape, t) = read_npy(&dt);
    assert_eq!(shape, [vd, vh, vw, 1]);
    assert_eq!(t, lib.texels);
    let (shape, dqv) = read_npy(&dq);
    assert_eq!(shape, [n as u64, 3]);
    let lq: Vec<f32> = lib.queries.iter().flat_map(|v| v.to_array()).collect();
    assert_eq!(dqv, lq);
}

/// `texsample backward --faces ...`: (N, 3) directions on a cube map; DT.npy (6, n, n, C) and
/// DQ.npy (N, 3) are the library's bits (CPU, and GPU when there is one), seamless included.
#[test]
fn cube_backward_from_the_command_line() {
    let d = dir("cube-backward");
    let n = 3usize;
    let mut faces = Vec::new();
    let mut cube_faces = Vec::new();
    for i in 0..6 {
        let v: Vec<f32> = (0..n * n)
            .map(|k| ((i * 9 + k) as f32 * 0.61).sin())
            .collect();
        let name = d.join(format!("f{i}.npy"));
        write_npy(&name, &[n as u64, n as u64, 1], &v);
        faces.push(name.to_str().unwrap().to_string());
        cube_faces.push(texsample::Texture2d::from_r32f(n as u32, n as u32, &v).unwrap());
    }
    let cube = texsample::TextureCube::from_faces(cube_faces.try_into().unwrap()).unwrap();
    let m = 400;
    let dirs: Vec<f32> = (0..m * 3).map(|i| (i as f32 * 0.377).sin()).collect();
    let g: Vec<f32> = (0..m).map(|i| (i as f32 * 0.13).cos()).collect();
    let (dp, gp) = (d.join("dirs.npy"), d.join("g.npy"));
    write_npy(&dp, &[m as u64, 3], &dirs);
    write_npy(&gp, &[m as u64, 1], &g);
    let dv: Vec<glam::Vec3> = dirs.chunks(3).map(glam::Vec3::from_slice).collect();
    let gv: Vec<glam::Vec4> = g
        .iter()
        .map(|x| glam::Vec4::new(*x, 0.0, 0.0, 0.0))
        .collect();
    let lib = texsample::Cpu::new()
        .backward_cube(
            &cube,
            texsample::Filter::Linear,
            true,
            glam::Vec4::ZERO,
            &dv,
            &gv,
            texsample::Wrt::TexelsAndQueries,
        )
        .unwrap();
    let mut backends = vec!["cpu"];
    if common::gpu().is_some() {
        backends.push("gpu");
    }
    let list = faces.join(",");
    let p = |p: &Path| p.to_str().unwrap().to_string();
    for b in backends {
        let (dt, dq) = (d.join(format!("dt-{b}.npy")), d.join(format!("dq-{b}.npy")));
        let (ok, _, err) = texsample(&[
            "backward",
            "--faces",
            &list,
            "--seamless",
            "--queries",
            &p(&dp),
            "--grad-out",
            &p(&gp),
            "--out-texture",
            &p(&dt),
            "--out-queries",
            &p(&dq),
            "--backend",
            b,
        ]);
        assert!(ok, "{err}");
        let (shape, t) = read_npy(&dt);
        assert_eq!(shape, [6, n as u64, n as u64, 1]);
        assert_eq!(t, lib.texels, "{b}: texel gradient");
        let (shape, dqv) = read_npy(&dq);
        assert_eq!(shape, [m as u64, 3]);
        let lq: Vec<f32> = lib.queries.iter().flat_map(|v| v.to_array()).collect();
        assert_eq!(dqv, lq, "{b}: direction gradient");
    }
    // (N, 2) queries with a cube map: one line.
    let q2 = d.join("q2.npy");
    write_npy(&q2, &[2, 2], &[0.5f32; 4]);
    let (ok, _, err) = texsample(&[
        "backward",
        "--faces",
        &list,
        "--queries",
        &p(&q2),
        "--grad-out",
        &p(&gp),
        "--out-texture",
        &p(&d.join("never.npy")),
    ]);
    assert!(
        !ok && err.lines().count() == 1 && err.contains("directions"),
        "{err}"
    );
}

#[test]
fn latlong_from_the_command_line() {
    let d = dir("latlong");
    // An 8x4 panorama whose texel (x, y) holds x + 10 y in red.
    let tex: Vec<f32> = (0..32)
        .flat_map(|i| [(i % 8) as f32 + 10.0 * (i / 8) as f32, 0.0, 0.0, 1.0])
        .collect();
    write_npy(&d.join("p.npy"), &[4, 8, 4], &tex);
    // +z: u = 3/4, v = 1/2 (texel (6, 2)); -x: the seam (u = 1 -> texel 0); up: the first row;
    // the zero vector: 0.
    let dirs = [
        0.0f32, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
    ];
    write_npy(&d.join("d.npy"), &[4, 3], &dirs);
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let (ok, _, err) = texsample(&[
        "latlong",
        "--texture",
        &p("p.npy"),
        "--dirs",
        &p("d.npy"),
        "--out",
        &p("o.npy"),
        "--filter",
        "nearest",
        "--backend",
        "cpu",
    ]);
    assert!(ok, "{err}");
    let (shape, v) = read_npy(&d.join("o.npy"));
    assert_eq!(shape, [4, 4]);
    assert_eq!([v[0], v[4], v[8], v[12]], [26.0, 20.0, 4.0, 0.0]);
    let (ok, _, err) = texsample(&[
        "latlong",
        "--texture",
        &p("p.npy"),
        "--dirs",
        &p("p.npy"),
        "--out",
        &p("o2.npy"),
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    assert!(!d.join("o2.npy").exists());
}
