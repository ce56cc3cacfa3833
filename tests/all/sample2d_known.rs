//! Known answers, computed by hand from the conventions, on both backends: a 3x1 and a 2x2
//! texture, every wrap mode, texel indices from -n-1 to 2n.

use crate::common;

use common::sample_with;
use glam::{Vec2, Vec4};
use texsample::{Backend, Filter, Sampler, Texture2d, Wrap};

const BORDER: f32 = -1.0;

fn three_by_one() -> Texture2d {
    Texture2d::from_r32f(3, 1, &[10.0, 20.0, 30.0]).unwrap()
}

fn sampler(filter: Filter, wrap: Wrap) -> Sampler {
    Sampler::new(filter, wrap).with_border(Vec4::splat(BORDER))
}

/// Nearest at the center of texel i, for i = -4 ..= 6.
fn nearest_3x1<B: Backend>(b: &B) {
    let q: Vec<Vec2> = (-4..=6)
        .map(|i| Vec2::new((i as f32 + 0.5) / 3.0, 0.5))
        .collect();
    let expected: [(Wrap, [f32; 11]); 4] = [
        (
            Wrap::Repeat,
            [30., 10., 20., 30., 10., 20., 30., 10., 20., 30., 10.],
        ),
        (
            Wrap::Mirror,
            [30., 30., 20., 10., 10., 20., 30., 30., 20., 10., 10.],
        ),
        (
            Wrap::Clamp,
            [10., 10., 10., 10., 10., 20., 30., 30., 30., 30., 30.],
        ),
        (
            Wrap::Border,
            [-1., -1., -1., -1., 10., 20., 30., -1., -1., -1., -1.],
        ),
    ];
    for (wrap, want) in expected {
        let got: Vec<f32> = sample_with(b, &three_by_one(), &sampler(Filter::Nearest, wrap), &q)
            .iter()
            .map(|c| c.x)
            .collect();
        println!("{} nearest {}: {got:?}", b.describe(), wrap.name());
        assert_eq!(got, want, "{}", wrap.name());
    }
}

/// Linear at the boundary u = i/3 between texels i-1 and i, for i = -3 ..= 6: the average of
/// the two (wrapped) texels. i/3 is not exact in f32, so the weight is 1/2 within 2^-22, and the
/// result within 1e-5 of the hand value.
fn linear_3x1<B: Backend>(b: &B) {
    let q: Vec<Vec2> = (-3..=6).map(|i| Vec2::new(i as f32 / 3.0, 0.5)).collect();
    let expected: [(Wrap, [f32; 10]); 4] = [
        (
            Wrap::Repeat,
            [20., 15., 25., 20., 15., 25., 20., 15., 25., 20.],
        ),
        (
            Wrap::Mirror,
            [30., 25., 15., 10., 15., 25., 30., 25., 15., 10.],
        ),
        (
            Wrap::Clamp,
            [10., 10., 10., 10., 15., 25., 30., 30., 30., 30.],
        ),
        (
            Wrap::Border,
            [-1., -1., -1., 4.5, 15., 25., 14.5, -1., -1., -1.],
        ),
    ];
    for (wrap, want) in expected {
        let got: Vec<f32> = sample_with(b, &three_by_one(), &sampler(Filter::Linear, wrap), &q)
            .iter()
            .map(|c| c.x)
            .collect();
        println!("{} linear {}: {got:?}", b.describe(), wrap.name());
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 1e-5,
                "{}: got {got:?}, want {want:?}",
                wrap.name()
            );
        }
    }
}

/// A 2x2 texture, row v=0 = (1, 2), row v=1 = (4, 8). Every weight below is 0, 1/2 or 1 and
/// every coordinate exact in f32, so the answers are exact.
fn two_by_two<B: Backend>(b: &B) {
    let tex = Texture2d::from_r32f(2, 2, &[1.0, 2.0, 4.0, 8.0]).unwrap();
    let cases: [(Filter, Vec2, [f32; 4]); 5] = [
        // [repeat, mirror, clamp, border(-1)]
        (
            Filter::Linear,
            Vec2::new(0.5, 0.5),
            [3.75, 3.75, 3.75, 3.75],
        ),
        // x = y = -0.5: i0 = -1, weights 1/2.
        (
            Filter::Linear,
            Vec2::new(0.0, 0.0),
            [3.75, 1.0, 1.0, (1.0 - 3.0) / 4.0],
        ),
        // x = 1.5 (i0 = 1, a = 1/2), y = 0 (j0 = 0, b = 0).
        (Filter::Linear, Vec2::new(1.0, 0.25), [1.5, 2.0, 2.0, 0.5]),
        (Filter::Nearest, Vec2::new(0.75, 0.25), [2.0, 2.0, 2.0, 2.0]),
        // Texel (-1, 2).
        (
            Filter::Nearest,
            Vec2::new(-0.25, 1.25),
            [2.0, 4.0, 4.0, -1.0],
        ),
    ];
    for (filter, q, want) in cases {
        for (k, wrap) in Wrap::ALL.into_iter().enumerate() {
            let got = sample_with(b, &tex, &sampler(filter, wrap), &[q])[0].x;
            println!(
                "{} {} {} at {q}: {got}",
                b.describe(),
                filter.name(),
                wrap.name()
            );
            assert_eq!(got, want[k], "{} {} at {q}", filter.name(), wrap.name());
        }
    }
}

/// rgba8unorm unpacking and the 1-channel expansion (r, 0, 0, 1).
fn formats_unpack<B: Backend>(b: &B) {
    let tex = Texture2d::from_rgba8(2, 1, &[255, 0, 0, 255, 0, 255, 51, 0]).unwrap();
    let s = Sampler::new(Filter::Nearest, Wrap::Clamp);
    let got = sample_with(b, &tex, &s, &[Vec2::new(0.25, 0.5), Vec2::new(0.75, 0.5)]);
    assert_eq!(got[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
    // 51 * f32(1/255) is 0.2 + 1 ulp: the unpacking multiplies by the f32 nearest 1/255,
    // which is within 1 ulp of byte / 255 (0 and 255 come out exact).
    assert_eq!((got[1].x, got[1].y, got[1].w), (0.0, 1.0, 0.0));
    assert!((got[1].z - 0.2).abs() <= 0.2 * f32::EPSILON, "{}", got[1].z);
    let r = Texture2d::from_r32f(1, 1, &[0.625]).unwrap();
    assert_eq!(
        sample_with(b, &r, &s, &[Vec2::ZERO])[0],
        Vec4::new(0.625, 0.0, 0.0, 1.0)
    );
}

on_both_backends!(nearest_3x1, linear_3x1, two_by_two, formats_unpack);
