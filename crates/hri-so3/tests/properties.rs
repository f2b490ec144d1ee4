//! The SO(3) maps' properties at random rotations: exp∘log = id, log∘exp = id, Jlog against
//! finite differences of the log, Jlog·Jexp = I, the orientation error's rate against finite
//! differences along a motion, the branches at 0 and at exactly π, the quaternions' double
//! cover, and the refusals of what is not a rotation.

use hri_so3::{
    Displaced, OrientationError, exp, from_quaternion_wxyz, jexp, jlog, left_jacobian,
    left_jacobian_inverse, left_jacobian_rate, log, quaternion_wxyz,
};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn direction() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-4)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
}

/// A rotation vector of angle in `[0, max]`.
fn rotation_vector(max: f64) -> impl Strategy<Value = Vector3<f64>> {
    (direction(), 0.0..max).prop_map(|(n, t)| n * t)
}

fn err(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).abs().max()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn exp_of_log_is_the_rotation(w in rotation_vector(PI)) {
        let r = exp(&w);
        prop_assert!(err(&exp(&log(&r)), &r) < 1e-14);
        // A rotation: orthonormal, det +1.
        prop_assert!(err(&(r.transpose() * r), &Matrix3::identity()) < 3e-15);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn log_of_exp_is_the_vector_below_pi(w in rotation_vector(PI - 1e-3)) {
        let back = log(&exp(&w));
        // Near π the angle is known to ~ε/(π − θ) from a rounded matrix.
        let tol = 1e-13 / (PI - w.norm()).min(1.0);
        prop_assert!((back - w).norm() < tol, "{} vs {}", back, w);
    }

    #[test]
    fn jlog_is_the_derivative_of_the_log(w in rotation_vector(PI - 0.05), i in 0usize..3) {
        let r = exp(&w);
        let h = 1e-6;
        let e = Vector3::ith(i, h);
        let fd = (log(&(r * exp(&e))) - log(&(r * exp(&-e)))) / (2.0 * h);
        let col = jlog(&r).column(i).into_owned();
        prop_assert!((fd - col).norm() < 1e-7 * (1.0 + col.norm()), "{} vs {}", fd, col);
    }

    #[test]
    fn jexp_is_the_inverse_of_jlog(w in rotation_vector(PI - 0.05)) {
        let p = jlog(&exp(&w)) * jexp(&w);
        prop_assert!(err(&p, &Matrix3::identity()) < 1e-12, "{}", p);
    }

    /// `ė = J_l(e)⁻¹(ω_m − R_mRᵀω)` along `R(t) = exp(ωt) R₀`, `R_m(t) = exp(ω_m t) R_m₀`, and
    /// `d/dt ½|e|² = eᵀ(ω_m − ω)`.
    #[test]
    fn the_orientation_errors_rate_is_its_derivative(
        a in rotation_vector(PI),
        b in rotation_vector(2.5),
        omega in rotation_vector(3.0),
        omega_m in rotation_vector(3.0),
    ) {
        let r0 = exp(&a);
        // The reference at most 2.5 rad from the actual rotation: off the branch at π.
        let r_m0 = exp(&b) * r0;
        let at = |t: f64| OrientationError::new(&(exp(&(omega_m * t)) * r_m0), &(exp(&(omega * t)) * r0));
        let h = 1e-6;
        let fd = (at(h).e - at(-h).e) / (2.0 * h);
        let now = at(0.0);
        let rate = now.rate(&omega_m, &omega);
        prop_assert!((fd - rate).norm() < 1e-6 * (1.0 + rate.norm()), "{} vs {}", fd, rate);
        prop_assert!((now.e - b).norm() < 1e-12);
        let size_rate = now.e.dot(&rate);
        let plain = now.e.dot(&(omega_m - omega));
        prop_assert!((size_rate - plain).abs() < 1e-12 * (1.0 + plain.abs()), "{} vs {}", size_rate, plain);
        // The same error from rotation vectors against any common frame.
        let c = exp(&omega);
        let between = OrientationError::between(&log(&(r_m0 * c.transpose())), &log(&(r0 * c.transpose())));
        prop_assume!(log(&(r_m0 * c.transpose())).norm() < PI - 1e-3 && log(&(r0 * c.transpose())).norm() < PI - 1e-3);
        prop_assert!((between.e - now.e).norm() < 1e-10);
    }

    /// `d/dt exp(ξ + tξ̇) = [J_l(ξ)ξ̇]× exp(ξ)`, `J_l⁻¹ J_l = I`, and `J̇_l` against finite
    /// differences of `J_l`, small angles (either side of the series' threshold) included.
    #[test]
    fn the_left_jacobian_its_inverse_and_its_rate(
        xi in prop_oneof![rotation_vector(0.05), rotation_vector(PI - 0.05)],
        xi_dot in rotation_vector(3.0),
    ) {
        let h = 1e-6;
        let d = (exp(&(xi + xi_dot * h)) - exp(&(xi - xi_dot * h))) / (2.0 * h);
        let w = hri_so3::vee(&(d * exp(&xi).transpose()));
        let jl = left_jacobian(&xi);
        prop_assert!((w - jl * xi_dot).norm() < 1e-8 * (1.0 + w.norm()), "{} vs {}", w, jl * xi_dot);
        prop_assert!(err(&(left_jacobian_inverse(&xi) * jl), &Matrix3::identity()) < 1e-12);
        let fd = (left_jacobian(&(xi + xi_dot * h)) - left_jacobian(&(xi - xi_dot * h))) / (2.0 * h);
        let rate = left_jacobian_rate(&xi, &xi_dot);
        prop_assert!(err(&fd, &rate) < 1e-8 * (1.0 + rate.norm()), "{} vs {}", fd, rate);
    }

    /// `R_m(t) = exp(ξ(t)) R_d(t)`: [`Displaced`]'s `ω_m`, `ω̇_m` against finite differences.
    #[test]
    fn a_displaced_rotations_motion_is_its_derivative(
        xi in rotation_vector(2.5),
        xi_dot in rotation_vector(2.0),
        xi_ddot in rotation_vector(5.0),
        r_d0 in rotation_vector(PI),
        omega_d in rotation_vector(2.0),
        omega_d_dot in rotation_vector(5.0),
    ) {
        let r_m = |t: f64| {
            let x = xi + xi_dot * t + xi_ddot * (0.5 * t * t);
            let d = exp(&(omega_d * t + omega_d_dot * (0.5 * t * t))) * exp(&r_d0);
            exp(&x) * d
        };
        let omega_at = |t: f64, h: f64| hri_so3::vee(&((r_m(t + h) - r_m(t - h)) / (2.0 * h) * r_m(t).transpose()));
        let m = Displaced::new(&xi, &xi_dot, &omega_d);
        let omega_dot = m.omega_dot(&xi_ddot, &omega_d_dot);
        let h = 1e-5;
        let w = omega_at(0.0, 1e-6);
        prop_assert!((w - m.omega).norm() < 1e-7 * (1.0 + w.norm()), "{} vs {}", w, m.omega);
        let wd = (omega_at(h, 1e-6) - omega_at(-h, 1e-6)) / (2.0 * h);
        prop_assert!((wd - omega_dot).norm() < 1e-4 * (1.0 + wd.norm()), "{} vs {}", wd, omega_dot);
        prop_assert!(err(&(m.displacement * exp(&r_d0)), &r_m(0.0)) < 1e-14);
    }

    #[test]
    fn a_quaternion_and_its_negative_are_one_rotation(
        w in -2.0..2.0f64, x in -2.0..2.0f64, y in -2.0..2.0f64, z in -2.0..2.0f64,
    ) {
        prop_assume!(w * w + x * x + y * y + z * z > 1e-6);
        let r = from_quaternion_wxyz("q", [w, x, y, z]).unwrap();
        let minus = from_quaternion_wxyz("q", [-w, -x, -y, -z]).unwrap();
        let scaled = from_quaternion_wxyz("q", [1e-200 * w, 1e-200 * x, 1e-200 * y, 1e-200 * z]).unwrap();
        prop_assert!(err(&r, &minus) < 1e-15 && err(&r, &scaled) < 1e-15);
        // Back to the quaternion with w ≥ 0, which gives the rotation again.
        let q = quaternion_wxyz(&r);
        prop_assert!(q[0] >= 0.0);
        prop_assert!(err(&from_quaternion_wxyz("q", q).unwrap(), &r) < 1e-14);
        let n = (w * w + x * x + y * y + z * z).sqrt();
        let s = if w >= 0.0 { 1.0 } else { -1.0 };
        if w.abs() > 1e-3 * n {
            for (a, b) in q.iter().zip([w, x, y, z]) {
                prop_assert!((a - s * b / n).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn the_branches_at_zero_keep_every_digit() {
    for t in [0.0, 1e-300, 1e-15, 1e-10, 1e-6, 9.99e-4, 1.001e-3] {
        let w = Vector3::new(0.3, -0.5, 0.8).normalize() * t;
        let back = log(&exp(&w));
        assert!((back - w).norm() <= 1e-15 * t.max(1e-300), "{t}: {back}");
        assert!(
            err(
                &jlog(&exp(&w)),
                &(Matrix3::identity() + hri_so3::hat(&w) * 0.5)
            ) < t * t / 10.0 + 1e-16
        );
    }
    assert_eq!(log(&Matrix3::identity()), Vector3::zeros());
    assert_eq!(jlog(&Matrix3::identity()), Matrix3::identity());
}

/// At exactly π both signs of the axis are the rotation: the log is of length π, its largest
/// component positive, and exp of it is the rotation; Jlog there is finite.
#[test]
fn the_error_at_exactly_pi() {
    for n in [
        Vector3::x(),
        -Vector3::y(),
        Vector3::new(0.0, 0.6, -0.8),
        Vector3::new(-2.0, 1.0, 0.5).normalize(),
    ] {
        let r = 2.0 * n * n.transpose() - Matrix3::identity();
        let w = log(&r);
        assert!((w.norm() - PI).abs() < 1e-15, "{w}");
        assert!(w[w.iamax()] > 0.0, "{w}");
        assert!((w.normalize() - n).norm().min((w.normalize() + n).norm()) < 1e-15);
        assert!(err(&exp(&w), &r) < 1e-15);
        let j = jlog(&r);
        assert!(j.iter().all(|v| v.is_finite()));
        // Jlog at π: I + ½[ω]× + (1/π²)[ω]×², the axis's own direction kept.
        assert!((j * n - n).norm() < 1e-14);
    }
}

#[test]
fn what_is_not_a_rotation_is_refused_with_its_field() {
    let skewed = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let e = hri_so3::rotation("desired.rotation", skewed).unwrap_err();
    assert!(
        e.to_string().contains("desired.rotation") && e.to_string().contains("rotation"),
        "{e}"
    );
    let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    let e = hri_so3::rotation("r", mirror).unwrap_err();
    assert!(e.to_string().contains("det = -1"), "{e}");
    let nan = [[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert!(
        hri_so3::rotation("r", nan)
            .unwrap_err()
            .to_string()
            .contains("r[0][0]")
    );
    // Written to seven digits: accepted, and made orthonormal.
    // 1/√2 to seven digits, as a file would write it.
    let c = (std::f64::consts::FRAC_1_SQRT_2 * 1e7).round() / 1e7;
    let r = hri_so3::rotation("r", [[c, -c, 0.0], [c, c, 0.0], [0.0, 0.0, 1.0]]).unwrap();
    assert!(err(&(r.transpose() * r), &Matrix3::identity()) < 1e-15);
    let e = from_quaternion_wxyz("initial.quaternion_wxyz", [0.0; 4]).unwrap_err();
    assert!(e.to_string().contains("initial.quaternion_wxyz"), "{e}");
    assert!(from_quaternion_wxyz("q", [1.0, f64::INFINITY, 0.0, 0.0]).is_err());
}
