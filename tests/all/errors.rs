//! Errors carry their numbers: each `Bad*` category holds a typed problem with the values a
//! caller acts on (the bits given, the axis and its corners, the face and its size), and its
//! message says what to change. CPU only: the checks run once, before either backend.

use glam::{Mat3, Vec2, Vec3, Vec4};
use texsample::prelude::*;
use texsample::{
    Along, Bounds, BoundsProblem, Cpu, Error, Filter, Format, MatrixProblem, MipSampler,
    Procedural, ProceduralProblem, Sampler, SamplerProblem, Texture2d, Texture3d, TextureCube,
    TextureProblem,
};

fn texture(w: u32, h: u32) -> Texture2d {
    Texture2d::from_rgba32f(w, h, &vec![Vec4::ONE; (w * h) as usize]).unwrap()
}

#[test]
fn sampler_problems_carry_the_value_given() {
    let cpu = Cpu::new();
    let tex = texture(4, 4);
    let q = [Vec2::splat(0.5)];
    let mut out = [0.0f32; 4];
    let e = cpu
        .sample_2d_into(&tex, &Sampler::default().with_weight_bits(25), &q, &mut out)
        .unwrap_err();
    assert_eq!(e, Error::BadSampler(SamplerProblem::WeightBits { got: 25 }));
    assert!(e.to_string().contains("give 1 to 24"), "{e}");
    let shear = Mat3::from_cols_array(&[1., 0., 0.5, 0., 1., 0., 0., 0., 1.]);
    let e = cpu
        .sample_2d_into(&tex, &Sampler::default().with_matrix(shear), &q, &mut out)
        .unwrap_err();
    assert_eq!(
        e,
        Error::BadMatrix(MatrixProblem::NotAffine {
            dims: 2,
            bottom_row: vec![0.5, 0.0, 1.0]
        })
    );
    assert!(e.to_string().contains("(0, 0, 1)"), "{e}");
    for (ms, want) in [
        (
            MipSampler::new(Sampler::default()).with_max_aniso(17),
            SamplerProblem::MaxAniso { got: 17 },
        ),
        (
            MipSampler::new(Sampler::default()).with_lod_range(2.0, 1.0),
            SamplerProblem::LodRange { min: 2.0, max: 1.0 },
        ),
        (
            MipSampler::new(Sampler::default()).with_cone_scale(-1.0),
            SamplerProblem::ConeScale { got: -1.0 },
        ),
        (
            MipSampler::new(Sampler::new(Filter::CatmullRom, Default::default())),
            SamplerProblem::CubicFilter {
                lookup: "mip-mapped lookups",
                filter: Filter::CatmullRom,
            },
        ),
    ] {
        assert_eq!(ms.validate(), Err(Error::BadSampler(want)));
    }
}

#[test]
fn texture_bounds_and_procedural_problems_carry_their_numbers() {
    let mut faces: [Texture2d; 6] = std::array::from_fn(|_| texture(8, 8));
    faces[3] = texture(4, 4);
    assert_eq!(
        TextureCube::from_faces(faces).unwrap_err(),
        Error::BadTexture(TextureProblem::FacesDiffer {
            face: 3,
            side: 4,
            format: Format::Rgba32Float,
            first_side: 8,
            first_format: Format::Rgba32Float,
        })
    );
    assert_eq!(
        TextureCube::from_cross(&texture(8, 7)).unwrap_err(),
        Error::BadTexture(TextureProblem::CrossSize {
            width: 8,
            height: 7
        })
    );
    let e = Texture3d::from_slices(&[texture(4, 4), texture(4, 2)]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::BadTexture(TextureProblem::SlicesDiffer {
                slice: 1,
                size: [4, 2],
                ..
            })
        ),
        "{e}"
    );
    let e = Bounds::new(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE)
        .carve_map()
        .unwrap_err();
    assert_eq!(
        e,
        Error::BadBounds(BoundsProblem::Inverted {
            axis: 1,
            min: 2.0,
            max: 1.0
        })
    );
    assert!(
        e.to_string().contains("axis y") && e.to_string().contains("swap"),
        "{e}"
    );
    let e = Procedural::checker(0.0).validate().unwrap_err();
    assert_eq!(
        e,
        Error::BadProcedural(ProceduralProblem::Frequency { got: 0.0 })
    );
    let e = Procedural::stripes(1.0, Along::Direction(Vec3::ZERO))
        .validate()
        .unwrap_err();
    assert_eq!(
        e,
        Error::BadProcedural(ProceduralProblem::Direction { got: [0.0; 3] })
    );
}
