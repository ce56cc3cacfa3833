//! Every WGSL module the crate builds parses and validates with naga (no adapter needed), and
//! the values the WGSL and the Rust side must share are pinned to each other here.

use texsample::cpu::common;
use texsample::kernels::probe_common::ProbeInput;
use texsample::kernels::{self, sample2d::Uniforms as Sample2dUniforms};
use texsample::{Filter, Format, Wrap};

fn parse(name: &str, src: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| {
        panic!("{name}: {}", e.emit_to_string_with_path(src, name));
    });
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string_with_path(src, name)));
    module
}

#[test]
fn every_kernel_validates() {
    let sources = kernels::all_sources();
    // sample2d, cube_sample, sample1d, sample3d, mipmap2d, mipmap3d, sample2d_mip,
    // cube_prefilter, sample2d_backward, sample3d_backward, cube_sample_backward,
    // sample2d_mip_backward per format; probe_common, barycentric, cube_face, sphere_map,
    // procedural once.
    assert_eq!(sources.len(), 12 * Format::ALL.len() + 5);
    for (name, src) in &sources {
        let m = parse(name, src);
        let entry: Vec<_> = m.entry_points.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(
            entry,
            [kernels::ENTRY_POINT],
            "{name}: one entry point, `main`"
        );
        assert_eq!(
            m.entry_points[0].workgroup_size,
            [kernels::WORKGROUP_SIZE, 1, 1],
            "{name}: workgroup size must match kernels::WORKGROUP_SIZE"
        );
        println!("{name}: valid ({} lines)", src.lines().count());
    }
}

/// The integer value of a named `const` in the module.
fn const_value(m: &naga::Module, name: &str) -> f64 {
    let (_, c) = m
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no const {name} in common.wgsl"));
    match m.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v as f64,
        naga::Expression::Literal(naga::Literal::I32(v)) => v as f64,
        naga::Expression::Literal(naga::Literal::F32(v)) => v as f64,
        ref e => panic!("const {name} is not a literal: {e:?}"),
    }
}

#[test]
fn wgsl_constants_equal_rust_constants() {
    let m = parse(
        "sample2d/rgba8unorm",
        &kernels::sample2d::source(Format::Rgba8Unorm),
    );
    let pairs: [(&str, f64); 11] = [
        ("WRAP_REPEAT", Wrap::Repeat as u32 as f64),
        ("WRAP_MIRROR", Wrap::Mirror as u32 as f64),
        ("WRAP_CLAMP", Wrap::Clamp as u32 as f64),
        ("WRAP_BORDER", Wrap::Border as u32 as f64),
        ("FILTER_NEAREST", Filter::Nearest as u32 as f64),
        ("FILTER_LINEAR", Filter::Linear as u32 as f64),
        ("FIX_SCALE", common::FIX_SCALE as f64),
        ("FIX_HALF", common::FIX_HALF as f64),
        ("FIX_MASK", common::FIX_MASK as f64),
        ("WEIGHT_BITS_MAX", common::WEIGHT_BITS_MAX as f64),
        ("INV_255", common::INV_255 as f64),
    ];
    for (name, rust) in &pairs {
        let wgsl = const_value(&m, name);
        println!("{name}: wgsl {wgsl} rust {rust}");
        assert_eq!(wgsl, *rust, "{name} differs between common.wgsl and Rust");
    }
    assert_eq!(common::FIX_SCALE, 2f32.powi(29));
    assert_eq!(common::FIX_HALF, 1 << 28);
    assert_eq!(common::FIX_MASK, (1 << 29) - 1);
    assert_eq!(common::WEIGHT_BITS_MAX, 24);
    assert_eq!(common::INV_255, 1.0f32 / 255.0);
    assert_eq!(common::INV_255.to_bits(), 0x3b808081);
    let p = parse("probe_common", &kernels::probe_common::source());
    assert_eq!(
        const_value(&p, "PROBE_OUTPUTS"),
        kernels::probe_common::PROBE_OUTPUTS as f64
    );
}

/// Member names and byte offsets of a WGSL struct.
fn struct_layout(m: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    for (_, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                return (
                    members
                        .iter()
                        .map(|mm| (mm.name.clone().unwrap(), mm.offset))
                        .collect(),
                    *span,
                );
            }
        }
    }
    panic!("no struct {name}");
}

fn check_layout(m: &naga::Module, wgsl: &str, rust: &[(&str, usize)], rust_size: usize) {
    let (members, span) = struct_layout(m, wgsl);
    let rust: Vec<(String, u32)> = rust
        .iter()
        .map(|(n, o)| (n.to_string(), *o as u32))
        .collect();
    println!("{wgsl}: wgsl {members:?} size {span}; rust {rust:?} size {rust_size}");
    assert_eq!(
        members, rust,
        "{wgsl}: member names/offsets differ from Rust"
    );
    assert_eq!(span as usize, rust_size, "{wgsl}: size differs from Rust");
}

#[test]
fn uniform_structs_match_rust() {
    for f in Format::ALL {
        let m = parse(f.name(), &kernels::sample2d::source(f));
        check_layout(
            &m,
            "Params",
            &Sample2dUniforms::layout(),
            std::mem::size_of::<Sample2dUniforms>(),
        );
    }
    let b = parse("barycentric", &kernels::barycentric::source());
    check_layout(
        &b,
        "Vertex",
        &kernels::barycentric::GpuVertex::layout(),
        std::mem::size_of::<kernels::barycentric::GpuVertex>(),
    );
    check_layout(
        &b,
        "Query",
        &kernels::barycentric::GpuBaryQuery::layout(),
        std::mem::size_of::<kernels::barycentric::GpuBaryQuery>(),
    );
    check_layout(
        &b,
        "Result",
        &kernels::barycentric::GpuBaryResult::layout(),
        std::mem::size_of::<kernels::barycentric::GpuBaryResult>(),
    );
    check_layout(
        &b,
        "BaryParams",
        &kernels::barycentric::BaryUniforms::layout(),
        std::mem::size_of::<kernels::barycentric::BaryUniforms>(),
    );
    use texsample::BaryStatus as S;
    for (name, st) in [
        ("BARY_INSIDE", S::Inside),
        ("BARY_OUTSIDE", S::Outside),
        ("BARY_DEGENERATE", S::Degenerate),
        ("BARY_BEHIND", S::Behind),
        ("BARY_NONFINITE", S::NonFinite),
        ("BARY_NO_TRIANGLE", S::NoTriangle),
    ] {
        assert_eq!(const_value(&b, name), st as u32 as f64, "{name}");
        assert_eq!(S::from_code(st as u32), st);
    }
    for f in Format::ALL {
        let m = parse("cube_sample", &kernels::cube_sample::source(f));
        check_layout(
            &m,
            "CubeParams",
            &kernels::cube_sample::Uniforms::layout(),
            std::mem::size_of::<kernels::cube_sample::Uniforms>(),
        );
    }
    let c = parse("cube_face", &kernels::cube_face::source());
    check_layout(
        &c,
        "CubeOut",
        &kernels::cube_face::FaceCoord::layout(),
        std::mem::size_of::<kernels::cube_face::FaceCoord>(),
    );
    assert_eq!(const_value(&c, "CUBE_NONE"), common::CUBE_NONE as f64);
    for (i, f) in texsample::CubeFace::ALL.iter().enumerate() {
        assert_eq!(*f as u32, i as u32);
        assert_eq!(texsample::CubeFace::from_layer(i as u32), Some(*f));
    }
    assert_eq!(texsample::CubeFace::from_layer(common::CUBE_NONE), None);
    let p = parse("probe_common", &kernels::probe_common::source());
    check_layout(
        &p,
        "ProbeInput",
        &ProbeInput::layout(),
        std::mem::size_of::<ProbeInput>(),
    );
}

#[test]
fn override_names_match_pipeline_key() {
    let m = parse("sample2d", &kernels::sample2d::source(Format::Rgba32Float));
    let mut wgsl: Vec<String> = m
        .overrides
        .iter()
        .filter_map(|(_, o)| o.name.clone())
        .collect();
    let key = kernels::sample2d::Key::new(Format::Rgba32Float, &Default::default());
    let mut rust: Vec<String> = key.constants().iter().map(|(n, _)| n.to_string()).collect();
    wgsl.sort();
    rust.sort();
    println!("overrides: wgsl {wgsl:?}, rust {rust:?}");
    assert_eq!(wgsl, rust);
}

#[test]
fn volume_and_procedural_kernels_match_rust() {
    for f in Format::ALL {
        let m = parse("sample1d", &kernels::sample1d::source(f));
        check_layout(
            &m,
            "Params",
            &kernels::sample1d::Uniforms::layout(),
            std::mem::size_of::<kernels::sample1d::Uniforms>(),
        );
        let m = parse("sample3d", &kernels::sample3d::source(f));
        check_layout(
            &m,
            "Params",
            &kernels::sample3d::Uniforms::layout(),
            std::mem::size_of::<kernels::sample3d::Uniforms>(),
        );
        let mut wgsl: Vec<String> = m
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        let tex = texsample::Texture3d::from_r32f(1, 1, 1, &[0.0]).unwrap();
        let d = kernels::sample3d::Sample3d::new(
            tex.format(),
            [tex.width(), tex.height(), tex.depth()],
            &Default::default(),
            None,
        );
        let mut rust: Vec<String> = d
            .key
            .constants()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        wgsl.sort();
        rust.sort();
        assert_eq!(wgsl, rust, "sample3d overrides");
    }
    let m = parse("procedural", &kernels::procedural::source());
    check_layout(
        &m,
        "Params",
        &kernels::procedural::Uniforms::layout(),
        std::mem::size_of::<kernels::procedural::Uniforms>(),
    );
    use texsample::cpu::procedural as p;
    for (name, v) in [
        ("PROC_STRIPES", p::PROC_STRIPES),
        ("PROC_CHECKER", p::PROC_CHECKER),
        ("PROC_NOISE", p::PROC_NOISE),
        ("AXIS_DIRECTION", p::AXIS_DIRECTION),
    ] {
        assert_eq!(const_value(&m, name), v as f64, "{name}");
    }
    for k in texsample::ProceduralKind::ALL {
        let name = ["PROC_STRIPES", "PROC_CHECKER", "PROC_NOISE"][k as usize];
        assert_eq!(const_value(&m, name), k as u32 as f64, "{name}");
    }
}

#[test]
fn mipmap_kernel_matches_rust() {
    for f in Format::ALL {
        let m = parse("mipmap2d", &kernels::mipmap2d::source(f));
        check_layout(
            &m,
            "Params",
            &kernels::mipmap2d::Uniforms::layout(),
            std::mem::size_of::<kernels::mipmap2d::Uniforms>(),
        );
        check_layout(
            &m,
            "Tap",
            &kernels::mipmap2d::Tap::layout(),
            std::mem::size_of::<kernels::mipmap2d::Tap>(),
        );
        let m = parse("mipmap3d", &kernels::mipmap3d::source(f));
        check_layout(
            &m,
            "Params",
            &kernels::mipmap3d::Uniforms::layout(),
            std::mem::size_of::<kernels::mipmap3d::Uniforms>(),
        );
        check_layout(
            &m,
            "Tap",
            &kernels::mipmap2d::Tap::layout(),
            std::mem::size_of::<kernels::mipmap2d::Tap>(),
        );
    }
}

#[test]
fn sample2d_mip_kernel_matches_rust() {
    use texsample::kernels::sample2d_mip;
    use texsample::{LodFrom, MipSampler};
    for f in Format::ALL {
        let m = parse("sample2d_mip", &sample2d_mip::source(f));
        check_layout(
            &m,
            "Params",
            &sample2d_mip::Uniforms::layout(),
            std::mem::size_of::<sample2d_mip::Uniforms>(),
        );
    }
    let m = parse("sample2d_mip", &sample2d_mip::source(Format::Rgba32Float));
    let mut wgsl: Vec<String> = m
        .overrides
        .iter()
        .filter_map(|(_, o)| o.name.clone())
        .collect();
    let d = sample2d_mip::Sample2dMip::new(
        Format::Rgba32Float,
        [4, 4],
        3,
        &MipSampler::new(Default::default()),
        LodFrom::Grad,
    );
    let mut rust: Vec<String> = d
        .key
        .constants()
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    wgsl.sort();
    rust.sort();
    println!("overrides: wgsl {wgsl:?}, rust {rust:?}");
    assert_eq!(wgsl, rust);
    // The lod constants of common.wgsl and their Rust twins, and the query forms' discriminants.
    let pairs: [(&str, f64); 8] = [
        ("LOD_FRAC_BITS", common::LOD_FRAC_BITS as f64),
        ("LOD_ONE", common::LOD_ONE as f64),
        ("LOD_STEP", common::LOD_STEP as f64),
        ("LOD_NEG_INF", common::LOD_NEG_INF as f64),
        ("LOD_POS_INF", common::LOD_POS_INF as f64),
        ("LOD_LIMIT", common::LOD_LIMIT as f64),
        ("MAX_ANISO", common::MAX_ANISO as f64),
        ("LOD_FROM_CONE", LodFrom::Cone as u32 as f64),
    ];
    for (name, rust) in &pairs {
        let wgsl = const_value(&m, name);
        println!("{name}: wgsl {wgsl} rust {rust}");
        assert_eq!(wgsl, *rust, "{name} differs between the WGSL and Rust");
    }
    assert_eq!(
        const_value(&m, "LOD_FROM_GRAD"),
        LodFrom::Grad as u32 as f64
    );
    assert_eq!(
        const_value(&m, "LOD_FROM_LEVEL"),
        LodFrom::Level as u32 as f64
    );
    assert_eq!(common::LOD_ONE, 1 << common::LOD_FRAC_BITS);
    assert_eq!(common::LOD_STEP, 1.0 / common::LOD_ONE as f32);
    assert_eq!(common::LOD_LIMIT, texsample::LOD_RANGE);
    // inv_taps: the literals are 1 / n correctly rounded, in both languages.
    for n in 1..=16 {
        assert_eq!(common::inv_taps(n), 1.0f32 / n as f32, "inv_taps({n})");
    }
}

#[test]
fn cube_prefilter_and_cube_lod_match_rust() {
    use texsample::kernels::{cube_prefilter, cube_sample};
    for f in Format::ALL {
        let m = parse("cube_prefilter", &cube_prefilter::source(f));
        check_layout(
            &m,
            "Params",
            &cube_prefilter::Uniforms::layout(),
            std::mem::size_of::<cube_prefilter::Uniforms>(),
        );
        let (_, size) = struct_layout(&m, "Sums");
        assert_eq!(size as u64, cube_prefilter::RESULT_STRIDE);
    }
    let m = parse("cube_sample", &cube_sample::source(Format::Rgba8Unorm));
    let mut wgsl: Vec<String> = m
        .overrides
        .iter()
        .filter_map(|(_, o)| o.name.clone())
        .collect();
    let d = cube_sample::CubeSample::new(
        Format::Rgba8Unorm,
        4,
        Filter::Linear,
        true,
        Default::default(),
    )
    .with_mips(3, Filter::Nearest);
    let mut rust: Vec<String> = d
        .key
        .constants()
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    wgsl.sort();
    rust.sort();
    assert_eq!(wgsl, rust);
}

#[test]
fn sample2d_backward_kernel_matches_rust() {
    use kernels::sample2d_backward as b;
    for f in Format::ALL {
        let m = parse("sample2d_backward", &b::source(f));
        check_layout(
            &m,
            "Params",
            &b::Uniforms::layout(),
            std::mem::size_of::<b::Uniforms>(),
        );
        let mut wgsl: Vec<String> = m
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        let d = b::Sample2dBackward::new(f, [2, 2], &Default::default(), true, 1.0, 1);
        let mut rust: Vec<String> = d
            .key
            .constants()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        wgsl.sort();
        rust.sort();
        assert_eq!(wgsl, rust, "sample2d_backward overrides");
    }
}

#[test]
fn sample3d_backward_kernel_matches_rust() {
    use kernels::sample3d_backward as b;
    for f in Format::ALL {
        let m = parse("sample3d_backward", &b::source(f));
        check_layout(
            &m,
            "Params",
            &b::Uniforms::layout(),
            std::mem::size_of::<b::Uniforms>(),
        );
        let mut wgsl: Vec<String> = m
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        let d = b::Sample3dBackward::new(f, [2, 2, 2], &Default::default(), true, 1.0, 1);
        let mut rust: Vec<String> = d
            .key
            .constants()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        wgsl.sort();
        rust.sort();
        assert_eq!(wgsl, rust, "sample3d_backward overrides");
    }
}

#[test]
fn cube_sample_backward_kernel_matches_rust() {
    use kernels::cube_sample_backward as b;
    for f in Format::ALL {
        let m = parse("cube_sample_backward", &b::source(f));
        check_layout(
            &m,
            "Params",
            &b::Uniforms::layout(),
            std::mem::size_of::<b::Uniforms>(),
        );
        let mut wgsl: Vec<String> = m
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        let d = b::CubeSampleBackward::new(
            f,
            2,
            texsample::Filter::Linear,
            true,
            glam::Vec4::ZERO,
            true,
            1.0,
            1,
        );
        let mut rust: Vec<String> = d
            .key
            .constants()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        wgsl.sort();
        rust.sort();
        assert_eq!(wgsl, rust, "cube_sample_backward overrides");
    }
}

#[test]
fn sample2d_mip_backward_kernel_matches_rust() {
    use kernels::sample2d_mip_backward as b;
    for f in Format::ALL {
        let m = parse("sample2d_mip_backward", &b::source(f));
        check_layout(
            &m,
            "Params",
            &b::Uniforms::layout(),
            std::mem::size_of::<b::Uniforms>(),
        );
        let mut wgsl: Vec<String> = m
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        let s = texsample::MipSampler::new(texsample::Sampler::default());
        let d =
            b::Sample2dMipBackward::new(f, [4, 4], 3, &s, texsample::LodFrom::Grad, true, 1.0, 1);
        let mut rust: Vec<String> = d
            .key
            .constants()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        wgsl.sort();
        rust.sort();
        assert_eq!(wgsl, rust, "sample2d_mip_backward overrides");
    }
}
