//! Small geometric helpers shared by every module.
//!
//! Conventions, stated once: lengths in metres, angles in radians; a pose is an
//! [`Isometry3<f64>`] `T` with `p_parent = T * p_local`; quaternions are (w, x, y, z).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

/// A rigid pose: rotation then translation, `p_parent = R p_local + t`.
pub type Pose = Isometry3<f64>;
/// A 3-vector in metres (or a direction when unit).
pub type Vec3 = Vector3<f64>;
/// A point in metres.
pub type Pt3 = Point3<f64>;

/// Pose from a position (m) and a unit quaternion given as (w, x, y, z).
pub fn pose_from_wxyz(position: [f64; 3], wxyz: [f64; 4]) -> Pose {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]));
    Isometry3::from_parts(Translation3::new(position[0], position[1], position[2]), q)
}

/// The (position, wxyz) of a pose, with w >= 0 so that the representation is unique.
pub fn pose_to_wxyz(pose: &Pose) -> ([f64; 3], [f64; 4]) {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    ([t.x, t.y, t.z], [s * q.w, s * q.i, s * q.j, s * q.k])
}

/// Pose whose local axes are the given orthonormal columns `x, y, z` (a right-handed frame)
/// placed at `origin`.
pub fn pose_from_axes(origin: Pt3, x: Vec3, y: Vec3, z: Vec3) -> Pose {
    let m = Matrix3::from_columns(&[x, y, z]);
    let r = Rotation3::from_matrix_eps(&m, 1e-12, 100, Rotation3::identity());
    Isometry3::from_parts(Translation3::from(origin.coords), UnitQuaternion::from_rotation_matrix(&r))
}

/// A unit vector perpendicular to `v` (any one; deterministic).
pub fn any_perpendicular(v: &Vec3) -> Unit<Vec3> {
    let a = if v.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    Unit::new_normalize(v.cross(&a))
}

/// Rotation about the axis `axis` (unit) by `angle` radians.
pub fn rotation_about(axis: &Unit<Vec3>, angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(axis, angle)
}

/// Degrees to radians.
pub const fn deg(d: f64) -> f64 {
    d * std::f64::consts::PI / 180.0
}

/// Millimetres to metres.
pub const fn mm(v: f64) -> f64 {
    v * 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wxyz_round_trip_keeps_the_pose() {
        let p = pose_from_wxyz([0.1, -0.2, 0.3], [0.5, 0.5, -0.5, 0.5]);
        let (t, q) = pose_to_wxyz(&p);
        let p2 = pose_from_wxyz(t, q);
        assert!((p.to_homogeneous() - p2.to_homogeneous()).norm() < 1e-12);
        assert!(q[0] >= 0.0);
    }

    #[test]
    fn axes_pose_maps_unit_vectors_to_columns() {
        let z = Vec3::new(0.0, 0.0, -1.0);
        let y = Vec3::new(0.0, 1.0, 0.0);
        let x = y.cross(&z);
        let p = pose_from_axes(Pt3::new(1.0, 2.0, 3.0), x, y, z);
        assert!((p.rotation * Vec3::z() - z).norm() < 1e-12);
        assert!((p.rotation * Vec3::x() - x).norm() < 1e-12);
        assert!((p * Pt3::origin() - Pt3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
    }
}
