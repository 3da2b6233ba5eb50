//! Shape transforms: scale, then rotate (XYZ Euler degrees: about X, then Y, then Z), then
//! translate. Normals go through the inverse transpose; a mirroring transform (negative
//! determinant) also reverses the winding so triangles stay counter-clockwise seen from
//! their normal side.

use super::shapes::Geometry;
use glam::{Mat3, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translate: Vec3,
    /// Euler angles in degrees, applied about X first, then Y, then Z.
    pub rotate_deg: Vec3,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: Vec3::ZERO,
            rotate_deg: Vec3::ZERO,
            scale: Vec3::ONE,
        }
    }
}

impl Transform {
    /// The rotation matrix Rz · Ry · Rx.
    pub fn rotation(&self) -> Mat3 {
        let r = self.rotate_deg * (std::f32::consts::PI / 180.0);
        Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x)
    }

    /// The linear part R · S.
    pub fn linear(&self) -> Mat3 {
        self.rotation() * Mat3::from_diagonal(self.scale)
    }

    pub fn apply_point(&self, p: Vec3) -> Vec3 {
        self.linear() * p + self.translate
    }

    /// Transform `g` into world space in place.
    pub fn apply(&self, g: &mut Geometry) {
        let m = self.linear();
        let n = m.inverse().transpose();
        for p in &mut g.positions {
            *p = m * *p + self.translate;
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
}
