//! The planar study's desired trajectories `x_d(t)`, with analytic derivatives.

use crate::config::TrajectoryConfig;
use hri_loop::Desired;
use hri_loop::plant::Plan;
use nalgebra::Vector2;

impl TrajectoryConfig {
    /// `x_d(t)`, `ẋ_d(t)`, `ẍ_d(t)`.
    #[inline]
    pub fn at(&self, t: f64) -> Desired {
        match *self {
            TrajectoryConfig::Circle {
                centre_m,
                radius_m,
                angular_rate_rad_s: w,
                phase_rad,
            } => {
                let (s, c) = (w * t + phase_rad).sin_cos();
                let r = radius_m;
                Desired {
                    p: Vector2::new(centre_m[0] + r * c, centre_m[1] + r * s),
                    v: Vector2::new(-r * w * s, r * w * c),
                    a: Vector2::new(-r * w * w * c, -r * w * w * s),
                }
            }
            TrajectoryConfig::Fixed { position_m } => Desired {
                p: Vector2::from(position_m),
                v: Vector2::zeros(),
                a: Vector2::zeros(),
            },
        }
    }
}

impl Plan<2> for TrajectoryConfig {
    #[inline]
    fn at(&self, t: f64) -> Desired<2> {
        TrajectoryConfig::at(self, t)
    }
}
