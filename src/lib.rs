//! glint: a wave-optical, spectral, polarimetric path tracer on Vulkan compute.
//!
//! Module map (imports flow downward only): `render` uses `wavefront`, `scene`, `film`;
//! `wavefront` uses `gpu`, `layout`, `kernels`; `analysis` (convergence runs, the double slit,
//! charts) uses `render`; everything may use `spectral` and `layout`.

pub mod analysis;
pub mod bsdf_tables;
pub mod denoise;
pub mod film;
pub mod gpu;
pub mod kernels;
pub mod layout;
pub mod profile;
pub mod render;
pub mod scene;
pub mod spectral;
#[cfg(test)]
mod test_dir;
pub mod wavefront;
