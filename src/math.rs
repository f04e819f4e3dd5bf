//! Where glam and nalgebra meet.
//!
//! glam (`DVec3`, `DQuat`) is the geometry type everywhere: positions,
//! velocities, attitudes, parry3d queries (parry3d-f64 0.31 speaks glam 0.33).
//! nalgebra is used only for the small matrices of the Kalman filters
//! ([`crate::control::kalman`]), which never leave that module except through
//! the conversions below.

use glam::DVec3;
use nalgebra::Vector3;

/// glam -> nalgebra.
pub fn to_na(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra -> glam.
pub fn to_glam(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trip() {
        let v = glam::DVec3::new(1.0, -2.0, 3.5);
        assert_eq!(super::to_glam(&super::to_na(v)), v);
    }
}
