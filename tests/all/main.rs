//! Every integration test of the library in one binary, one module per kernel or topic
//! (`cargo test --release` links wgpu and the library once, not once per file). Run one
//! module with `cargo test --release --test all -- plan::`.

#[macro_use]
mod common;

mod barycentric;
mod common_math;
mod cpu_simd;
mod cube_face;
mod cube_prefilter;
mod cube_sample;
mod cube_sample_backward;
mod cubic;
mod errors;
mod gpu_api;
mod house;
mod kernels_validate;
mod latlong;
mod mesh;
mod mipmap2d;
mod mipmap3d;
mod plan;
mod procedural;
mod properties;
mod sample2d_backward;
mod sample2d_equivalence;
mod sample2d_extremes;
mod sample2d_known;
mod sample2d_mip;
mod sample2d_mip_backward;
mod sample2d_mip_scenes;
mod sample2d_reference;
mod sample3d_backward;
mod scene;
mod sphere_map;
mod srgb;
mod textures;
mod volume;
