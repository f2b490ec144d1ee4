//! Rotations for the whole pose of a pHRI task (**beyond the paper**, whose task is a planar
//! position): the exponential and logarithm of SO(3), the Jacobian of the logarithm, rotations
//! checked from what a user writes (a matrix or a quaternion), and the orientation error with
//! its rate. No Euler angles: every orientation is a rotation matrix `R ∈ SO(3)`, and every
//! orientation error a rotation vector `ω = θ n` (`θ ∈ [0, π]` about the unit axis `n`).
//!
//! ```text
//! exp(ω)   = I + (sin θ / θ) [ω]× + ((1 − cos θ) / θ²) [ω]×²                 (Rodrigues)
//! log(R)   = θ n,  θ = atan2(‖vee(R)‖, (tr R − 1)/2),  vee(R) = sin θ · n
//! Jlog(R)  = I + ½ [ω]× + (1/θ² − cot(θ/2)/(2θ)) [ω]×²,   ω = log(R)
//! Jexp(ω)  = I − ((1 − cos θ)/θ²) [ω]× + ((θ − sin θ)/θ³) [ω]×²
//! ```
//!
//! Orientation errors and angular velocities are in world axes (the frame of a
//! `LOCAL_WORLD_ALIGNED` Jacobian and of the human's torque): [`OrientationError`] is
//! `log(R_m Rᵀ)`, and [`Displaced`] moves a rotation by a world-axes rotation vector.
//!
//! `Jlog` is the derivative of the log under a perturbation on the right (in the rotated
//! frame): `log(R exp(δ)) = log(R) + Jlog(R) δ + O(δ²)`; `Jexp` is its inverse at `ω`
//! (`exp(ω + δ) = exp(ω) exp(Jexp(ω) δ + O(δ²))`). Both are Pinocchio's `Jlog3` and `Jexp3`, and
//! `exp` / `log` its `exp3` / `log3`; the fixtures of `tests/fixtures` hold them to 1e-12.
//!
//! nalgebra's `Rotation3::scaled_axis` is not used for the log: it gives the zero vector at
//! exactly `π` and below ~1e-8 rad (its axis is normalised against a threshold), and loses
//! digits near `π`; its quaternions serve the conversions.
//!
//! The branches: near `θ = 0` the coefficients are their Taylor series (no `0/0`); near `θ = π`
//! the axis comes from the symmetric part of `R` (where `vee(R)` vanishes with `sin θ`), its sign
//! from `vee(R)`; at exactly `π`, where both signs give the same rotation, the axis's component
//! of largest magnitude is made positive.

mod trig;

pub use trig::sin_cos;

use hri_config::{Problem, ValueError};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// Below this angle (rad) the coefficients are their Taylor series: at `θ = 1e-3` the series'
/// first neglected terms are below 1e-19 and the closed forms' cancellation is still 1e-10.
const SERIES_BELOW_RAD: f64 = 1e-3;

/// Where `log` takes the axis from the symmetric part: `cos θ` below this (`θ` above ~2.69 rad),
/// where `sin θ` (the size of `vee(R)`) is small enough to lose digits of the axis.
const SYMMETRIC_BELOW_COS: f64 = -0.9;

/// The largest `|RᵀR − I|` entry a matrix given as a rotation may have: a matrix written to
/// seven significant digits passes; what is accepted is then projected onto SO(3).
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// `[ω]×`, the cross-product matrix: `[ω]× v = ω × v`.
#[inline]
pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// `[ω]×² = ωωᵀ − |ω|² I` (`theta2 = |ω|²`), without the matrix product.
#[inline]
fn hat_squared(w: &Vector3<f64>, theta2: f64) -> Matrix3<f64> {
    w * w.transpose() - Matrix3::identity() * theta2
}

/// The vector of a matrix's antisymmetric part, `((m₃₂ − m₂₃)/2, (m₁₃ − m₃₁)/2, (m₂₁ − m₁₂)/2)`:
/// the inverse of [`hat`] on antisymmetric matrices, and `sin θ · n` of a rotation.
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// The scalar coefficients of `exp`, `Jexp` / `J_l` and `J̇_l` at one angle `θ`, from one
/// `sin_cos(θ/2)` and without `0/0` near 0: `a = sin θ/θ`, `b = (1 − cos θ)/θ²`,
/// `c = (θ − sin θ)/θ³`, and `(db/dθ)/θ`, `(dc/dθ)/θ` (for [`left_jacobian_rate`]).
#[derive(Debug, Clone, Copy)]
struct Coefficients {
    theta2: f64,
    a: f64,
    b: f64,
    c: f64,
    /// `sin θ` and `1 − cos θ` (the latter as `2 sin²(θ/2)`: no cancellation).
    sin: f64,
    one_minus_cos: f64,
}

impl Coefficients {
    #[inline]
    fn at(theta2: f64) -> Self {
        let theta = theta2.sqrt();
        let (sh, ch) = sin_cos(0.5 * theta);
        let (sin, one_minus_cos) = (2.0 * sh * ch, 2.0 * sh * sh);
        if theta < SERIES_BELOW_RAD {
            return Self {
                theta2,
                a: 1.0 - theta2 / 6.0 * (1.0 - theta2 / 20.0),
                b: 0.5 - theta2 / 24.0 * (1.0 - theta2 / 30.0),
                c: 1.0 / 6.0 - theta2 / 120.0,
                sin,
                one_minus_cos,
            };
        }
        // One division: (1 − cos θ)/θ² = 2 sin²(θ/2)/θ².
        let inv = 1.0 / theta;
        let inv2 = inv * inv;
        Self {
            theta2,
            a: sin * inv,
            b: one_minus_cos * inv2,
            c: (theta - sin) * inv2 * inv,
            sin,
            one_minus_cos,
        }
    }

    /// `(db/dθ)/θ` and `(dc/dθ)/θ`, so that `ḃ = (db/dθ)/θ · ξᵀξ̇` has no division by `θ`.
    #[inline]
    fn rates(&self) -> (f64, f64) {
        let t2 = self.theta2;
        let theta = t2.sqrt();
        if theta < RATE_SERIES_BELOW_RAD {
            return (
                -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0,
                -1.0 / 60.0 + t2 / 1260.0 - t2 * t2 / 60480.0,
            );
        }
        let t4 = t2 * t2;
        (
            (theta * self.sin - 2.0 * self.one_minus_cos) / t4,
            (self.one_minus_cos * theta - 3.0 * (theta - self.sin)) / (t4 * theta),
        )
    }

    /// `I + a [ω]× + b [ω]×²` (`exp`) from `[ω]×` and its square.
    #[inline]
    fn exp(&self, k: &Matrix3<f64>, k2: &Matrix3<f64>) -> Matrix3<f64> {
        Matrix3::identity() + k * self.a + k2 * self.b
    }

    /// `I + b [ω]× + c [ω]×²` (`J_l`).
    #[inline]
    fn left_jacobian(&self, k: &Matrix3<f64>, k2: &Matrix3<f64>) -> Matrix3<f64> {
        Matrix3::identity() + k * self.b + k2 * self.c
    }

    /// `J̇_l` along `ξ̇` at `ξ` (`k = [ξ]×`, `kd = [ξ̇]×`).
    #[inline]
    fn left_jacobian_rate(
        &self,
        (k, k2): (&Matrix3<f64>, &Matrix3<f64>),
        kd: &Matrix3<f64>,
        along: f64,
    ) -> Matrix3<f64> {
        let (db, dc) = self.rates();
        k * (db * along) + kd * self.b + k2 * (dc * along) + (kd * k + k * kd) * self.c
    }
}

/// `exp(ω)`: the rotation by `|ω|` about `ω` (Rodrigues' formula).
pub fn exp(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    if theta2 == 0.0 {
        // What the series gives exactly, without the trigonometry (a plan's chart at its own
        // orientation is zero at every step).
        return Matrix3::identity();
    }
    Coefficients::at(theta2).exp(&hat(w), &hat_squared(w, theta2))
}

/// The rotation angle `θ ∈ [0, π]` of `R`.
#[inline]
pub fn angle(r: &Matrix3<f64>) -> f64 {
    let c = 0.5 * (r.trace() - 1.0);
    vee(r).norm().atan2(c)
}

/// `log(exp(ω))`, the rotation vector of `ω`'s rotation with its angle in `[0, π]`: `ω` itself
/// below `π` (no trigonometry), the log of its exponential otherwise.
#[inline]
pub fn log_of_exp(w: &Vector3<f64>) -> Vector3<f64> {
    if w.norm_squared() < std::f64::consts::PI * std::f64::consts::PI {
        *w
    } else {
        log(&exp(w))
    }
}

/// The coordinates `log(R R_cᵀ)` of the rotation `R` in the chart centred at `R_c` (world axes:
/// `R = exp(x) R_c`), the orientation rows of a pose task (**beyond the paper**;
/// docs/theory.md, "The whole pose"). Both must be rotations.
pub fn chart(r: &Matrix3<f64>, centre: &Matrix3<f64>) -> Vector3<f64> {
    log(&(r * centre.transpose()))
}

/// `log(R)`: the rotation vector `θ n` with `θ ∈ [0, π]` (the branches in the module's
/// documentation). `R` must be a rotation ([`rotation`] checks one from a user).
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = vee(r);
    let s = v.norm();
    let c = 0.5 * (r.trace() - 1.0);
    let theta = s.atan2(c);
    if c >= SYMMETRIC_BELOW_COS {
        // θ / sin θ, by its series near 0.
        let k = if theta < SERIES_BELOW_RAD {
            let t2 = theta * theta;
            1.0 + t2 / 6.0 * (1.0 + 7.0 * t2 / 60.0)
        } else {
            theta / s
        };
        return v * k;
    }
    // Near π: (R + Rᵀ)/2 − cos θ I = (1 − cos θ) n nᵀ; the column of its largest diagonal entry.
    let sym = 0.5 * (r + r.transpose()) - Matrix3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| sym[(i, i)].total_cmp(&sym[(j, j)]))
        .unwrap_or(0);
    let mut n: Vector3<f64> = sym.column(k).into();
    n /= n.norm();
    let d = n.dot(&v);
    let flip = if d != 0.0 {
        d < 0.0
    } else {
        // Exactly π: either sign is the rotation; the largest component positive.
        n[n.iamax()] < 0.0
    };
    if flip {
        n = -n;
    }
    n * theta
}

/// `Jlog(R)`: `log(R exp(δ)) = log(R) + Jlog(R) δ + O(δ²)` (Pinocchio's `Jlog3`).
pub fn jlog(r: &Matrix3<f64>) -> Matrix3<f64> {
    jlog_at(&log(r))
}

/// [`jlog`] of the rotation whose log is `w` (so that a caller who has the log computes it
/// once).
fn jlog_at(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    let beta = if theta < SERIES_BELOW_RAD {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        // 1/θ² − (1 + cos θ)/(2θ sin θ), with (1 + cos θ)/sin θ = cot(θ/2): finite at π.
        let (sh, ch) = sin_cos(0.5 * theta);
        1.0 / theta2 - ch / (sh * 2.0 * theta)
    };
    Matrix3::identity() + hat(w) * 0.5 + hat_squared(w, theta2) * beta
}

/// `Jexp(ω)`: `exp(ω + δ) = exp(ω) exp(Jexp(ω) δ + O(δ²))`, the inverse of [`jlog`] at
/// `exp(ω)` for `|ω| < π` (Pinocchio's `Jexp3`).
pub fn jexp(w: &Vector3<f64>) -> Matrix3<f64> {
    left_jacobian(&-w)
}

/// A rotation from a matrix a user gave (rows, as a file writes them), or the error naming
/// `field`: every entry finite, `RᵀR` within [`ROTATION_TOLERANCE`] of the identity and
/// `det R > 0`. What passes is projected onto SO(3) (the nearest rotation), so that rounding
/// in the file does not reach the dynamics.
pub fn rotation(field: &str, rows: [[f64; 3]; 3]) -> Result<Matrix3<f64>, ValueError> {
    for (i, row) in rows.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            hri_config::finite(&format!("{field}[{i}][{j}]"), x)?;
        }
    }
    let m = Matrix3::from_fn(|i, j| rows[i][j]);
    let deviation = (m.transpose() * m - Matrix3::identity()).abs().max();
    let det = m.determinant();
    if !(deviation <= ROTATION_TOLERANCE && det > 0.0) {
        return Err(ValueError::new(
            field,
            Problem::NotARotation { deviation, det },
        ));
    }
    Ok(Rotation3::from_matrix(&m).into_inner())
}

/// A rotation from a quaternion `[w, x, y, z]` a user gave, normalised at any scale, or the
/// error naming `field` (a component not finite, or all zero). `q` and `−q` give the same
/// rotation (the double cover).
pub fn from_quaternion_wxyz(field: &str, q: [f64; 4]) -> Result<Matrix3<f64>, ValueError> {
    let [w, x, y, z] = hri_config::direction(field, q)?;
    Ok(UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z))
        .to_rotation_matrix()
        .into_inner())
}

/// The unit quaternion `[w, x, y, z]` of a rotation, of the two that give it the one with
/// `w > 0` (with `w = 0`, the one whose first non-zero component is positive): one answer per
/// rotation.
pub fn quaternion_wxyz(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let c = [q.w, q.i, q.j, q.k];
    let first = c.iter().copied().find(|&v| v != 0.0).unwrap_or(1.0);
    if first < 0.0 { c.map(|v| -v) } else { c }
}

/// `J_l(ω)`, the left Jacobian of `exp`: `d/dt exp(ω) = [J_l(ω) ω̇]× exp(ω)`, so that a rotation
/// `exp(ξ(t)) R_c` turns at `J_l(ξ) ξ̇` (world axes). It is [`jexp`]'s transpose:
/// `J_l(ω) = I + ((1 − cos θ)/θ²) [ω]× + ((θ − sin θ)/θ³) [ω]×²`.
pub fn left_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    Coefficients::at(theta2).left_jacobian(&hat(w), &hat_squared(w, theta2))
}

/// `J_l(ω)⁻¹` for `|ω| < π`, [`jlog`]'s transpose at `exp(ω)`:
/// `I − ½ [ω]× + (1/θ² − cot(θ/2)/(2θ)) [ω]×²`. Its transpose leaves `ω` where it is
/// (`ωᵀ J_l(ω)⁻¹ = ωᵀ`), the identity behind the pose task's Lyapunov argument.
pub fn left_jacobian_inverse(w: &Vector3<f64>) -> Matrix3<f64> {
    jlog_at(w).transpose()
}

/// Below this angle (rad) the derivatives of `J_l`'s coefficients are their series: there the
/// closed forms cancel `θ²` (or `θ³`) terms down to `θ⁴` (`θ⁵`), and the series' first
/// neglected term is below 1e-17 relative.
const RATE_SERIES_BELOW_RAD: f64 = 0.02;

/// `d/dt J_l(ξ)` along `ξ̇`, so that a rotation `exp(ξ(t)) R_c` has the angular acceleration
/// `J_l(ξ) ξ̈ + J̇_l ξ̇` (plus what `R_c`'s own motion adds). With `J_l = I + b [ξ]× + c [ξ]×²`
/// and `θ̇ θ = ξᵀξ̇`: `J̇_l = ḃ [ξ]× + b [ξ̇]× + ċ [ξ]×² + c ([ξ̇]×[ξ]× + [ξ]×[ξ̇]×)`.
pub fn left_jacobian_rate(xi: &Vector3<f64>, xi_dot: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = xi.norm_squared();
    Coefficients::at(theta2).left_jacobian_rate(
        (&hat(xi), &hat_squared(xi, theta2)),
        &hat(xi_dot),
        xi.dot(xi_dot),
    )
}

/// The motion of a rotation displaced from a moving one, `R_m = exp(ξ) R_d` with `ξ(t)` in world
/// axes (the rotational part of the reference model's `x_b`): its angular velocity and
/// acceleration from `ξ`'s and `R_d`'s (world axes, rad/s and rad/s²),
///
/// ```text
/// ω_m = J_l(ξ) ξ̇ + exp(ξ) ω_d
/// ω̇_m = J_l(ξ) ξ̈ + J̇_l ξ̇ + (J_l(ξ) ξ̇) × (exp(ξ) ω_d) + exp(ξ) ω̇_d
/// ```
/// [`Displaced::new`] gives `exp(ξ)` and `ω_m` (what needs no `ξ̈`, so that a reference model
/// can read them before its acceleration is known); [`Displaced::omega_dot`] then `ω̇_m`.
#[derive(Debug, Clone, Copy)]
pub struct Displaced {
    /// `exp(ξ)`, the displacement itself (`R_m R_dᵀ`).
    pub displacement: Matrix3<f64>,
    /// `ω_m` (rad/s).
    pub omega: Vector3<f64>,
    coefficients: Coefficients,
    /// `[ξ]×`, its square, `ξ̇` and `ξᵀξ̇`.
    k: Matrix3<f64>,
    k2: Matrix3<f64>,
    xi_dot: Vector3<f64>,
    along: f64,
    jl: Matrix3<f64>,
    /// `J_l(ξ) ξ̇` and `exp(ξ) ω_d`.
    own: Vector3<f64>,
    carried: Vector3<f64>,
}

impl Displaced {
    /// `R_m = exp(ξ) R_d`'s displacement and angular velocity from `ξ, ξ̇` and `R_d`'s `ω_d`
    /// (`exp(ξ)` and `J_l(ξ)` from one set of coefficients).
    pub fn new(xi: &Vector3<f64>, xi_dot: &Vector3<f64>, omega_d: &Vector3<f64>) -> Self {
        let theta2 = xi.norm_squared();
        let coefficients = Coefficients::at(theta2);
        let k = hat(xi);
        let k2 = hat_squared(xi, theta2);
        let e = coefficients.exp(&k, &k2);
        let jl = coefficients.left_jacobian(&k, &k2);
        let own = jl * xi_dot;
        let carried = e * omega_d;
        Self {
            displacement: e,
            omega: own + carried,
            coefficients,
            k,
            k2,
            xi_dot: *xi_dot,
            along: xi.dot(xi_dot),
            jl,
            own,
            carried,
        }
    }

    /// `ω̇_m` from `ξ̈` and `R_d`'s `ω̇_d` (rad/s²).
    pub fn omega_dot(&self, xi_ddot: &Vector3<f64>, omega_d_dot: &Vector3<f64>) -> Vector3<f64> {
        let jl_dot = self.coefficients.left_jacobian_rate(
            (&self.k, &self.k2),
            &hat(&self.xi_dot),
            self.along,
        );
        self.jl * xi_ddot
            + jl_dot * self.xi_dot
            + self.own.cross(&self.carried)
            + self.displacement * omega_d_dot
    }
}

/// The orientation error of a rotation `R` from a reference `R_m`, `e = log(R_m Rᵀ)` (rad, world
/// axes): the rotation that carries the actual frame onto the reference, as the position's
/// `e1 = x_m − x` carries the tool point onto it. Zero when the two agree, `|e| = θ ≤ π`. Its
/// axis is the rotation's own, so `R_m Rᵀ e = e`: equally in either frame's axes rotated by the
/// other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationError {
    /// `e = log(R_m Rᵀ)` (rad).
    pub e: Vector3<f64>,
    /// `R_m Rᵀ = exp(e)`.
    relative: Matrix3<f64>,
    /// `J_l(e)⁻¹`.
    rate_map: Matrix3<f64>,
}

impl OrientationError {
    /// The error of `r` from the reference `r_m` (both rotations).
    pub fn new(r_m: &Matrix3<f64>, r: &Matrix3<f64>) -> Self {
        Self::of_relative(r_m * r.transpose())
    }

    /// The error between two rotations given as rotation vectors against one frame `R_c`
    /// (`R_m = exp(x_m) R_c`, `R = exp(x) R_c`, world axes): `log(exp(x_m) exp(x)ᵀ)`, whatever
    /// `R_c` is. How a pose task's measurements carry orientations (see the inner loop).
    pub fn between(x_m: &Vector3<f64>, x: &Vector3<f64>) -> Self {
        Self::of_relative(exp(x_m) * exp(x).transpose())
    }

    fn of_relative(relative: Matrix3<f64>) -> Self {
        let e = log(&relative);
        Self {
            e,
            relative,
            rate_map: left_jacobian_inverse(&e),
        }
    }

    /// `ė = J_l(e)⁻¹ (ω_m − R_m Rᵀ ω)`, with `ω_m` and `ω` the reference's and the actual
    /// angular velocities in world axes (rad/s): from `d/dt (R_m Rᵀ) = [ω_m − R_m Rᵀ ω]× R_m Rᵀ`.
    /// Along it `d/dt ½|e|² = eᵀ(ω_m − ω)`: the error's size changes with the plain angular
    /// velocity error, as the position's `½|e1|²` does with `ė1`.
    pub fn rate(&self, omega_m: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
        self.rate_map * (omega_m - self.relative * omega)
    }

    /// `R_m Rᵀ`.
    pub fn relative(&self) -> &Matrix3<f64> {
        &self.relative
    }

    /// `J_l(e)⁻¹`, the matrix that maps the relative rotation's angular velocity to `ė`.
    pub fn rate_map(&self) -> &Matrix3<f64> {
        &self.rate_map
    }
}
