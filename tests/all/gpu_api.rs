//! The GPU context: chunking at lowered limits, the GPU-resident call, very large textures, and
//! typed errors instead of panics.

use crate::common;

use common::*;
use glam::{Mat3, Vec2};
use texsample::prelude::*;
use texsample::{AnyBackend, Cpu, Error, Filter, Format, GpuOptions, Sampler, Texture2d, Wrap};

fn cpu_flat(tex: &Texture2d, s: &Sampler, q: &[Vec2]) -> Vec<f32> {
    let mut out = vec![0.0; q.len() * tex.format().channels()];
    Cpu::new().sample_2d_into(tex, s, q, &mut out).unwrap();
    out
}

/// Lowered limits force many chunks (256 queries of 16 bytes per binding; 3 workgroups of 64 per
/// dispatch), with a query count that is no multiple of either: results must not change.
#[test]
fn chunking_at_lowered_limits() {
    for opts in [
        GpuOptions {
            max_binding_bytes: Some(4096),
            ..Default::default()
        },
        GpuOptions {
            max_workgroups: Some(3),
            ..Default::default()
        },
    ] {
        let Some(gpu) = gpu_with(opts.clone()) else {
            return;
        };
        for format in [Format::Rgba32Float, Format::R32Float] {
            let chunk = gpu.chunk_queries(format.channels());
            let tex = random_texture(format, 33, 17, 4);
            let q = random_queries(10_001, -2.0, 3.0, 5);
            let s = Sampler::new(Filter::Linear, Wrap::Mirror);
            let t = gpu.upload_2d(&tex).unwrap();
            let mut out = vec![0.0; q.len() * format.channels()];
            // Twice: the second call reuses the buffers of the first.
            for _ in 0..2 {
                gpu.sample_2d_into(&t, &s, &q, &mut out).unwrap();
                let (d, _) = max_abs_diff(&out, &cpu_flat(&tex, &s, &q));
                println!(
                    "{opts:?} {}: chunk {chunk} queries, {} chunks, max diff {d:e}",
                    format.name(),
                    q.len().div_ceil(chunk as usize)
                );
                assert!(d <= 2e-6);
            }
            // 4096-byte bindings hold 512 queries (8 bytes each); 3 workgroups run 192.
            assert!(
                chunk <= 512,
                "the lowered limit was not applied: chunk {chunk}"
            );
        }
    }
}

/// The GPU-resident call: two lookups recorded into one encoder on caller-owned buffers and
/// submitted once; each result equals the CPU's.
#[test]
fn record_into_caller_encoder() {
    let Some(gpu) = gpu_with(GpuOptions {
        max_workgroups: Some(5),
        ..Default::default()
    }) else {
        return;
    };
    let dev = gpu.device();
    let q = random_queries(5_000, -1.0, 2.0, 6);
    let a = random_texture(Format::Rgba8Unorm, 20, 30, 7);
    let b = random_texture(Format::R32Float, 9, 4, 8);
    let (ta, tb) = (gpu.upload_2d(&a).unwrap(), gpu.upload_2d(&b).unwrap());
    use wgpu::util::DeviceExt;
    use wgpu::BufferUsages as U;
    let qbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&q),
        usage: U::STORAGE,
    });
    let mk = |size: u64, usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let (ra, rb) = (
        mk(q.len() as u64 * 16, U::STORAGE | U::COPY_SRC),
        mk(q.len() as u64 * 4, U::STORAGE | U::COPY_SRC),
    );
    let (ma, mb) = (
        mk(q.len() as u64 * 16, U::MAP_READ | U::COPY_DST),
        mk(q.len() as u64 * 4, U::MAP_READ | U::COPY_DST),
    );
    let sa = Sampler::new(Filter::Linear, Wrap::Repeat);
    let sb =
        Sampler::new(Filter::Nearest, Wrap::Border).with_matrix(Mat3::from_scale(Vec2::splat(1.5)));
    let mut enc = dev.create_command_encoder(&Default::default());
    gpu.record_sample_2d(&mut enc, &ta, &sa, &qbuf, &ra, q.len() as u64)
        .unwrap();
    gpu.record_sample_2d(&mut enc, &tb, &sb, &qbuf, &rb, q.len() as u64)
        .unwrap();
    enc.copy_buffer_to_buffer(&ra, 0, &ma, 0, None);
    enc.copy_buffer_to_buffer(&rb, 0, &mb, 0, None);
    gpu.queue().submit([enc.finish()]);
    let got_a: Vec<f32> = bytemuck::cast_slice(&gpu.read_buffer(&ma).unwrap()).to_vec();
    let got_b: Vec<f32> = bytemuck::cast_slice(&gpu.read_buffer(&mb).unwrap()).to_vec();
    let (da, _) = max_abs_diff(&got_a, &cpu_flat(&a, &sa, &q));
    let (db, _) = max_abs_diff(&got_b, &cpu_flat(&b, &sb, &q));
    println!("recorded lookups: max diff {da:e} (rgba8 linear), {db:e} (r32f nearest, matrix)");
    assert!(da <= 2e-6);
    // Nearest with a 1.5x matrix on a 9x4 texture: 1.5 * u is exact for these u (24-bit), so no
    // rounding difference can move a texel.
    assert_eq!(db, 0.0);
    // Misuse is an error, not a panic.
    let mut enc = dev.create_command_encoder(&Default::default());
    let small = mk(64, U::STORAGE);
    assert!(matches!(
        gpu.record_sample_2d(&mut enc, &ta, &sa, &qbuf, &small, 100),
        Err(Error::BufferTooSmall {
            buffer: "result",
            needed: 1600,
            got: 64,
            count: 100
        })
    ));
    let nostorage = mk(1 << 16, U::COPY_DST);
    assert!(matches!(
        gpu.record_sample_2d(&mut enc, &ta, &sa, &qbuf, &nostorage, 100),
        Err(Error::BufferUsage {
            buffer: "result",
            missing: "STORAGE"
        })
    ));
}

/// A texture larger than max_storage_buffer_binding_size (128 MiB on lavapipe): 4096 x 2560
/// rgba32float is 160 MiB. Texels live in a wgpu texture, so it samples like any other.
#[test]
fn texture_over_the_storage_binding_limit() {
    let Some(gpu) = gpu() else { return };
    let (w, h) = (4096u32, 2560u32);
    let bytes = (w * h) as u64 * 16;
    let limit = gpu.device().limits().max_storage_buffer_binding_size;
    println!("texture {bytes} bytes, storage binding limit {limit} bytes");
    let tex = random_texture(Format::Rgba32Float, w, h, 10);
    let q = random_queries(1 << 20, -0.5, 1.5, 11);
    let s = Sampler::new(Filter::Linear, Wrap::Clamp);
    let c = compare_backends(gpu, &tex, &s, &q, 1e-5);
    println!("max |gpu-cpu| {:e}", c.max_diff);
    assert!(c.max_diff <= 2e-6);
    if bytes <= limit {
        println!("note: this adapter's binding limit is above the texture size");
    }
}

/// The largest texture the adapter allows, on each axis, samples right; one texel more is a
/// typed error that names the limit.
#[test]
fn largest_texture_the_adapter_allows() {
    let Some(gpu) = gpu() else { return };
    let max = gpu.max_texture_size();
    println!("max texture size: {max}");
    let q = random_queries(1 << 16, -1.0, 2.0, 12);
    for (w, h) in [(max, 1), (1, max), (max, 64)] {
        let tex = random_texture(Format::Rgba8Unorm, w, h, 13);
        for s in [
            Sampler::new(Filter::Linear, Wrap::Repeat),
            Sampler::new(Filter::Nearest, Wrap::Mirror),
        ] {
            let c = compare_backends(gpu, &tex, &s, &q, 1e-5);
            println!(
                "{w}x{h} {}: max |gpu-cpu| {:e}",
                s.filter.name(),
                c.max_diff
            );
            assert!(c.max_diff <= 2e-6);
        }
    }
    if max < texsample::MAX_TEXTURE_SIZE {
        let tex = random_texture(Format::R32Float, max + 1, 1, 14);
        match gpu.upload_2d(&tex) {
            Err(e @ Error::TooLarge { .. }) => {
                println!("{e}");
                assert!(e.to_string().contains("max_texture_dimension_2d"));
            }
            other => panic!("expected TooLarge, got {other:?}"),
        }
    }
}

#[test]
fn errors_are_typed_values_on_both_backends() {
    let tex = random_texture(Format::Rgba32Float, 4, 4, 1);
    let q = [Vec2::ZERO; 3];
    let bad_matrix = Sampler::default().with_matrix(Mat3::from_cols_array(&[
        1., 0., 0.5, 0., 1., 0., 0., 0., 1.,
    ]));
    let nan_matrix = Sampler::default().with_matrix(Mat3::from_scale(Vec2::splat(f32::NAN)));
    type SampleFn<'a> = &'a dyn Fn(&Sampler, &mut [f32]) -> Result<(), Error>;
    let check = |b: SampleFn| {
        let mut short = vec![0.0; 11];
        assert!(matches!(
            b(&Sampler::default(), &mut short),
            Err(Error::OutputLength {
                expected: 12,
                got: 11
            })
        ));
        let mut out = vec![0.0; 12];
        let e = b(&bad_matrix, &mut out).unwrap_err();
        assert!(e.to_string().contains("bottom row"), "{e}");
        assert!(matches!(b(&nan_matrix, &mut out), Err(Error::BadMatrix(_))));
    };
    let cpu = Cpu::new();
    check(&|s, o| cpu.sample_2d_into(&tex, s, &q, o));
    if let Some(gpu) = gpu() {
        let t = gpu.upload_2d(&tex).unwrap();
        check(&|s, o| gpu.sample_2d_into(&t, s, &q, o));
        // A texture from another context.
        let other = gpu_with(GpuOptions::default()).unwrap();
        let mut out = vec![0.0; 12];
        assert_eq!(
            other.sample_2d_into(&t, &Sampler::default(), &q, &mut out),
            Err(Error::WrongDevice)
        );
        // Zero queries: nothing to do, no error.
        gpu.sample_2d_into(&t, &Sampler::default(), &[], &mut [])
            .unwrap();
    }
}

#[test]
fn bad_textures_are_typed_errors() {
    let e = Texture2d::from_r32f(0, 5, &[]).unwrap_err();
    assert_eq!(
        e,
        Error::ZeroSize {
            width: 0,
            height: 5,
            depth: 1
        }
    );
    println!("{e}");
    let e = Texture2d::from_rgba8(2, 2, &[0; 15]).unwrap_err();
    assert!(matches!(
        e,
        Error::DataLength {
            expected: 16,
            got: 15,
            ..
        }
    ));
    assert!(e.to_string().contains("needs exactly 16"), "{e}");
    let e = Texture2d::from_rgba32f_flat(texsample::MAX_TEXTURE_SIZE + 1, 1, &[]).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    assert!(Texture2d::from_r32f(texsample::MAX_TEXTURE_SIZE, 1, &vec![0.0; 1 << 15]).is_ok());
    let e = Texture2d::open("/nonexistent.png").unwrap_err();
    assert!(matches!(e, Error::Image { .. }), "{e}");
    assert!("sideways"
        .parse::<Wrap>()
        .unwrap_err()
        .to_string()
        .contains("repeat, mirror, clamp or border"));
    assert!(Texture2d::from_r32f(1, 1, &[1.0])
        .unwrap()
        .texel(1, 0)
        .is_none());
}

/// `AnyBackend` (the command line's run-time choice): a texture of the other backend is
/// `WrongDevice`; the CPU inside it is the CPU, bit for bit; the GPU inside it agrees with the
/// CPU within the tolerance of `sample2d_equivalence` (2e-6 on texels in [0, 1]: a device may
/// fuse the blend's multiply-adds; lavapipe gives 0).
#[test]
fn any_backend_holds_either_and_refuses_the_others_textures() {
    let Some(g) = gpu_with(GpuOptions::default()) else {
        return;
    };
    let tex = random_texture(Format::Rgba32Float, 9, 5, 3);
    let q = random_queries(1000, -1.0, 2.0, 4);
    let s = Sampler::new(Filter::Linear, Wrap::Mirror);
    let (on_cpu, on_gpu) = (AnyBackend::Cpu(Cpu::new()), AnyBackend::Gpu(g));
    let (tc, tg) = (
        on_cpu.upload_2d(&tex).unwrap(),
        on_gpu.upload_2d(&tex).unwrap(),
    );
    assert_eq!(on_cpu.sample_2d(&tg, &s, &q), Err(Error::WrongDevice));
    assert_eq!(on_gpu.sample_2d(&tc, &s, &q), Err(Error::WrongDevice));
    let a = on_cpu.sample_2d(&tc, &s, &q).unwrap();
    let b = on_gpu.sample_2d(&tg, &s, &q).unwrap();
    assert_eq!(a, Cpu::new().sample_2d(&tex, &s, &q).unwrap());
    let d = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0f32, f32::max);
    println!("AnyBackend gpu vs cpu: max diff {d:e} (tolerance 2e-6)");
    assert!(d <= 2e-6);
}

/// A device failure is `Error::Gpu`, and keeps wgpu's error as its source: here a query buffer
/// destroyed before the call (wgpu's validation refuses the bind group).
#[test]
fn gpu_failures_keep_the_wgpu_error_as_source() {
    let Some(g) = gpu_with(GpuOptions::default()) else {
        return;
    };
    let tex = g
        .upload_2d(&Texture2d::from_r32f(2, 2, &[0.0; 4]).unwrap())
        .unwrap();
    let mk = |size| {
        g.device().create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    };
    let (q, r) = (mk(8 * 64), mk(4 * 64));
    q.destroy();
    let mut enc = g.device().create_command_encoder(&Default::default());
    let e = g
        .record_sample_2d(&mut enc, &tex, &Sampler::default(), &q, &r, 64)
        .unwrap_err();
    println!("{e}");
    let Error::Gpu(ge) = &e else {
        panic!("expected Error::Gpu, got {e:?}")
    };
    use std::error::Error as _;
    assert!(e.source().is_some(), "Error::Gpu names its GpuError");
    let wgpu_error = ge.source().expect("the GpuError keeps wgpu's error");
    println!("source: {wgpu_error:?}");
    // The context still works afterwards.
    let out = g
        .sample_2d(&tex, &Sampler::default(), &[glam::Vec2::ZERO])
        .unwrap();
    assert_eq!(out[0].x, 0.0);
}
