//! The human's wrench on a pose task ([`PoseLimb`], beyond the paper): the position's limb on
//! axes 0-2, the model (4) on the orientation along the shortest rotation, in any chart.

use hri_human::{
    ConstantGains, FullLimb, HumanLimb, HumanSignals, PaperGains, PoseLimb, SimplifiedLimb,
};
use hri_so3::{exp, log};
use nalgebra::{SVector, Vector3};

type V6 = SVector<f64, 6>;

fn six(a: Vector3<f64>, b: Vector3<f64>) -> V6 {
    V6::from_fn(|i, _| if i < 3 { a[i] } else { b[i - 3] })
}

#[test]
fn the_orientations_limb_turns_the_tool_back_along_the_shortest_rotation() {
    let rot = ConstantGains {
        damping: Vector3::new(1.0, 2.0, 3.0),
        stiffness: Vector3::new(10.0, 20.0, 30.0),
    };
    let limb = PoseLimb {
        position: SimplifiedLimb::new(PaperGains::paper()),
        orientation: rot,
    };
    let (p, p_d, v) = (
        Vector3::new(0.5, 0.1, 0.3),
        Vector3::new(0.45, 0.1, 0.35),
        Vector3::new(0.1, 0.0, -0.2),
    );
    let omega = Vector3::new(0.3, -0.1, 0.2);
    // The tool 0.4 rad about a tilted axis from the plan, in the chart of some frame R_c.
    let r_d = exp(&Vector3::new(2.0, -0.5, 1.0));
    let away = Vector3::new(0.1, 0.2, -0.3).normalize() * 0.4;
    let r = exp(&away) * r_d;
    for centre in [Vector3::zeros(), Vector3::new(0.3, 1.1, -0.7)] {
        let c = exp(&centre);
        let s = HumanSignals {
            t: 7.0,
            x: six(p, log(&(r * c.transpose()))),
            x_dot: six(v, omega),
            x_ddot: V6::zeros(),
            x_d: six(p_d, log(&(r_d * c.transpose()))),
        };
        let w = limb.force(&s);
        let f = limb.position.force(&HumanSignals {
            t: 7.0,
            x: p,
            x_dot: v,
            x_ddot: Vector3::zeros(),
            x_d: p_d,
        });
        assert_eq!(w.fixed_rows::<3>(0).into_owned(), f);
        let want = -(rot.damping.component_mul(&omega) + rot.stiffness.component_mul(&away));
        let got = Vector3::new(w[3], w[4], w[5]);
        assert!((got - want).norm() < 1e-12, "{got} vs {want}");
    }
}

#[test]
fn the_limbs_mass_acts_on_the_position_only() {
    let limb = PoseLimb {
        position: FullLimb {
            gains: PaperGains::paper(),
            mass_kg: Vector3::new(1.0, 2.0, 3.0),
        },
        orientation: PaperGains::paper(),
    };
    let m = limb.limb_inertia(1.0);
    assert_eq!(m[(0, 0)], 1.0);
    assert_eq!(m[(2, 2)], 3.0);
    assert!(m.fixed_view::<3, 3>(3, 3).iter().all(|&v| v == 0.0));
    assert!(m.fixed_view::<3, 3>(0, 3).iter().all(|&v| v == 0.0));
}
