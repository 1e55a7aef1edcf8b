//! Conversions between the wire's plain arrays and nalgebra types, for the edges of every node.

use nalgebra::{Isometry2, Matrix2, Matrix3, Vector2, Vector3};

/// `[x, y, yaw]` as an SE(2) isometry.
pub fn pose_to_isometry(pose: &[f64; 3]) -> Isometry2<f64> {
    Isometry2::new(Vector2::new(pose[0], pose[1]), pose[2])
}

/// An SE(2) isometry as `[x, y, yaw]`, yaw wrapped to (-π, π].
pub fn isometry_to_pose(iso: &Isometry2<f64>) -> [f64; 3] {
    [iso.translation.x, iso.translation.y, iso.rotation.angle()]
}

/// A 3-vector.
pub fn vector3(v: &[f64; 3]) -> Vector3<f64> {
    Vector3::from_column_slice(v)
}

/// A 3-vector as an array.
pub fn vector3_to_array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A 2-vector.
pub fn vector2(v: &[f64; 2]) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

/// A 2-vector as an array.
pub fn vector2_to_array(v: &Vector2<f64>) -> [f64; 2] {
    [v.x, v.y]
}

/// A row-major 3×3 array as a matrix.
pub fn matrix3(m: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(m)
}

/// A 3×3 matrix as a row-major array.
pub fn matrix3_to_array(m: &Matrix3<f64>) -> [f64; 9] {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[r * 3 + c] = m[(r, c)];
        }
    }
    out
}

/// A row-major 2×2 array as a matrix.
pub fn matrix2(m: &[f64; 4]) -> Matrix2<f64> {
    Matrix2::from_row_slice(m)
}

/// A 2×2 matrix as a row-major array.
pub fn matrix2_to_array(m: &Matrix2<f64>) -> [f64; 4] {
    [m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_major_round_trips_and_is_row_major() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        let m = matrix3(&a);
        assert_eq!(m[(0, 1)], 2.0);
        assert_eq!(m[(1, 0)], 4.0);
        assert_eq!(matrix3_to_array(&m), a);
        let b = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(matrix2(&b)[(0, 1)], 2.0);
        assert_eq!(matrix2_to_array(&matrix2(&b)), b);
    }

    #[test]
    fn pose_round_trips() {
        let p = [1.5, -2.0, 3.0];
        let q = isometry_to_pose(&pose_to_isometry(&p));
        for i in 0..3 {
            assert!((p[i] - q[i]).abs() < 1e-12);
        }
    }
}
