//! Host-side spectral data and colorimetry (docs/PHYSICS.md §2).
//!
//! Every spectrum lives on the renderer's grid: [`SPECTRUM_SAMPLES`] = 401 samples,
//! 380..=780 nm at 1 nm ([`crate::scene::model`] holds the constants).
//!
//! Normalisation convention of glint (used everywhere on the host):
//!
//! ```text
//! XYZ = Σ w_i S(λ_i) cmf(λ_i) / Σ w_i ȳ(λ_i)      (trapezoid weights w on the 1 nm grid)
//! ```
//!
//! so the constant spectrum 1 ("E") has Y = 1, and the named illuminants and blackbodies
//! returned here are scaled to Y = 1: a D65 light of scale k has luminance k.
//!
//! One concept per file: [`data`] (embedded CIE tables), [`grid`] (wavelength grid and
//! interpolation), [`cmf`], [`illuminant`], [`blackbody`], [`table`] (user tables and
//! constants), [`xyz`] (integration), [`srgb`] (XYZ → linear sRGB), [`ior`] (optical
//! constants, Cauchy, Sellmeier), [`uplift`] (RGB → spectrum, Smits 1999).
//!
//! [`SPECTRUM_SAMPLES`]: crate::scene::model::SPECTRUM_SAMPLES

pub mod blackbody;
pub mod cmf;
pub mod data;
pub mod emission_cdf;
pub mod grid;
pub mod illuminant;
pub mod ior;
pub mod srgb;
pub mod table;
pub mod uplift;
pub mod xyz;

pub use blackbody::{blackbody, planck_radiance};
pub use cmf::cie_cmf;
pub use grid::{eval, wavelength_nm};
pub use illuminant::{named, NAMED_SPECTRA};
pub use ior::{cauchy, named_ior, sellmeier, IOR_NAMES};
pub use srgb::{linear_srgb_to_xyz, xyz_to_linear_srgb, XYZ_TO_LINEAR_SRGB};
pub use table::{constant, from_table};
pub use uplift::{emission_white, rgb_to_emission_spectrum, rgb_to_spectrum, rgb_uplift};
pub use xyz::{luminance, normalised_to_unit_luminance, spectrum_to_xyz};
