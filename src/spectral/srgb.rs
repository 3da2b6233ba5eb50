//! CIE XYZ → linear sRGB (docs/PHYSICS.md §2.3): the matrix derived from the sRGB primaries and
//! the D65 white (0.3127, 0.3290); D65 maps to (1, 1, 1). No OETF is applied here.

#[allow(clippy::excessive_precision)] // the values as printed in docs/PHYSICS.md §2.3
/// Row-major XYZ → linear sRGB matrix: `rgb[r] = Σ_c M[r][c] · xyz[c]`.
pub const XYZ_TO_LINEAR_SRGB: [[f32; 3]; 3] = [
    [3.2409699, -1.5373832, -0.4986108],
    [-0.9692436, 1.8759675, 0.0415551],
    [0.0556301, -0.2039770, 1.0569715],
];

/// Linear sRGB of an XYZ triple (no clamping, no OETF).
pub fn xyz_to_linear_srgb(xyz: [f32; 3]) -> [f32; 3] {
    let m = &XYZ_TO_LINEAR_SRGB;
    [0, 1, 2].map(|r| m[r][0] * xyz[0] + m[r][1] * xyz[1] + m[r][2] * xyz[2])
}

/// CIE XYZ of a linear sRGB triple: the inverse of [`XYZ_TO_LINEAR_SRGB`], in f64.
pub fn linear_srgb_to_xyz(rgb: [f32; 3]) -> [f32; 3] {
    use std::sync::OnceLock;
    static INVERSE: OnceLock<glam::DMat3> = OnceLock::new();
    // glam's matrices are column-major: the row-major table is the transpose of its columns.
    let inv = INVERSE.get_or_init(|| {
        glam::DMat3::from_cols_array_2d(&XYZ_TO_LINEAR_SRGB.map(|r| r.map(|v| v as f64)))
            .transpose()
            .inverse()
    });
    let v = *inv * glam::DVec3::new(rgb[0] as f64, rgb[1] as f64, rgb[2] as f64);
    [v.x as f32, v.y as f32, v.z as f32]
}

#[cfg(test)]
#[allow(clippy::excessive_precision, clippy::needless_range_loop)]
mod tests {
    use super::*;

    #[test]
    fn linear_srgb_returns_to_xyz_exactly() {
        for xyz in [[0.2f32, 0.5, 0.9], [1.0, 1.0, 1.0], [0.0, 0.3, 0.0]] {
            let back = linear_srgb_to_xyz(xyz_to_linear_srgb(xyz));
            for k in 0..3 {
                assert!((back[k] - xyz[k]).abs() < 1e-5, "{back:?} vs {xyz:?}");
            }
        }
    }
    use crate::spectral::{named, spectrum_to_xyz};

    fn rgb_of(name: &str) -> [f32; 3] {
        let xyz = spectrum_to_xyz(&named(name).unwrap());
        xyz_to_linear_srgb(xyz.map(|v| v as f32))
    }

    #[test]
    fn d65_is_white() {
        let rgb = rgb_of("D65");
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-3, "{rgb:?}");
        }
    }

    #[test]
    fn oracle_rgb_values() {
        // cie_srgb.txt (full 360-830 nm range, each spectrum normalised to Y = 1).
        // glint integrates over 380-780 nm only, which moves these by < 1e-3 (oracle:
        // truncation error ≤ 4.6e-4 relative in XYZ), hence the 2e-3 tolerance.
        let cases = [
            ("E", [1.205070, 0.948216, 0.908976]),
            ("D65", [1.000081, 0.999985, 0.999906]),
            ("A", [1.845401, 0.826038, 0.233255]),
        ];
        for (name, expect) in cases {
            let rgb = rgb_of(name);
            for k in 0..3 {
                assert!((rgb[k] - expect[k]).abs() < 2e-3, "{name}: {rgb:?} vs {expect:?}");
            }
        }
    }

    #[test]
    fn matrix_inverts_oracle_inverse() {
        // Oracle's linear sRGB → XYZ matrix; M · M⁻¹ must be the identity.
        let inv = [
            [0.4123908, 0.3575843, 0.1804808],
            [0.212639, 0.7151687, 0.0721923],
            [0.0193308, 0.1191948, 0.9505322],
        ];
        for c in 0..3 {
            let col = xyz_to_linear_srgb([inv[0][c], inv[1][c], inv[2][c]]);
            for r in 0..3 {
                let e = if r == c { 1.0 } else { 0.0 };
                assert!((col[r] - e).abs() < 1e-5, "{col:?}");
            }
        }
    }
}
