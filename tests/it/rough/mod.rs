//! `rough_conductor` and `rough_dielectric` (src/scene/materials/rough.rs): the Harvey–Shack
//! lobes (coherent and partially coherent) and ray-optics' Beckmann microfacets.
mod harvey_shack;
mod harvey_shack_pc;
mod microfacet;
