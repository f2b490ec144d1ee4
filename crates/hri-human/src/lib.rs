//! Human limb models for physical human-robot interaction (Section 2.3 and 4 of the paper).
//!
//! The human holds the end effector and pushes it towards the motion they intend, `x_d`
//! (eq. (3), the full mass-damper-spring limb):
//!
//! ```text
//! M_H ẍ + C_H ẋ + G_H (x − x_d) = −f_H        (3)
//!         C_H ẋ + G_H (x − x_d) = −f_H        (4)  (the simplified model used in Section 4)
//! ```
//!
//! Note that the damping acts on the absolute velocity `ẋ`, not on `ẋ − ẋ_d`: a human following a
//! moving target with (4) resists the motion itself. This is what the paper writes, and what
//! [`SimplifiedLimb`] implements.
//!
//! `f_H` is the force the human applies *to the robot* (it enters (1) with a plus sign).
//!
//! The gains may vary in time and with the state ([`LimbGains`]); the paper's choice is
//! [`PaperGains`]: `C_H = K_in C_h`, `G_H = K_in G_h` with the onset ramp `K_in = 1 − exp(−m²t²)`
//! and `C_h = diag(21 − 20 sin ẋ_i)`, `G_h = diag(201 − 200 sin ẋ_i)`.
//!
//! # Example
//!
//! ```
//! use hri_human::{HumanLimb, HumanSignals, PaperGains, SimplifiedLimb};
//! use nalgebra::Vector2;
//!
//! let human = SimplifiedLimb::new(PaperGains::paper());
//! let s = HumanSignals {
//!     t: 10.0,
//!     x: Vector2::new(1.1, 0.6),
//!     x_dot: Vector2::zeros(),
//!     x_ddot: Vector2::zeros(),
//!     x_d: Vector2::new(1.5, 1.0),
//! };
//! let f = human.force(&s);
//! // At rest, the human pulls the end effector towards x_d.
//! assert!(f[0] > 0.0 && f[1] > 0.0);
//! ```

use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Configuration errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HumanConfigError {
    /// A value out of its range: the field and the value ([`hri_config::ValueError`]).
    #[error(transparent)]
    Value(#[from] hri_config::ValueError),
    /// A modulated gain would become non-positive: `offset − |amplitude|` must be `> 0`.
    #[error(
        "`{field}_offset{unit}` = {offset} − |`{field}_amplitude{unit}`| = {amplitude} must be finite and > 0 for a passive limb"
    )]
    GainNotPositive {
        /// Which gain: `"damping"` or `"stiffness"`.
        field: String,
        /// The unit suffix of both fields (`"_n_s_m"`, `"_n_m"`).
        unit: &'static str,
        /// Offset.
        offset: f64,
        /// Amplitude.
        amplitude: f64,
    },
}

/// What the human limb sees at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanSignals<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// End-effector position `x` (m).
    pub x: SVector<f64, N>,
    /// End-effector velocity `ẋ` (m/s).
    pub x_dot: SVector<f64, N>,
    /// End-effector acceleration `ẍ` (m/s²); only the full model (3) uses it.
    pub x_ddot: SVector<f64, N>,
    /// The human's intended position `x_d` (m).
    pub x_d: SVector<f64, N>,
}

/// A human limb producing the interaction force `f_H` on the robot.
///
/// The force splits as `f_H = f_0 − M_H ẍ`: a limb with mass adds inertia to the robot, which a
/// simulator must solve together with the plant rather than feed back a stale `ẍ`.
pub trait HumanLimb<const N: usize> {
    /// The part of `f_H` that does not depend on `ẍ`: `f_0 = −C_H ẋ − G_H (x − x_d)`.
    fn force_static(&self, s: &HumanSignals<N>) -> SVector<f64, N>;

    /// The limb inertia `M_H(t)` of eq. (3) (kg); zero for the simplified model (4).
    fn limb_inertia(&self, _t: f64) -> SMatrix<f64, N, N> {
        SMatrix::zeros()
    }

    /// The interaction force `f_H = f_0 − M_H ẍ`, eqs. (3)/(4).
    fn force(&self, s: &HumanSignals<N>) -> SVector<f64, N> {
        self.force_static(s) - self.limb_inertia(s.t) * s.x_ddot
    }
}

/// Damping and stiffness of a limb, `C_H(t, ẋ)` (N·s/m) and `G_H(t, ẋ)` (N/m), diagonal.
pub trait LimbGains<const N: usize> {
    /// Diagonals of `(C_H, G_H)` at time `t` and velocity `ẋ`.
    fn gains(&self, t: f64, x_dot: &SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>);
}

/// Constant diagonal gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantGains<const N: usize> {
    /// Diagonal of `C_H` (N·s/m).
    pub damping: SVector<f64, N>,
    /// Diagonal of `G_H` (N/m).
    pub stiffness: SVector<f64, N>,
}

impl<const N: usize> LimbGains<N> for ConstantGains<N> {
    fn gains(&self, _t: f64, _x_dot: &SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.damping, self.stiffness)
    }
}

/// The onset ramp `K_in(t) = 1 − exp(−m²t²)` of Section 4, computed as `−expm1(−m²t²)` so that
/// it is accurate for small `t` and exactly 0 at `t = 0` (the paper writes the same function as
/// `(exp(m²t²) − 1)/exp(m²t²)`, which overflows for large `t`).
#[inline]
pub fn onset_ramp(m_per_s: f64, t: f64) -> f64 {
    let a = m_per_s * t;
    let a2 = a * a;
    // Past a² = 40, exp(−a²) < 4.3e-18 is below half an ulp of 1, so −expm1(−a²) rounds to
    // exactly 1: the same value without the libm call for all but the first moments.
    if a2 > 40.0 { 1.0 } else { -(-a2).exp_m1() }
}

/// The paper's gains (Section 4): `C_H = K_in C_h`, `G_H = K_in G_h` with
/// `C_h = diag(c₀ − c₁ sin ẋ_i)`, `G_h = diag(g₀ − g₁ sin ẋ_i)` and the ramp [`onset_ramp`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperGains {
    /// Ramp rate `m` of `K_in` (1/s); the paper's 0.3.
    pub ramp_rate_per_s: f64,
    /// `c₀` (N·s/m); the paper's 21.
    pub damping_offset_n_s_m: f64,
    /// `c₁` (N·s/m); the paper's 20.
    pub damping_amplitude_n_s_m: f64,
    /// `g₀` (N/m); the paper's 201.
    pub stiffness_offset_n_m: f64,
    /// `g₁` (N/m); the paper's 200.
    pub stiffness_amplitude_n_m: f64,
    /// A factor applied to both gains (1 in the paper; e.g. 5 for a stiffening human).
    #[serde(default = "one")]
    pub gain_scale: f64,
}

fn one() -> f64 {
    1.0
}

impl PaperGains {
    /// The values of Section 4: `m = 0.3`, `C_h = 21 − 20 sin ẋ`, `G_h = 201 − 200 sin ẋ`.
    pub fn paper() -> Self {
        Self {
            ramp_rate_per_s: 0.3,
            damping_offset_n_s_m: 21.0,
            damping_amplitude_n_s_m: 20.0,
            stiffness_offset_n_m: 201.0,
            stiffness_amplitude_n_m: 200.0,
            gain_scale: 1.0,
        }
    }

    /// Check that every value is finite, the ramp rate and scale positive, and both gains stay
    /// positive for every velocity.
    pub fn validate(&self) -> Result<(), HumanConfigError> {
        hri_config::positive("ramp_rate_per_s", self.ramp_rate_per_s)?;
        hri_config::positive("gain_scale", self.gain_scale)?;
        for (field, unit, o, a) in [
            (
                "damping",
                "_n_s_m",
                self.damping_offset_n_s_m,
                self.damping_amplitude_n_s_m,
            ),
            (
                "stiffness",
                "_n_m",
                self.stiffness_offset_n_m,
                self.stiffness_amplitude_n_m,
            ),
        ] {
            if !(o.is_finite() && a.is_finite() && o - a.abs() > 0.0) {
                return Err(HumanConfigError::GainNotPositive {
                    field: field.to_string(),
                    unit,
                    offset: o,
                    amplitude: a,
                });
            }
        }
        Ok(())
    }
}

impl<const N: usize> LimbGains<N> for PaperGains {
    #[inline]
    fn gains(&self, t: f64, x_dot: &SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        // sin ẋ first: ẋ comes from the state, through the kinematics, while the ramp depends on
        // the time alone and can be computed while the sines finish.
        let s = x_dot.map(f64::sin);
        let k = onset_ramp(self.ramp_rate_per_s, t) * self.gain_scale;
        (
            s.map(|si| k * (self.damping_offset_n_s_m - self.damping_amplitude_n_s_m * si)),
            s.map(|si| k * (self.stiffness_offset_n_m - self.stiffness_amplitude_n_m * si)),
        )
    }
}

/// The simplified limb of eq. (4): `f_H = −C_H ẋ − G_H (x − x_d)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifiedLimb<G> {
    /// The gain schedule.
    pub gains: G,
}

impl<G> SimplifiedLimb<G> {
    /// A limb with the given gains.
    pub fn new(gains: G) -> Self {
        Self { gains }
    }
}

impl<const N: usize, G: LimbGains<N>> HumanLimb<N> for SimplifiedLimb<G> {
    #[inline]
    fn force_static(&self, s: &HumanSignals<N>) -> SVector<f64, N> {
        let (c, g) = self.gains.gains(s.t, &s.x_dot);
        -(c.component_mul(&s.x_dot) + g.component_mul(&(s.x - s.x_d)))
    }
}

/// The full limb of eq. (3): `f_H = −M_H ẍ − C_H ẋ − G_H (x − x_d)`, with a constant diagonal
/// limb mass `M_H` (kg) and the damping and stiffness of any [`LimbGains`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullLimb<G, const N: usize> {
    /// The gain schedule.
    pub gains: G,
    /// Diagonal of `M_H` (kg).
    pub mass_kg: SVector<f64, N>,
}

impl<const N: usize, G: LimbGains<N>> HumanLimb<N> for FullLimb<G, N> {
    fn force_static(&self, s: &HumanSignals<N>) -> SVector<f64, N> {
        let (c, g) = self.gains.gains(s.t, &s.x_dot);
        -(c.component_mul(&s.x_dot) + g.component_mul(&(s.x - s.x_d)))
    }

    fn limb_inertia(&self, _t: f64) -> SMatrix<f64, N, N> {
        SMatrix::from_diagonal(&self.mass_kg)
    }
}

/// The human's wrench on a pose task (**beyond the paper**): the position's limb `P` on axes
/// 0-2, and the limb model (4) on the orientation with gains of its own `O` (N·m·s/rad,
/// N·m/rad; time-varying like the paper's translational ones, the sines then of the angular
/// velocity):
///
/// ```text
/// τ_H = −C_H,o ω − G_H,o log(R R_dᵀ)
/// ```
///
/// with the orientations carried as the pose task's signals carry them (rows 3-5 of `x`, `x_d`
/// rotation vectors against one frame, of `x_dot` the angular velocity `ω`, world axes): the
/// person turns the tool back towards the plan's orientation along the shortest rotation. The
/// limb has no rotational inertia (its mass, with [`FullLimb`] as `P`, acts on the position).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseLimb<P, O> {
    /// The limb on the position's axes.
    pub position: P,
    /// The gains `C_H,o`, `G_H,o` of the orientation's model (4).
    pub orientation: O,
}

impl<P: HumanLimb<3>, O: LimbGains<3>> HumanLimb<6> for PoseLimb<P, O> {
    fn force_static(&self, s: &HumanSignals<6>) -> SVector<f64, 6> {
        let p = |v: &SVector<f64, 6>| Vector3::new(v[0], v[1], v[2]);
        let o = |v: &SVector<f64, 6>| Vector3::new(v[3], v[4], v[5]);
        let f = self.position.force_static(&HumanSignals {
            t: s.t,
            x: p(&s.x),
            x_dot: p(&s.x_dot),
            x_ddot: p(&s.x_ddot),
            x_d: p(&s.x_d),
        });
        let omega = o(&s.x_dot);
        let (c, g) = self.orientation.gains(s.t, &omega);
        let away = hri_so3::log(&(hri_so3::exp(&o(&s.x)) * hri_so3::exp(&o(&s.x_d)).transpose()));
        let tau = -(c.component_mul(&omega) + g.component_mul(&away));
        SVector::<f64, 6>::from_fn(|i, _| if i < 3 { f[i] } else { tau[i - 3] })
    }

    fn limb_inertia(&self, t: f64) -> SMatrix<f64, 6, 6> {
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.position.limb_inertia(t));
        m
    }
}

/// A user-supplied limb: any closure `(signals) → f_0`, with no inertia.
pub struct ClosureLimb<F>(pub F);

impl<const N: usize, F: Fn(&HumanSignals<N>) -> SVector<f64, N>> HumanLimb<N> for ClosureLimb<F> {
    fn force_static(&self, s: &HumanSignals<N>) -> SVector<f64, N> {
        (self.0)(s)
    }
}

/// Build constant gains from per-axis lists, checking lengths and signs (N·s/m, N/m).
pub fn constant_gains<const N: usize>(
    damping_n_s_m: &[f64],
    stiffness_n_m: &[f64],
) -> Result<ConstantGains<N>, HumanConfigError> {
    Ok(ConstantGains {
        damping: per_axis("damping_n_s_m", damping_n_s_m)?,
        stiffness: per_axis("stiffness_n_m", stiffness_n_m)?,
    })
}

/// Read a per-axis list of non-negative finite values into a vector.
pub fn per_axis<const N: usize>(
    field: &str,
    values: &[f64],
) -> Result<SVector<f64, N>, HumanConfigError> {
    Ok(SVector::from(hri_config::axes::<N>(
        field,
        values,
        hri_config::non_negative,
    )?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use proptest::prelude::*;

    fn sig(t: f64, x: Vector2<f64>, xd: Vector2<f64>, v: Vector2<f64>) -> HumanSignals<2> {
        HumanSignals {
            t,
            x,
            x_dot: v,
            x_ddot: Vector2::zeros(),
            x_d: xd,
        }
    }

    #[test]
    fn ramp_starts_at_zero_and_saturates() {
        assert_eq!(onset_ramp(0.3, 0.0), 0.0);
        assert!((onset_ramp(0.3, 1e-4) - 9e-10).abs() < 1e-18);
        assert_eq!(onset_ramp(0.3, 1e6), 1.0);
        assert!((onset_ramp(0.3, 10.0) - (1.0 - (-9.0f64).exp())).abs() < 1e-15);
        // The saturated branch returns exactly what −expm1(−a²) rounds to, on both sides of it.
        for i in 0..2000 {
            let t = 15.0 + i as f64 * 0.01;
            let a = 0.3 * t;
            assert_eq!(onset_ramp(0.3, t), -(-a * a).exp_m1(), "t = {t}");
        }
    }

    #[test]
    fn paper_gains_match_the_formula() {
        let g = PaperGains::paper();
        let v = Vector2::new(0.3, -0.5);
        let (c, k) = LimbGains::<2>::gains(&g, 4.0, &v);
        let kin = 1.0 - (-(0.3f64 * 4.0).powi(2)).exp();
        assert!((c[0] - kin * (21.0 - 20.0 * 0.3f64.sin())).abs() < 1e-12);
        assert!((k[1] - kin * (201.0 - 200.0 * (-0.5f64).sin())).abs() < 1e-12);
    }

    #[test]
    fn no_force_at_start() {
        let h = SimplifiedLimb::new(PaperGains::paper());
        let f = h.force(&sig(
            0.0,
            Vector2::new(1.0, 0.0),
            Vector2::new(2.0, 1.0),
            Vector2::new(1.0, 1.0),
        ));
        assert_eq!(f, Vector2::zeros());
    }

    #[test]
    fn invalid_paper_gains_are_named() {
        let mut g = PaperGains::paper();
        g.damping_amplitude_n_s_m = 30.0;
        assert!(g.validate().unwrap_err().to_string().contains("damping"));
        let mut g = PaperGains::paper();
        g.ramp_rate_per_s = f64::NAN;
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .contains("ramp_rate_per_s")
        );
        assert!(per_axis::<2>("stiffness_n_m", &[1.0]).is_err());
        assert!(
            per_axis::<2>("stiffness_n_m", &[1.0, -2.0])
                .unwrap_err()
                .to_string()
                .contains("[1]")
        );
    }

    #[test]
    fn full_limb_adds_inertial_force() {
        let g = ConstantGains {
            damping: Vector2::new(1.0, 1.0),
            stiffness: Vector2::new(2.0, 2.0),
        };
        let limb = FullLimb {
            gains: g,
            mass_kg: Vector2::new(3.0, 4.0),
        };
        let mut s = sig(1.0, Vector2::zeros(), Vector2::zeros(), Vector2::zeros());
        s.x_ddot = Vector2::new(1.0, -1.0);
        assert_eq!(limb.force(&s), Vector2::new(-3.0, 4.0));
    }

    proptest! {
        #[test]
        fn simplified_limb_is_passive_wrt_intention(
            t in 0.0..100.0f64, dx in -1.0..1.0f64, dy in -1.0..1.0f64,
        ) {
            // At rest, the force points from x towards x_d (gains positive).
            let h = SimplifiedLimb::new(PaperGains::paper());
            let x = Vector2::new(1.0, 1.0);
            let xd = x + Vector2::new(dx, dy);
            let f = h.force(&sig(t, x, xd, Vector2::zeros()));
            prop_assert!(f.dot(&(xd - x)) >= 0.0);
        }
    }
}
