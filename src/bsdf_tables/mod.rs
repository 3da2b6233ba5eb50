//! Host-side tables of BSDFs, uploaded into the `spectra` buffer at
//! `GpuMaterial::table_offset` (see `layout.rs`).
//!
//! * [`harvey_shack`]: the Harvey–Shack rough conductor / dielectric (docs/PHYSICS.md §6.4): the V4
//!   reciprocal factor τ(μ) per wavelength and the transmission normalisation N_T(μ).

pub mod classical;
pub mod harvey_shack;
#[doc(hidden)]
pub mod thickness_noise;
pub mod thin_film;

pub use harvey_shack::{harvey_shack_table_len, harvey_shack_tables};
