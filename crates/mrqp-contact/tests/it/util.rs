//! Small helpers shared by the test modules.

use mrqp_spatial::{Mat3, Se3, Vec3};
use mrqp_test_support::SplitMix64;

/// Draws of the contact tests from the workspace's seeded generator, so failures reproduce.
pub trait RngExt {
    fn vec3(&mut self, scale: f64) -> Vec3;
    fn unit(&mut self) -> Vec3;
    fn rotation(&mut self) -> Mat3;
    fn placement(&mut self, scale: f64) -> Se3;
}

impl RngExt for SplitMix64 {
    fn vec3(&mut self, scale: f64) -> Vec3 {
        Vec3::from_array(self.symmetric(scale))
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v * (1.0 / n);
            }
        }
    }
    fn rotation(&mut self) -> Mat3 {
        let axis = self.unit();
        Mat3::from_axis_angle(axis, self.range(-3.0, 3.0))
    }
    fn placement(&mut self, scale: f64) -> Se3 {
        Se3::new(self.rotation(), self.vec3(scale))
    }
}

pub fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
    (a - b).max_abs() <= tol
}
