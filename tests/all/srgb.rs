//! rgba8unorm-srgb (`Format::Rgba8UnormSrgb`): the decode table against the transfer function
//! in f64, the encode's nearest code, filtering after decoding (against the f64 reference and
//! against the wrong order), the GPU's lookups equal to the CPU's (2D by every filter and wrap,
//! mip levels by lod, cubes), mip levels filtered in linear light, and images read by what they
//! are. (Every test that runs over `Format::ALL` runs this format too.)

use crate::common;
use glam::{Vec2, Vec4};
use texsample::conventions::{srgb_decode, srgb_encode, SRGB_DECODE_BITS};
use texsample::prelude::*;
use texsample::reference::srgb_decode_f64;
use texsample::{
    ColorSpace, Cpu, Filter, Format, Gpu, LevelQuery, MipQueries, MipSampler, Sampler, Texture2d,
    Wrap,
};

/// Every code's table entry is the f32 nearest the transfer function (f64 formula): within
/// half an f32 ulp of it (`<= 0.5` ulp; the table was made from 50-digit values, so the f64
/// formula's own ~1e-16 error could only matter at a tie, which none is).
#[test]
fn decode_table_is_the_transfer_function() {
    let mut worst = 0.0f64;
    for c in 0..=255u8 {
        let exact = srgb_decode_f64(c as f64 / 255.0);
        let t = srgb_decode(c);
        assert_eq!(t.to_bits(), SRGB_DECODE_BITS[c as usize]);
        let ulp = if t == 0.0 {
            f32::from_bits(1) as f64
        } else {
            (f32::from_bits(t.to_bits() + 1) - t) as f64
        };
        worst = worst.max((t as f64 - exact).abs() / ulp);
    }
    println!("sRGB decode table vs f64: largest difference {worst:.3} ulp (f32)");
    assert!(worst <= 0.5, "{worst}");
    assert_eq!((srgb_decode(0), srgb_decode(255)), (0.0, 1.0));
}

/// `srgb_encode` is the nearest code: it inverts the decode (all 256 codes come back), and on
/// 100,000 random values in [-0.1, 1.1] equals the brute-force nearest code in f64 (ties, none
/// seen, take the lower); NaN and negatives give 0, above 1 gives 255.
#[test]
fn encode_is_the_nearest_code() {
    for c in 0..=255u8 {
        assert_eq!(srgb_encode(srgb_decode(c)), c);
    }
    let mut rng = fastrand::Rng::with_seed(4);
    for _ in 0..100_000 {
        let v = rng.f32() * 1.2 - 0.1;
        let want = (0..=255u8)
            .min_by(|&a, &b| {
                let d = |c: u8| (srgb_decode(c) as f64 - v as f64).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert_eq!(srgb_encode(v), want, "{v}");
    }
    assert_eq!(
        [f32::NAN, -1.0, 0.0, 2.0, f32::INFINITY].map(srgb_encode),
        [0, 0, 0, 255, 255]
    );
}

/// Bilinear between a black and a white texel at their midpoint is half the light (0.5), not
/// the decode of the halfway code (sRGB 127.5 -> about 0.212): the Vulkan order (decode, then
/// filter). And on a random 64 x 48 sRGB texture, the CPU's bilinear lookups equal the f64
/// reference (decoding by the formula, not the table) within 1e-6 (the table's rounding,
/// 0.5 ulp, and the f32 weights' 2^-24 relative, on values up to 1).
#[test]
fn filtering_follows_decoding() {
    let cpu = Cpu::new();
    let t = Texture2d::from_srgba8(2, 1, &[0, 0, 0, 255, 255, 255, 255, 255]).unwrap();
    let s = Sampler::new(Filter::Linear, Wrap::Clamp);
    let r = cpu.sample_2d(&t, &s, &[Vec2::new(0.5, 0.5)]).unwrap();
    println!("black | white at the midpoint: {:?}", r[0]);
    assert!((r[0].x - 0.5).abs() < 1e-6, "{:?}", r[0]);
    let t = common::random_texture(Format::Rgba8UnormSrgb, 64, 48, 2);
    let q = common::random_queries(20_000, -0.2, 1.2, 3);
    let mut worst = 0.0f64;
    for wrap in Wrap::ALL {
        let s = Sampler::new(Filter::Linear, wrap);
        let got = cpu.sample_2d(&t, &s, &q).unwrap();
        for (g, q) in got.iter().zip(&q) {
            let want = texsample::reference::sample_2d_uv(&t, &s, q.as_dvec2());
            worst = worst.max((g.as_dvec4() - want).abs().max_element());
        }
    }
    println!("sRGB bilinear vs the f64 reference: largest difference {worst:.2e}");
    assert!(worst <= 1e-6, "{worst}");
}

/// The GPU reads rgba8unorm-srgb as the CPU does, bit for bit on lavapipe (the same table in the
/// WGSL prelude): 2D lookups by nearest, bilinear and the three cubics in every wrap, mip levels
/// by lod (trilinear), and a cube (seamless bilinear).
#[test]
fn gpu_reads_srgb_as_the_cpu() {
    let Some(_) = common::gpu() else { return };
    let (cpu, gpu) = (Cpu::new(), Gpu::new().unwrap());
    let t = common::random_texture(Format::Rgba8UnormSrgb, 37, 29, 6);
    let q = common::random_queries(5_000, -0.3, 1.3, 7);
    let (tc, tg) = (cpu.upload_2d(&t).unwrap(), gpu.upload_2d(&t).unwrap());
    let mut n = 0;
    for filter in Filter::ALL {
        for wrap in Wrap::ALL {
            let s = Sampler::new(filter, wrap).with_border(Vec4::new(0.2, 0.4, 0.6, 0.8));
            let a = cpu.sample_2d(&tc, &s, &q).unwrap();
            let b = gpu.sample_2d(&tg, &s, &q).unwrap();
            let bits = |v: &[Vec4]| {
                v.iter()
                    .flat_map(|c| c.to_array().map(f32::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&a), bits(&b), "{filter:?} {wrap:?}");
            n += a.len();
        }
    }
    let chain = cpu.mip_chain_2d(&t).unwrap();
    let lods: Vec<LevelQuery> = q
        .iter()
        .enumerate()
        .map(|(i, &uv)| LevelQuery {
            uv,
            lod: (i % 60) as f32 / 10.0 - 0.5,
        })
        .collect();
    let ms =
        MipSampler::new(Sampler::new(Filter::Linear, Wrap::Repeat)).with_mip_filter(Filter::Linear);
    let (mc, mg) = (
        cpu.upload_mip_2d(&chain).unwrap(),
        gpu.upload_mip_2d(&chain).unwrap(),
    );
    let mut a = vec![0.0f32; q.len() * 4];
    let mut b = vec![0.0f32; q.len() * 4];
    cpu.sample_2d_mip_into(&mc, &ms, MipQueries::Level(&lods), &mut a)
        .unwrap();
    gpu.sample_2d_mip_into(&mg, &ms, MipQueries::Level(&lods), &mut b)
        .unwrap();
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    println!(
        "sRGB: GPU = CPU bit for bit on {n} 2D lookups and {} mip lookups",
        q.len()
    );
}

/// A mip level of an sRGB texture averages in linear light and encodes back: a 2 x 2 of two
/// black and two white texels becomes sRGB 188 (linear 0.5), not 128 (the bytes' mean); on a
/// random texture every level-1 texel is the nearest code to the mean of its four decoded
/// texels (exactly `srgb_encode` of the box filter).
#[test]
fn mip_levels_filter_in_linear_light() {
    let t = Texture2d::from_srgba8(
        2,
        2,
        &[
            0, 0, 0, 255, 255, 255, 255, 255, 0, 0, 0, 255, 255, 255, 255, 255,
        ],
    )
    .unwrap();
    let cpu = Cpu::new();
    let chain = cpu.mip_chain_2d(&t).unwrap();
    let l1 = &chain.levels()[1];
    assert_eq!(l1.format(), Format::Rgba8UnormSrgb);
    assert_eq!(&l1.as_bytes()[..3], &[188, 188, 188]);
    let t = common::random_texture(Format::Rgba8UnormSrgb, 16, 16, 8);
    let l1 = cpu.mip_chain_2d(&t).unwrap().levels()[1].clone();
    let mut off = 0;
    for y in 0..8 {
        for x in 0..8 {
            let m = (0..4)
                .map(|k| t.texel(2 * x + k % 2, 2 * y + k / 2).unwrap())
                .sum::<Vec4>()
                / 4.0;
            let want = [srgb_encode(m.x), srgb_encode(m.y), srgb_encode(m.z)];
            let got = &l1.as_bytes()[4 * (y * 8 + x) as usize..][..3];
            off += want.iter().zip(got).filter(|(a, b)| a != b).count();
        }
    }
    println!("sRGB mip level 1: {off} of 192 channels off the nearest code of the linear mean");
    // The chain's filter is the kernels' (its own f32 operation order): allow a code off
    // where the mean lies within rounding of a midpoint.
    assert!(off <= 2, "{off}");
}

/// Images by what they are: an 8-bit RGB PNG reads as rgba8unorm-srgb, an 8-bit gray PNG as
/// rgba8unorm (linear), a float EXR as rgba32float; `ColorSpace::Linear` reads the RGB PNG as
/// rgba8unorm and `Srgb` the gray one as rgba8unorm-srgb; `Srgb` on the EXR is an error naming
/// the file.
#[test]
fn images_read_by_what_they_are() {
    let d = std::env::temp_dir().join(format!("texsample-srgb-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([10, 120, 250]))
        .save(d.join("c.png"))
        .unwrap();
    image::GrayImage::from_pixel(4, 4, image::Luma([77]))
        .save(d.join("g.png"))
        .unwrap();
    image::Rgb32FImage::from_pixel(4, 4, image::Rgb([0.5, 1.5, 2.0]))
        .save(d.join("f.exr"))
        .unwrap();
    let f = |p: &str, s: ColorSpace| Texture2d::open_as(d.join(p), s).map(|t| t.format());
    assert_eq!(
        f("c.png", ColorSpace::Auto).unwrap(),
        Format::Rgba8UnormSrgb
    );
    assert_eq!(f("g.png", ColorSpace::Auto).unwrap(), Format::Rgba8Unorm);
    assert_eq!(f("f.exr", ColorSpace::Auto).unwrap(), Format::Rgba32Float);
    assert_eq!(f("c.png", ColorSpace::Linear).unwrap(), Format::Rgba8Unorm);
    assert_eq!(
        f("g.png", ColorSpace::Srgb).unwrap(),
        Format::Rgba8UnormSrgb
    );
    let e = f("f.exr", ColorSpace::Srgb).unwrap_err().to_string();
    println!("{e}");
    assert!(e.contains("f.exr") && e.contains("8-bit"), "{e}");
    let c = Texture2d::open(d.join("c.png"))
        .unwrap()
        .texel(0, 0)
        .unwrap();
    assert!((c.y - srgb_decode_f64(120.0 / 255.0) as f32).abs() < 1e-7);
    std::fs::remove_dir_all(&d).ok();
}
