//! Shape transforms: scale, then rotate (XYZ Euler degrees: about X, then Y, then Z), then
//! translate; or a general affine matrix. Normals go through the inverse transpose; a
//! mirroring transform (negative determinant) also reverses the winding so triangles stay
//! counter-clockwise seen from their normal side.

use super::shapes::Geometry;
use glam::{Mat3, Mat4, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translate: Vec3,
    /// Euler angles in degrees, applied about X first, then Y, then Z.
    pub rotate_deg: Vec3,
    pub scale: Vec3,
    /// An invertible affine matrix (last row 0 0 0 1); when set, it replaces translate,
    /// rotate and scale.
    pub matrix: Option<Mat4>,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: Vec3::ZERO,
            rotate_deg: Vec3::ZERO,
            scale: Vec3::ONE,
            matrix: None,
        }
    }
}

impl Transform {
    /// A transform by the affine matrix `m`.
    pub fn from_matrix(m: Mat4) -> Transform {
        Transform {
            matrix: Some(m),
            ..Default::default()
        }
    }

    /// The translation part.
    pub fn offset(&self) -> Vec3 {
        match &self.matrix {
            Some(m) => m.w_axis.truncate(),
            None => self.translate,
        }
    }

    /// The rotation matrix Rz · Ry · Rx.
    pub fn rotation(&self) -> Mat3 {
        let r = self.rotate_deg * (std::f32::consts::PI / 180.0);
        Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x)
    }

    /// The linear part: R · S, or the matrix's upper-left 3×3.
    pub fn linear(&self) -> Mat3 {
        match &self.matrix {
            Some(m) => Mat3::from_mat4(*m),
            None => self.rotation() * Mat3::from_diagonal(self.scale),
        }
    }

    pub fn apply_point(&self, p: Vec3) -> Vec3 {
        self.linear() * p + self.offset()
    }

    /// Transform `g` into world space in place.
    pub fn apply(&self, g: &mut Geometry) {
        let m = self.linear();
        let n = m.inverse().transpose();
        let t = self.offset();
        for p in &mut g.positions {
            *p = m * *p + t;
        }
        for v in &mut g.normals {
            *v = (n * *v).normalize_or_zero();
        }
        if m.determinant() < 0.0 {
            for t in &mut g.indices {
                t.swap(1, 2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::shapes::{cuboid, quad, tri_cross};

    #[test]
    fn rotation_order_x_then_y_then_z() {
        let t = Transform {
            rotate_deg: Vec3::new(90.0, 0.0, 0.0),
            ..Default::default()
        };
        assert!(t.apply_point(Vec3::Y).abs_diff_eq(Vec3::Z, 1e-6));
        // X by 90 (Y → Z), then Y by 90 (Z → X): Y ends at +X.
        let t = Transform {
            rotate_deg: Vec3::new(90.0, 90.0, 0.0),
            ..Default::default()
        };
        assert!(t.apply_point(Vec3::Y).abs_diff_eq(Vec3::X, 1e-6));
        // then Z by 90 (X → Y).
        let t = Transform {
            rotate_deg: Vec3::new(90.0, 90.0, 90.0),
            ..Default::default()
        };
        assert!(t.apply_point(Vec3::Y).abs_diff_eq(Vec3::Y, 1e-6));
    }

    #[test]
    fn scale_rotate_translate_order() {
        let t = Transform {
            translate: Vec3::new(1.0, 2.0, 3.0),
            rotate_deg: Vec3::new(0.0, 0.0, 90.0),
            scale: Vec3::new(2.0, 1.0, 1.0),
            matrix: None,
        };
        // (1,0,0) → scale (2,0,0) → Rz90 (0,2,0) → translate (1,4,3).
        assert!(t.apply_point(Vec3::X).abs_diff_eq(Vec3::new(1.0, 4.0, 3.0), 1e-6));
    }

    #[test]
    fn normals_use_inverse_transpose() {
        // A quad sheared by non-uniform scale keeps its normal perpendicular to the surface.
        let mut g = quad(1.0, 1.0);
        let t = Transform {
            rotate_deg: Vec3::new(45.0, 0.0, 0.0),
            scale: Vec3::new(1.0, 3.0, 1.0),
            ..Default::default()
        };
        t.apply(&mut g);
        let ng = tri_cross(&g.positions, &g.indices[0]).normalize();
        for n in &g.normals {
            assert!(n.abs_diff_eq(ng, 1e-5), "{n} vs {ng}");
        }
        // Box under a non-uniform scale + rotation: normals stay outward and unit length.
        let mut b = cuboid(Vec3::ONE);
        let t = Transform {
            rotate_deg: Vec3::new(10.0, 20.0, 30.0),
            scale: Vec3::new(1.0, 2.0, 0.5),
            translate: Vec3::ONE,
            matrix: None,
        };
        t.apply(&mut b);
        for tri in &b.indices {
            let ng = tri_cross(&b.positions, tri).normalize();
            let c = tri.iter().map(|&i| b.positions[i as usize]).sum::<Vec3>() / 3.0 - Vec3::ONE;
            assert!(ng.dot(c) > 0.0);
            for &i in tri {
                assert!(b.normals[i as usize].abs_diff_eq(ng, 1e-5));
            }
        }
    }

    #[test]
    fn mirroring_keeps_winding_consistent() {
        let mut g = quad(1.0, 1.0);
        Transform {
            scale: Vec3::new(-1.0, 1.0, 1.0),
            ..Default::default()
        }
        .apply(&mut g);
        for t in &g.indices {
            let ng = tri_cross(&g.positions, t);
            assert!(ng.dot(g.normals[t[0] as usize]) > 0.0);
        }
    }

    #[test]
    fn matrix_equals_trs_and_mirrors_consistently() {
        let trs = Transform {
            translate: Vec3::new(1.0, -2.0, 0.5),
            rotate_deg: Vec3::new(10.0, 20.0, 30.0),
            scale: Vec3::new(1.0, 2.0, 0.5),
            matrix: None,
        };
        let m = Mat4::from_translation(trs.translate) * Mat4::from_mat3(trs.linear());
        let mt = Transform::from_matrix(m);
        let (mut a, mut b) = (cuboid(Vec3::ONE), cuboid(Vec3::ONE));
        trs.apply(&mut a);
        mt.apply(&mut b);
        for (p, q) in a.positions.iter().zip(&b.positions) {
            assert!(p.abs_diff_eq(*q, 1e-5));
        }
        for (p, q) in a.normals.iter().zip(&b.normals) {
            assert!(p.abs_diff_eq(*q, 1e-5));
        }
        // A mirroring matrix with shear: winding follows the normals.
        let m = Mat4::from_cols_array(&[
            -1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 3.0, 0.0, 0.0, 1.0,
        ]);
        let mut g = cuboid(Vec3::ONE);
        Transform::from_matrix(m).apply(&mut g);
        for t in &g.indices {
            let ng = tri_cross(&g.positions, t);
            assert!(ng.dot(g.normals[t[0] as usize]) > 0.0);
            let c = t.iter().map(|&i| g.positions[i as usize]).sum::<Vec3>() / 3.0 - Vec3::new(3.0, 0.0, 0.0);
            assert!(ng.dot(c) > 0.0, "outward");
        }
    }
}
