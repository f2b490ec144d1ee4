//! The C ABI called as C calls it: the Panda study's sampled-data commands through the
//! controller handle, the arm's functions against the Rust model, and the hostile inputs
//! (NULL, wrong lengths, NaN, destroyed handles) each a status, never a crash.

use hri::*;
use hri_scenarios::{Study, StudyConfig};
use std::ffi::CString;
use std::ptr::{null, null_mut};

const PANDA: &str = include_str!("../../hri-arm/scenarios/panda-adaptive.toml");
const PAPER: &str = include_str!("../../hri-scenarios/scenarios/paper-adaptive.toml");

fn controller(text: &str) -> Result<u64, String> {
    let text = CString::new(text).unwrap();
    let mut h = 0;
    let mut err = [0 as std::ffi::c_char; 512];
    let s = unsafe {
        hri_controller_new(
            text.as_ptr(),
            1e-3,
            3.0,
            null(),
            0,
            &mut h,
            err.as_mut_ptr(),
            err.len(),
        )
    };
    if s == HriStatus::Ok {
        Ok(h)
    } else {
        let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) };
        Err(format!("{s:?}: {}", msg.to_string_lossy()))
    }
}

/// Step with the six signals as arrays of `dim`.
fn step(h: u64, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> HriStatus {
    unsafe {
        hri_controller_step(
            h,
            t,
            v[0].as_ptr(),
            v[1].as_ptr(),
            v[2].as_ptr(),
            v[3].as_ptr(),
            v[4].as_ptr(),
            v[5].as_ptr(),
            tau.len(),
            tau.as_mut_ptr(),
        )
    }
}

#[test]
fn the_controller_gives_the_rust_sampled_panda_runs_commands() {
    let mut c = hri_arm::ArmScenarioConfig::from_toml(PANDA).unwrap();
    c.time.t_final_s = 1.0;
    c.time.settle_time_s = 0.5;
    c.time.output_interval_s = 1e-3;
    c.simulation.loop_kind = hri_scenarios::LoopConfig::Sampled { rate_hz: 1000.0 };
    let run = hri_arm::ArmScenario::new(c.clone()).unwrap().run();
    assert!(run.completed());
    let col = |n: &str| run.trace.column(n).unwrap();
    let axes = |p: &str| [1, 2, 3].map(|i| col(&format!("{p}{i}")));
    let (t, x, v, xd, xdd, f, tau) = (
        col("t"),
        axes("x"),
        axes("x_dot"),
        axes("x_d"),
        axes("x_d_dot"),
        axes("f_h"),
        axes("tau"),
    );
    let (centre, w) = match c.desired {
        hri_arm::PathConfig::Circle {
            centre_m,
            angular_rate_rad_s,
            ..
        } => (centre_m, angular_rate_rad_s),
        _ => unreachable!("the Panda study's path is a circle"),
    };
    let h = controller(&c.to_toml()).unwrap();
    let mut dim = 0;
    assert_eq!(
        unsafe { hri_controller_task_dim(h, &mut dim) },
        HriStatus::Ok
    );
    assert_eq!(dim, 3);
    let (b_r, k_r, x_m) = (axes("b_r"), axes("k_r"), axes("x_m"));
    let mut got = [[0.0; 3]; 3];
    let mut t_s = 0.0;
    let adapted = |t_s: &mut f64, got: &mut [[f64; 3]; 3], dim| unsafe {
        let [x, b, k] = got;
        hri_controller_adapted(h, t_s, x.as_mut_ptr(), b.as_mut_ptr(), k.as_mut_ptr(), dim)
    };
    // No sample yet: nothing to give.
    assert_eq!(adapted(&mut t_s, &mut got, 3), HriStatus::NoSample);
    let mut worst = 0.0_f64;
    let mut worst_adapted = 0.0_f64;
    for k in 0..t.len() {
        let at = |a: &[Vec<f64>; 3]| [a[0][k], a[1][k], a[2][k]];
        let (xdk, xddk) = (at(&xd), at(&xdd));
        let acc = [0, 1, 2].map(|i| -w * w * (xdk[i] - centre[i]));
        let mut out = [0.0; 3];
        let s = step(
            h,
            t[k],
            [&at(&x), &at(&v), &xdk, &xddk, &acc, &at(&f)],
            &mut out,
        );
        assert_eq!(s, HriStatus::Ok, "t = {}", t[k]);
        for i in 0..3 {
            worst = worst.max((out[i] - tau[i][k]).abs());
        }
        // The outer loop's output at the sample: the run's own x_m, B_r and K_r.
        assert_eq!(adapted(&mut t_s, &mut got, 3), HriStatus::Ok);
        assert_eq!(t_s, t[k]);
        for i in 0..3 {
            for (g, want) in got.iter().zip([&x_m, &b_r, &k_r]) {
                worst_adapted = worst_adapted.max((g[i] - want[i][k]).abs());
            }
        }
    }
    assert!(worst <= 1e-12, "{worst}");
    assert!(worst_adapted <= 1e-12, "{worst_adapted}");
    // NULL outputs are skipped, a NULL time and a wrong length refused.
    assert_eq!(
        unsafe { hri_controller_adapted(h, &mut t_s, null_mut(), null_mut(), null_mut(), 3) },
        HriStatus::Ok
    );
    assert_eq!(
        unsafe { hri_controller_adapted(h, null_mut(), null_mut(), null_mut(), null_mut(), 3) },
        HriStatus::NullPointer
    );
    assert_eq!(adapted(&mut t_s, &mut got, 2), HriStatus::WrongLength);
    // A faulted sample (not later) leaves nothing to give.
    let z = [0.0; 3];
    assert_eq!(
        step(h, 0.0, [&z, &z, &z, &z, &z, &z], &mut [0.0; 3]),
        HriStatus::FaultNotLater
    );
    assert_eq!(adapted(&mut t_s, &mut got, 3), HriStatus::NoSample);
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
}

#[test]
fn hostile_inputs_give_statuses_and_a_finite_command() {
    let h = controller(PAPER).unwrap();
    let ok = [1.5, 1.0];
    let good = [
        &ok[..],
        &[0.0, 0.0],
        &ok,
        &[0.0, 0.5],
        &[0.0, 0.0],
        &[0.1, 0.2],
    ];
    let mut tau = [f64::NAN; 2];
    assert_eq!(step(h, 0.0, good, &mut tau), HriStatus::Ok);
    assert!(tau.iter().all(|x| x.is_finite()));
    // A NaN measurement: named, the safe command written.
    let bad = [f64::NAN, 1.0];
    let mut hostile = good;
    hostile[0] = &bad;
    tau = [f64::NAN; 2];
    assert_eq!(step(h, 0.001, hostile, &mut tau), HriStatus::FaultNonFinite);
    assert!(tau.iter().all(|x| x.is_finite()));
    // Not later, then a gap.
    assert_eq!(step(h, 0.001, good, &mut tau), HriStatus::Ok);
    assert_eq!(step(h, 0.001, good, &mut tau), HriStatus::FaultNotLater);
    assert_eq!(step(h, 0.5, good, &mut tau), HriStatus::FaultGap);
    assert!(tau.iter().all(|x| x.is_finite()));
    // Wrong length, NULL pointers.
    let mut three = [0.0; 3];
    assert_eq!(step(h, 0.6, good, &mut three), HriStatus::WrongLength);
    let s = unsafe {
        hri_controller_step(
            h,
            0.6,
            null(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            2,
            tau.as_mut_ptr(),
        )
    };
    assert_eq!(s, HriStatus::NullPointer);
    let s = unsafe {
        hri_controller_step(
            h,
            0.6,
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            ok.as_ptr(),
            2,
            null_mut(),
        )
    };
    assert_eq!(s, HriStatus::NullPointer);
    // State save and restore, with their lengths and values checked.
    let mut len = 0;
    assert_eq!(
        unsafe { hri_controller_state_len(h, &mut len) },
        HriStatus::Ok
    );
    let mut saved = vec![0.0; len];
    assert_eq!(
        unsafe { hri_controller_save(h, saved.as_mut_ptr(), len) },
        HriStatus::Ok
    );
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    assert_eq!(step(h, 0.501, good, &mut a), HriStatus::Ok);
    assert_eq!(
        unsafe { hri_controller_restore(h, saved.as_ptr(), len) },
        HriStatus::Ok
    );
    assert_eq!(step(h, 0.501, good, &mut b), HriStatus::Ok);
    assert_eq!(a, b);
    assert_eq!(
        unsafe { hri_controller_save(h, saved.as_mut_ptr(), len - 1) },
        HriStatus::WrongLength
    );
    let mut poisoned = saved.clone();
    poisoned[0] = f64::INFINITY;
    assert_eq!(
        unsafe { hri_controller_restore(h, poisoned.as_ptr(), len) },
        HriStatus::NonFinite
    );
    // A destroyed handle, a handle never made, an arm's handle: refused.
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
    assert_eq!(step(h, 0.7, good, &mut tau), HriStatus::BadHandle);
    assert_eq!(hri_controller_destroy(h), HriStatus::BadHandle);
    assert_eq!(step(12345, 0.7, good, &mut tau), HriStatus::BadHandle);
    let mut arm = 0;
    let name = CString::new("panda").unwrap();
    assert_eq!(
        unsafe { hri_arm_new_bundled(name.as_ptr(), &mut arm, null_mut(), 0) },
        HriStatus::Ok
    );
    assert_eq!(step(arm, 0.7, good, &mut tau), HriStatus::BadHandle);
    assert_eq!(hri_arm_destroy(arm), HriStatus::Ok);
}

#[test]
fn a_refused_configuration_says_why_in_the_callers_buffer() {
    let e = controller(&PAPER.replace("kappa_e_m = 1.0", "kappa_e_m = -1.0")).unwrap_err();
    assert!(e.starts_with("Config") && e.contains("kappa_e_m"), "{e}");
    let e = controller("not toml [").unwrap_err();
    assert!(e.starts_with("Config"), "{e}");
    let fixed = include_str!("../../hri-arm/scenarios/panda-fixed.toml");
    let e = controller(fixed).unwrap_err();
    assert!(e.contains("fixed_at_start") && e.contains("start"), "{e}");
    // A tiny buffer still gets a NUL-terminated prefix; a NULL one nothing.
    let text = CString::new("x = 1").unwrap();
    let mut h = 0;
    let mut err = [1 as std::ffi::c_char; 4];
    let s = unsafe {
        hri_controller_new(
            text.as_ptr(),
            1e-3,
            3.0,
            null(),
            0,
            &mut h,
            err.as_mut_ptr(),
            err.len(),
        )
    };
    assert_eq!(s, HriStatus::Config);
    assert_eq!(err[3], 0);
    let s =
        unsafe { hri_controller_new(text.as_ptr(), 1e-3, 3.0, null(), 0, &mut h, null_mut(), 0) };
    assert_eq!(s, HriStatus::Config);
    let s = unsafe { hri_controller_new(null(), 1e-3, 3.0, null(), 0, &mut h, null_mut(), 0) };
    assert_eq!(s, HriStatus::NullPointer);
}

#[test]
fn the_arm_functions_equal_the_rust_model_and_check_their_inputs() {
    let text = CString::new(PANDA).unwrap();
    let mut a = 0;
    let mut err = [0 as std::ffi::c_char; 256];
    assert_eq!(
        unsafe {
            hri_arm_new_from_scenario(text.as_ptr(), null(), &mut a, err.as_mut_ptr(), err.len())
        },
        HriStatus::Ok
    );
    let mut n = 0;
    assert_eq!(unsafe { hri_arm_joints(a, &mut n) }, HriStatus::Ok);
    assert_eq!(n, 7);
    let panda = hri_urdf_panda();
    let q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7];
    let qd = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
    let mut m = [0.0; 49];
    assert_eq!(
        unsafe { hri_arm_mass_matrix(a, q.as_ptr(), 7, m.as_mut_ptr(), 49) },
        HriStatus::Ok
    );
    let mut data = hri_manipulator::ChainData::new();
    let qv = hri_cascade::nalgebra::SVector::<f64, 7>::from(q);
    let want = panda.crba(&mut data, &qv);
    for r in 0..7 {
        for c in 0..7 {
            assert_eq!(m[r * 7 + c], want[(r, c)]);
        }
    }
    let mut j = [0.0; 21];
    assert_eq!(
        unsafe { hri_arm_jacobian(a, q.as_ptr(), 7, j.as_mut_ptr(), 21) },
        HriStatus::Ok
    );
    let wj = panda.tool_jacobian(&mut data, &qv);
    assert_eq!(j[7 + 3], wj[(1, 3)]);
    // The whole tool frame: 6 rows (the first three the point's), and its rotation.
    let mut j6 = [0.0; 42];
    assert_eq!(
        unsafe { hri_arm_jacobian6(a, q.as_ptr(), 7, j6.as_mut_ptr(), 42) },
        HriStatus::Ok
    );
    let w6 = panda.tool_jacobian6(&mut data, &qv);
    for r in 0..6 {
        for c in 0..7 {
            assert_eq!(j6[r * 7 + c], w6[(r, c)]);
        }
    }
    assert_eq!(&j6[..21], &j[..]);
    let mut rot = [0.0; 9];
    assert_eq!(
        unsafe { hri_arm_tool_rotation(a, q.as_ptr(), 7, rot.as_mut_ptr(), 9) },
        HriStatus::Ok
    );
    let wr = panda.tool_placement(&mut data, &qv).rotation;
    assert!((0..9).all(|k| rot[k] == wr[(k / 3, k % 3)]));
    assert_eq!(
        unsafe { hri_arm_jacobian6(a, q.as_ptr(), 7, j6.as_mut_ptr(), 21) },
        HriStatus::WrongLength
    );
    let mut qdd = [0.0; 7];
    let tau = [1.0; 7];
    assert_eq!(
        unsafe {
            hri_arm_aba(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                tau.as_ptr(),
                7,
                qdd.as_mut_ptr(),
                7,
            )
        },
        HriStatus::Ok
    );
    let f = [1.0, -2.0, 3.0];
    let mut torque = [0.0; 7];
    assert_eq!(
        unsafe {
            hri_arm_joint_torques(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                7,
                f.as_ptr(),
                null(),
                1e-3,
                torque.as_mut_ptr(),
                null_mut(),
                7,
            )
        },
        HriStatus::Ok
    );
    assert!(torque.iter().all(|x| x.is_finite()));
    // Hostile: wrong lengths, NULL, NaN, a destroyed handle.
    assert_eq!(
        unsafe { hri_arm_mass_matrix(a, q.as_ptr(), 6, m.as_mut_ptr(), 49) },
        HriStatus::WrongLength
    );
    assert_eq!(
        unsafe { hri_arm_mass_matrix(a, q.as_ptr(), 7, m.as_mut_ptr(), 48) },
        HriStatus::WrongLength
    );
    assert_eq!(
        unsafe { hri_arm_mass_matrix(a, null(), 7, m.as_mut_ptr(), 49) },
        HriStatus::NullPointer
    );
    let nan = [f64::NAN; 7];
    assert_eq!(
        unsafe { hri_arm_nle(a, q.as_ptr(), nan.as_ptr(), 7, qdd.as_mut_ptr(), 7) },
        HriStatus::NonFinite
    );
    assert_eq!(
        unsafe {
            hri_arm_joint_torques(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                7,
                f.as_ptr(),
                null(),
                -1.0,
                torque.as_mut_ptr(),
                null_mut(),
                7,
            )
        },
        HriStatus::InvalidValue
    );
    assert_eq!(hri_arm_destroy(a), HriStatus::Ok);
    assert_eq!(
        unsafe { hri_arm_gravity(a, q.as_ptr(), 7, qdd.as_mut_ptr(), 7) },
        HriStatus::BadHandle
    );
    // A refused arm.
    let bad = CString::new("kuka").unwrap();
    assert_eq!(
        unsafe { hri_arm_new_bundled(bad.as_ptr(), &mut a, err.as_mut_ptr(), err.len()) },
        HriStatus::Config
    );
}

/// The bundled Panda without gravity changes: the chain the scenario's arm is built from.
fn hri_urdf_panda() -> hri_manipulator::SerialChain<7> {
    use hri_urdf::FromUrdf;
    hri_manipulator::SerialChain::<7>::from_urdf_str(
        hri_urdf::PANDA_URDF,
        &hri_urdf::panda_options(),
    )
    .unwrap()
}

#[test]
fn a_panic_stays_inside() {
    assert_eq!(hri_selftest_panic(), HriStatus::Panic);
}

#[test]
fn the_c_closed_loops_reference_is_the_rust_sampled_panda_runs_c() {
    // `tests/c/closed_loop.c` (run by .ci/run) compares its C with this file's value: the Rust
    // sampled-data Panda study's, 50 s.
    let expected: f64 = include_str!("c/panda_sampled.expected")
        .trim()
        .parse()
        .unwrap();
    let mut c = hri_arm::ArmScenarioConfig::from_toml(PANDA).unwrap();
    c.simulation.loop_kind = hri_scenarios::LoopConfig::Sampled { rate_hz: 1000.0 };
    let run = hri_arm::ArmScenario::new(c).unwrap().run();
    assert!(run.completed());
    assert_eq!(run.metrics.cost_c_n2s, expected);
}

#[test]
fn the_plants_forward_dynamics_and_the_start_posture_are_the_scenarios() {
    let text = CString::new(PANDA).unwrap();
    let mut a = 0;
    assert_eq!(
        unsafe { hri_arm_new_from_scenario(text.as_ptr(), null(), &mut a, null_mut(), 0) },
        HriStatus::Ok
    );
    let s = hri_arm::ArmScenario::from_toml(PANDA).unwrap();
    let mut q = [0.0; 7];
    assert_eq!(
        unsafe { hri_arm_start_posture(a, q.as_mut_ptr(), 7) },
        HriStatus::Ok
    );
    assert_eq!(q.to_vec(), s.start_posture());
    let (tau, f, qd) = ([1.0, 2.0, -1.0], [0.5, 0.0, 0.2], [0.1; 7]);
    let mut qdd = [0.0; 7];
    assert_eq!(
        unsafe {
            hri_arm_forward_dynamics(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                7,
                tau.as_ptr(),
                f.as_ptr(),
                qdd.as_mut_ptr(),
                7,
            )
        },
        HriStatus::Ok
    );
    // The plant's map: the task part moves the tool by Λ⁻¹(τ + f) at rest of the null space.
    assert!(qdd.iter().all(|x| x.is_finite()));
    assert_eq!(
        unsafe {
            hri_arm_forward_dynamics(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                7,
                tau.as_ptr(),
                null(),
                qdd.as_mut_ptr(),
                7,
            )
        },
        HriStatus::NullPointer
    );
    let mut bundled = 0;
    let name = CString::new("ur5").unwrap();
    assert_eq!(
        unsafe { hri_arm_new_bundled(name.as_ptr(), &mut bundled, null_mut(), 0) },
        HriStatus::Ok
    );
    let mut q6 = [0.0; 6];
    assert_eq!(
        unsafe { hri_arm_start_posture(bundled, q6.as_mut_ptr(), 6) },
        HriStatus::Config
    );
    assert_eq!(hri_arm_destroy(bundled), HriStatus::Ok);
    assert_eq!(hri_arm_destroy(a), HriStatus::Ok);
}

#[test]
fn files_urdf_arms_and_the_loops_faults_by_name() {
    // A controller from a file; a missing file names itself.
    let path = CString::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hri-arm/scenarios/panda-adaptive.toml"
    ))
    .unwrap();
    let mut h = 0;
    let mut err = [0 as std::ffi::c_char; 256];
    assert_eq!(
        unsafe {
            hri_controller_new_from_file(
                path.as_ptr(),
                1e-3,
                3.0,
                null(),
                0,
                &mut h,
                err.as_mut_ptr(),
                err.len(),
            )
        },
        HriStatus::Ok
    );
    let mut dim = 0;
    assert_eq!(
        unsafe { hri_controller_task_dim(h, &mut dim) },
        HriStatus::Ok
    );
    assert_eq!(dim, 3);
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
    let missing = CString::new("/no/such/scenario.toml").unwrap();
    assert_eq!(
        unsafe {
            hri_controller_new_from_file(
                missing.as_ptr(),
                1e-3,
                3.0,
                null(),
                0,
                &mut h,
                err.as_mut_ptr(),
                err.len(),
            )
        },
        HriStatus::Config
    );
    let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    assert!(msg.contains("/no/such/scenario.toml"), "{msg}");
    // An arm from a URDF file: the UR5's, as bundled.
    let urdf = CString::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hri-urdf/robots/ur5/ur5_robot.urdf"
    ))
    .unwrap();
    let tool0 = CString::new("tool0").unwrap();
    let mut a = 0;
    assert_eq!(
        unsafe {
            hri_arm_new_urdf(
                urdf.as_ptr(),
                tool0.as_ptr(),
                null(),
                &mut a,
                err.as_mut_ptr(),
                err.len(),
            )
        },
        HriStatus::Ok
    );
    let mut n = 0;
    assert_eq!(unsafe { hri_arm_joints(a, &mut n) }, HriStatus::Ok);
    assert_eq!(n, 6);
    assert_eq!(hri_arm_destroy(a), HriStatus::Ok);
    let nolink = CString::new("nolink").unwrap();
    assert_eq!(
        unsafe {
            hri_arm_new_urdf(
                urdf.as_ptr(),
                nolink.as_ptr(),
                null(),
                &mut a,
                err.as_mut_ptr(),
                err.len(),
            )
        },
        HriStatus::Config
    );
    let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    assert!(msg.contains("nolink"), "{msg}");
    // The barrier reached: named as such, the safe command written.
    let h = controller(PAPER).unwrap();
    let (x_d, far) = ([1.5, 1.0], [3.5, 1.0]);
    let z = [0.0, 0.0];
    let mut tau = [f64::NAN; 2];
    assert_eq!(
        step(h, 0.0, [&far, &z, &x_d, &z, &z, &z], &mut tau),
        HriStatus::FaultBarrierReached
    );
    assert!(tau.iter().all(|x| x.is_finite()));
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
}

/// Two threads stepping one controller at once: every call is refused with `Busy` or done,
/// never both at once (the command of each done call is finite and the state stays finite).
#[test]
fn two_threads_on_one_handle_get_busy_instead_of_a_race() {
    let text = CString::new(PANDA).unwrap();
    let mut c = 0;
    assert_eq!(
        unsafe { hri_controller_new(text.as_ptr(), 1e-3, 1e9, null(), 0, &mut c, null_mut(), 0) },
        HriStatus::Ok
    );
    let clock = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let work = |c: u64, clock: std::sync::Arc<std::sync::atomic::AtomicU64>| {
        move || {
            let (mut busy, mut done) = (0u32, 0u32);
            let x = [0.3, 0.1, 0.5];
            let zero = [0.0; 3];
            let mut tau = [0.0; 3];
            for _ in 0..20_000 {
                let k = clock.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let t = k as f64 * 1e-3;
                let s = unsafe {
                    hri_controller_step(
                        c,
                        t,
                        x.as_ptr(),
                        zero.as_ptr(),
                        x.as_ptr(),
                        zero.as_ptr(),
                        zero.as_ptr(),
                        zero.as_ptr(),
                        3,
                        tau.as_mut_ptr(),
                    )
                };
                match s {
                    HriStatus::Busy => busy += 1,
                    HriStatus::Ok | HriStatus::FaultNotLater | HriStatus::FaultGap => {
                        assert!(tau.iter().all(|v| v.is_finite()));
                        done += 1;
                    }
                    other => panic!("status {other:?}"),
                }
            }
            (busy, done)
        }
    };
    let a = std::thread::spawn(work(c, clock.clone()));
    let b = std::thread::spawn(work(c, clock.clone()));
    let ((ba, da), (bb, db)) = (a.join().unwrap(), b.join().unwrap());
    assert_eq!(ba + da + bb + db, 40_000);
    println!("busy {} of 40000 calls", ba + bb);
    let mut len = 0;
    unsafe { hri_controller_state_len(c, &mut len) };
    let mut state = vec![0.0; len];
    assert_eq!(
        unsafe { hri_controller_save(c, state.as_mut_ptr(), len) },
        HriStatus::Ok
    );
    assert!(state[..len - 5].iter().all(|v| v.is_finite()));
    assert_eq!(hri_controller_destroy(c), HriStatus::Ok);
}

/// A study's run from C: the figures of merit of a scenario file equal the Rust run's, and a
/// file that is not one is refused naming it.
#[test]
fn a_scenario_file_runs_and_gives_its_figures_of_merit() {
    let path = CString::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hri-arm/scenarios/panda-adaptive.toml"
    ))
    .unwrap();
    let mut f = HriFigures {
        cost_c_n2s: 0.0,
        max_e1_m: 0.0,
        max_e1_settled_m: 0.0,
        final_b_r: [0.0; 6],
        task_dim: 0,
        cost_torque_n2m2s: 0.0,
        max_e1_o_rad: 0.0,
        max_e1_o_settled_rad: 0.0,
        completed: 0,
        failure_t_s: 0.0,
        limit_excursions: 7,
    };
    let mut err = [0 as std::ffi::c_char; 256];
    assert_eq!(
        unsafe { hri_run_scenario_file(path.as_ptr(), 2.0, &mut f, err.as_mut_ptr(), err.len()) },
        HriStatus::Ok
    );
    let mut c = hri_arm::ArmScenarioConfig::from_toml(PANDA).unwrap();
    c.time.t_final_s = 2.0;
    c.time.settle_time_s = 1.0;
    let run = hri_arm::ArmScenario::new(c).unwrap().run();
    assert_eq!(f.cost_c_n2s, run.metrics.cost_c_n2s);
    assert_eq!(f.max_e1_m, run.metrics.max_e1_m);
    assert_eq!(f.final_b_r[..3], run.metrics.final_b_r);
    assert!(f.final_b_r[3..].iter().all(|b| b.is_nan()));
    assert_eq!((f.task_dim, f.completed, f.limit_excursions), (3, 1, 0));
    assert!(f.failure_t_s.is_nan() && f.cost_torque_n2m2s.is_nan() && f.max_e1_o_rad.is_nan());
    // A pose scenario's text: six axes, the torque's C and the orientation's error beside.
    let mut c = hri_arm::ArmScenarioConfig::from_toml(hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap();
    c.time.t_final_s = 1.0;
    c.time.settle_time_s = 0.5;
    let text = CString::new(hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap();
    assert_eq!(
        unsafe { hri_run_scenario(text.as_ptr(), 1.0, &mut f, err.as_mut_ptr(), err.len()) },
        HriStatus::Ok
    );
    let run = hri_arm::PoseScenario::new(c).unwrap().run();
    let o = run.metrics.orientation.unwrap();
    assert_eq!((f.task_dim, f.completed), (6, 1));
    assert_eq!(f.final_b_r, run.metrics.final_b_r);
    assert_eq!(
        (
            f.cost_c_n2s,
            f.cost_torque_n2m2s,
            f.max_e1_o_rad,
            f.max_e1_o_settled_rad
        ),
        (
            run.metrics.cost_c_n2s,
            o.cost_torque_n2m2s,
            o.max_e1_rad,
            o.max_e1_settled_rad
        )
    );
    // A planar scenario's text, shortened to 0.5 s: two axes, the third B_r NaN.
    let text = CString::new(hri_scenarios::PAPER_ADAPTIVE_TOML).unwrap();
    assert_eq!(
        unsafe { hri_run_scenario(text.as_ptr(), 0.5, &mut f, err.as_mut_ptr(), err.len()) },
        HriStatus::Ok
    );
    assert_eq!((f.task_dim, f.completed), (2, 1));
    assert!(f.final_b_r[2].is_nan());
    let dev = CString::new("/dev/null").unwrap();
    assert_eq!(
        unsafe { hri_run_scenario_file(dev.as_ptr(), 0.0, &mut f, err.as_mut_ptr(), err.len()) },
        HriStatus::Config
    );
    let message = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }.to_string_lossy();
    assert!(
        message.contains("/dev/null") && message.contains("not a regular file"),
        "{message}"
    );
}

/// The joints' excursions over the description's limits reach C as their count: the Panda's
/// file with joint 2's effort limit at 20 N·m (its study needs ~48) has one.
#[test]
fn the_excursions_over_the_descriptions_limits_are_counted() {
    let urdf = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hri-urdf/robots/panda/panda.urdf"
    ))
    .unwrap();
    let at = urdf.find("<joint name=\"panda_joint2\"").unwrap();
    let weak = format!(
        "{}{}",
        &urdf[..at],
        urdf[at..].replacen("effort=\"87.0\"", "effort=\"20.0\"", 1)
    );
    assert_ne!(weak, urdf);
    let path = std::env::temp_dir().join(format!("hri-c-weak-{}.urdf", std::process::id()));
    std::fs::write(&path, weak).unwrap();
    let text = PANDA.replace(
        "model = \"panda\"",
        &format!(
            "urdf = {:?}\nend_link = \"panda_hand_tcp\"\nlocked_joints = {{ \
             panda_finger_joint1 = 0.0, panda_finger_joint2 = 0.0 }}",
            path.display().to_string()
        ),
    );
    assert_ne!(text, PANDA);
    let text = CString::new(text).unwrap();
    let mut f = std::mem::MaybeUninit::<HriFigures>::zeroed();
    let mut err = [0 as std::ffi::c_char; 512];
    let status =
        unsafe { hri_run_scenario(text.as_ptr(), 0.5, f.as_mut_ptr(), err.as_mut_ptr(), 512) };
    let message = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }.to_string_lossy();
    assert_eq!(status, HriStatus::Ok, "{message}");
    let f = unsafe { f.assume_init() };
    assert_eq!((f.completed, f.limit_excursions), (1, 1));
    std::fs::remove_file(&path).ok();
}

/// A wall-mounted arm from its scenario file's text alone: `robot.gravity_m_s2` reaches the
/// C ABI's model.
#[test]
fn the_robots_gravity_is_the_scenarios() {
    let floor = PANDA.replace(
        "gravity_compensation = true",
        "gravity_compensation = false",
    );
    assert_ne!(floor, PANDA);
    let wall = floor.replace("[robot]\n", "[robot]\ngravity_m_s2 = [9.81, 0.0, 0.0]\n");
    assert_ne!(wall, floor);
    let q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7];
    let g = |text: &str| {
        let (t, mut a, mut g) = (CString::new(text).unwrap(), 0, [0.0; 7]);
        assert_eq!(
            unsafe { hri_arm_new_from_scenario(t.as_ptr(), null(), &mut a, null_mut(), 0) },
            HriStatus::Ok
        );
        assert_eq!(
            unsafe { hri_arm_gravity(a, q.as_ptr(), 7, g.as_mut_ptr(), 7) },
            HriStatus::Ok
        );
        assert_eq!(hri_arm_destroy(a), HriStatus::Ok);
        g
    };
    let (g_floor, g_wall) = (g(&floor), g(&wall));
    // The Rust chain with that gravity is the reference.
    let mut o = hri_urdf::panda_options();
    o.gravity_m_s2 = [9.81, 0.0, 0.0];
    let chain = hri_urdf::Description::parse(hri_urdf::PANDA_URDF)
        .unwrap()
        .chain::<7>(&o)
        .unwrap();
    let want = chain.gravity_torque(&mut hri_manipulator::ChainData::new(), &q.into());
    for i in 0..7 {
        assert!((g_wall[i] - want[i]).abs() < 1e-12, "{g_wall:?} {want:?}");
    }
    assert!(
        g_wall
            .iter()
            .zip(&g_floor)
            .any(|(a, b)| (a - b).abs() > 1.0)
    );
}

/// The controller integrates the time its samples say passed: stepped at 500 Hz, a 1 kHz
/// controller gives the commands of one made for 500 Hz (to 1e-10), and a sample 2.5 periods
/// after the last moves its state by 2.5 periods, not one.
#[test]
fn the_loops_integrate_the_measured_interval() {
    let at = |period_s: f64| {
        let text = CString::new(PANDA).unwrap();
        let mut h = 0;
        let s = unsafe {
            hri_controller_new(
                text.as_ptr(),
                period_s,
                3.0,
                null(),
                0,
                &mut h,
                null_mut(),
                0,
            )
        };
        assert_eq!(s, HriStatus::Ok);
        h
    };
    // A tool that leaves the plan and a human whose push ramps in, from rest on the plan at
    // t = 0 (as a run starts): the loops have something to learn. (The first sample advances
    // by the nominal period — no earlier sample says the interval — which is why the two
    // controllers start alike only from such a start.)
    let signals = |t: f64| {
        let ramp = 1.0 - (-(10.0 * t).powi(2)).exp();
        let x_d = [0.45, 0.15 * t.cos(), 0.45 + 0.15 * t.sin()];
        let x = [x_d[0] + 0.01 * t.sin(), x_d[1] - 0.02 * t.sin(), x_d[2]];
        let f = [2.0 * ramp * t.cos(), -ramp, 0.5 * ramp];
        let x_dot = [
            0.01 * t.cos(),
            -0.15 * t.sin() - 0.02 * t.cos(),
            0.15 * t.cos(),
        ];
        (
            x,
            x_dot,
            x_d,
            [0.0, -0.15 * t.sin(), 0.15 * t.cos()],
            [0.0; 3],
            f,
        )
    };
    // `fast` (1 kHz) and `slow` (500 Hz) on the 500 Hz clock; `nominal` (1 kHz) fed the same
    // samples on its own 1 kHz clock: what the loops computed when they integrated by the
    // nominal period whatever the timestamps.
    let (fast, slow, nominal) = (at(1e-3), at(2e-3), at(1e-3));
    let (mut now, mut before) = (0.0_f64, 0.0_f64);
    for k in 0..500 {
        let t = k as f64 * 2e-3;
        let (x, xd, x_d, x_d_dot, x_d_ddot, f) = signals(t);
        let (mut a, mut b, mut c) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let v: [&[f64]; 6] = [&x, &xd, &x_d, &x_d_dot, &x_d_ddot, &f];
        assert_eq!(step(fast, t, v, &mut a), HriStatus::Ok);
        assert_eq!(step(slow, t, v, &mut b), HriStatus::Ok);
        assert_eq!(step(nominal, k as f64 * 1e-3, v, &mut c), HriStatus::Ok);
        for i in 0..3 {
            now = now.max((a[i] - b[i]).abs() / b[i].abs().max(1.0));
            before = before.max((c[i] - b[i]).abs() / b[i].abs().max(1.0));
        }
    }
    // What is left is the first sample's interval, the nominal period (no earlier sample says
    // it): 3e-5 relative here, against 1e-2 and more with the nominal period throughout.
    assert!(now < 1e-4 && before > 100.0 * now, "{now:e} vs {before:e}");
    assert_eq!(hri_controller_destroy(nominal), HriStatus::Ok);
    // 2.5 periods: after the same two samples seen 2.5 ms or 1 ms apart, the next command
    // (of the state the second sample advanced) differs by far more than rounding.
    let third = |gap: f64| {
        let h = at(1e-3);
        let (x, xd, x_d, x_d_dot, x_d_ddot, f) = signals(0.0);
        let mut tau = [0.0; 3];
        for t in [0.0, gap, gap + 1e-3] {
            let v: [&[f64]; 6] = [&x, &xd, &x_d, &x_d_dot, &x_d_ddot, &f];
            assert_eq!(step(h, t, v, &mut tau), HriStatus::Ok);
        }
        assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
        tau
    };
    let (long, short) = (third(2.5e-3), third(1e-3));
    let d = (0..3)
        .map(|i| (long[i] - short[i]).abs())
        .fold(0.0, f64::max);
    assert!(d > 1e-6, "{long:?} vs {short:?}");
    for h in [fast, slow] {
        assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
    }
}

/// The pose task through the C ABI (beyond the paper): the controller of the Panda's pose
/// scenario steps six axes and gives the Rust sampled-data pose run's commands to round-off;
/// the tool's coordinates from its position and rotation are the run's `x`; what is not a
/// rotation, and a position task's controller, are refused.
#[test]
fn the_pose_controller_gives_the_rust_sampled_pose_runs_commands() {
    let mut c = hri_arm::ArmScenarioConfig::from_toml(hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap();
    c.time.t_final_s = 1.0;
    c.time.settle_time_s = 0.5;
    c.time.output_interval_s = 1e-3;
    c.simulation.loop_kind = hri_scenarios::LoopConfig::Sampled { rate_hz: 1000.0 };
    let s = hri_arm::PoseScenario::new(c.clone()).unwrap();
    let run = s.run();
    assert!(run.completed(), "{:?}", run.failure);
    let col = |n: &str| run.trace.column(n).unwrap();
    let axes = |p: &str| [1, 2, 3, 4, 5, 6].map(|i| col(&format!("{p}{i}")));
    let (t, x, v, f, tau) = (col("t"), axes("x"), axes("x_dot"), axes("f_h"), axes("tau"));
    let h = controller(&c.to_toml()).unwrap();
    let mut dim = 0;
    assert_eq!(
        unsafe { hri_controller_task_dim(h, &mut dim) },
        HriStatus::Ok
    );
    assert_eq!(dim, 6);
    let mut worst = 0.0_f64;
    for k in 0..t.len() {
        let at = |a: &[Vec<f64>; 6]| std::array::from_fn::<f64, 6, _>(|i| a[i][k]);
        let d = s.desired_at(t[k]);
        let mut out = [0.0; 6];
        let status = step(
            h,
            t[k],
            [
                &at(&x),
                &at(&v),
                d.p.as_slice(),
                d.v.as_slice(),
                d.a.as_slice(),
                &at(&f),
            ],
            &mut out,
        );
        assert_eq!(status, HriStatus::Ok, "t = {}", t[k]);
        for i in 0..6 {
            worst = worst.max((out[i] - tau[i][k]).abs() / (1.0 + tau[i][k].abs()));
        }
    }
    assert!(worst <= 1e-12, "{worst}");
    // The tool's pose at the start as the task's coordinates: the run's x at t = 0.
    let arm = hri_api::Scenario::of_arm(c.clone()).unwrap().arm().unwrap();
    let q0 = s.start_posture();
    let (mut p, mut r) = ([0.0; 3], [0.0; 9]);
    let mut arm = arm;
    arm.tool_position(&q0, &mut p).unwrap();
    arm.tool_rotation(&q0, &mut r).unwrap();
    let mut coords = [0.0; 6];
    let pose = |p: &[f64], r: &[f64], out: &mut [f64; 6]| unsafe {
        hri_controller_pose_coordinates(h, p.as_ptr(), r.as_ptr(), out.as_mut_ptr())
    };
    assert_eq!(pose(&p, &r, &mut coords), HriStatus::Ok);
    for i in 0..6 {
        assert!(
            (coords[i] - x[i][0]).abs() < 1e-12,
            "{coords:?} against x(0)"
        );
    }
    // The wrench of the first sample to joint torques: the Rust arm's, bit for bit.
    let text = CString::new(c.to_toml()).unwrap();
    let (mut handle, mut err) = (0, [0 as std::ffi::c_char; 256]);
    assert_eq!(
        unsafe {
            hri_arm_new_from_scenario(
                text.as_ptr(),
                null(),
                &mut handle,
                err.as_mut_ptr(),
                err.len(),
            )
        },
        HriStatus::Ok
    );
    let w: [f64; 6] = std::array::from_fn(|i| tau[i][0]);
    let (mut ours, mut theirs, mut total, mut force) = ([0.0; 7], [0.0; 7], [0.0; 7], [0.0; 6]);
    let qd = [0.05; 7];
    let status = unsafe {
        hri_arm_pose_joint_torques(
            handle,
            q0.as_ptr(),
            qd.as_ptr(),
            7,
            w.as_ptr(),
            null(),
            1e-3,
            ours.as_mut_ptr(),
            null_mut(),
            7,
        )
    };
    assert_eq!(status, HriStatus::Ok);
    let out = hri_api::JointTorquesOut {
        torque: &mut theirs,
        total: &mut total,
        task_force: &mut force,
    };
    arm.joint_torques(&q0, &qd, &w, None, 1e-3, out).unwrap();
    assert_eq!(ours, theirs);
    assert_eq!(hri_arm_destroy(handle), HriStatus::Ok);
    let mut bad = r;
    bad[0] *= 1.1;
    assert_eq!(pose(&p, &bad, &mut coords), HriStatus::InvalidValue);
    bad[0] = f64::NAN;
    assert_eq!(pose(&p, &bad, &mut coords), HriStatus::NonFinite);
    assert_eq!(
        unsafe { hri_controller_pose_coordinates(h, p.as_ptr(), null(), coords.as_mut_ptr()) },
        HriStatus::NullPointer
    );
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
    // A position task has no orientation.
    let h = controller(PANDA).unwrap();
    assert_eq!(
        unsafe { hri_controller_pose_coordinates(h, p.as_ptr(), r.as_ptr(), coords.as_mut_ptr()) },
        HriStatus::InvalidValue
    );
    assert_eq!(hri_controller_destroy(h), HriStatus::Ok);
}

/// The wrist sensor's pipeline and the momentum observer through the C ABI: the Rust
/// boundary's results, each refusal a status, the state through flat doubles.
#[test]
fn the_sensor_and_the_observer_give_the_boundary_s_results() {
    let config = CString::new(
        "rate_hz = 1000.0\nbias = { kind = \"zero_at\", t_s = 0.0 }\ntool_mass_kg = 0.5\ntool_com_m = [0.0, 0.0, 0.04]\n",
    )
    .unwrap();
    let (mut s, mut err) = (0u64, [0 as std::ffi::c_char; 256]);
    assert_eq!(
        unsafe { hri_sensor_new(config.as_ptr(), &mut s, err.as_mut_ptr(), err.len()) },
        HriStatus::Ok
    );
    let eye = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let resting = [0.1, 0.2, -0.5 * 9.81 + 0.3, 0.0, 0.0, 0.0];
    let (mut w, mut zeroed) = ([0.0; 6], 0);
    let st = unsafe {
        hri_sensor_step(
            s,
            0.0,
            resting.as_ptr(),
            eye.as_ptr(),
            w.as_mut_ptr(),
            &mut zeroed,
        )
    };
    assert_eq!((st, zeroed), (HriStatus::Ok, 1));
    assert!(w.iter().all(|v| v.abs() < 1e-12), "{w:?}");
    let mut nan = resting;
    nan[2] = f64::NAN;
    let st = unsafe {
        hri_sensor_step(
            s,
            0.001,
            nan.as_ptr(),
            eye.as_ptr(),
            w.as_mut_ptr(),
            null_mut(),
        )
    };
    assert_eq!(st, HriStatus::NonFinite);
    let skew = [1.0, 0.2, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let st = unsafe {
        hri_sensor_step(
            s,
            0.001,
            resting.as_ptr(),
            skew.as_ptr(),
            w.as_mut_ptr(),
            null_mut(),
        )
    };
    assert_eq!(st, HriStatus::InvalidValue);
    let mut state = [0.0; 14];
    assert_eq!(
        unsafe { hri_sensor_state(s, state.as_mut_ptr(), 14) },
        HriStatus::Ok
    );
    assert_eq!(
        unsafe { hri_sensor_state(s, state.as_mut_ptr(), 13) },
        HriStatus::WrongLength
    );
    assert_eq!(
        unsafe { hri_sensor_set_state(s, state.as_ptr(), 14) },
        HriStatus::Ok
    );
    assert_eq!(
        unsafe { hri_sensor_set_state(s, state.as_ptr(), 10) },
        HriStatus::WrongLength
    );
    assert_eq!(hri_sensor_destroy(s), HriStatus::Ok);
    assert_eq!(
        unsafe {
            hri_sensor_step(
                s,
                0.002,
                resting.as_ptr(),
                eye.as_ptr(),
                w.as_mut_ptr(),
                null_mut(),
            )
        },
        HriStatus::BadHandle
    );
    let bad = CString::new("rate_hz = 0.0\nbias = { kind = \"zero_at\", t_s = 0.0 }\ntool_mass_kg = 0.0\ntool_com_m = [0.0, 0.0, 0.0]\n").unwrap();
    assert_eq!(
        unsafe { hri_sensor_new(bad.as_ptr(), &mut s, err.as_mut_ptr(), err.len()) },
        HriStatus::Config
    );
    let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    assert!(msg.contains("rate_hz"), "{msg}");

    // The observer of a bundled Panda against the boundary's.
    let name = CString::new("panda").unwrap();
    let mut arm = 0;
    assert_eq!(
        unsafe { hri_arm_new_bundled(name.as_ptr(), &mut arm, null_mut(), 0) },
        HriStatus::Ok
    );
    let oc = CString::new("gain_per_s = 40.0\ntorque_quadrature = \"held\"\n").unwrap();
    let mut o = 0;
    assert_eq!(
        unsafe { hri_observer_new(arm, oc.as_ptr(), &mut o, err.as_mut_ptr(), err.len()) },
        HriStatus::Ok
    );
    let mut rust = hri_api::ForceObserver::new(
        &hri_api::Arm::bundled("panda").unwrap(),
        &hri_api::toml::from_str("gain_per_s = 40.0\ntorque_quadrature = \"held\"\n").unwrap(),
    )
    .unwrap();
    let q = [0.1, -0.4, 0.2, -2.1, 0.1, 1.7, 0.6];
    let (mut r, mut want) = ([0.0; 7], [0.0; 7]);
    for k in 0..50 {
        let t = k as f64 * 1e-3;
        let qd = [0.01 * k as f64; 7];
        let tau = [0.5, -1.0, 0.2, 3.0, 0.1, 0.3, -0.1];
        let st = unsafe {
            hri_observer_step(
                o,
                t,
                q.as_ptr(),
                qd.as_ptr(),
                tau.as_ptr(),
                7,
                r.as_mut_ptr(),
            )
        };
        assert_eq!(st, HriStatus::Ok);
        rust.step(t, &q, &qd, &tau, &mut want).unwrap();
        assert_eq!(r, want);
    }
    let (mut f, mut singular) = ([0.0; 3], 1);
    let st = unsafe {
        hri_observer_wrench(
            o,
            q.as_ptr(),
            r.as_ptr(),
            7,
            f.as_mut_ptr(),
            3,
            &mut singular,
        )
    };
    assert_eq!((st, singular), (HriStatus::Ok, 0));
    let st =
        unsafe { hri_observer_wrench(o, q.as_ptr(), r.as_ptr(), 7, f.as_mut_ptr(), 2, null_mut()) };
    assert_eq!(st, HriStatus::WrongLength);
    let st = unsafe {
        hri_observer_step(
            o,
            0.0,
            q.as_ptr(),
            q.as_ptr(),
            q.as_ptr(),
            7,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(st, HriStatus::InvalidValue, "a time not after the last");
    let st = unsafe {
        hri_observer_step(
            o,
            1.0,
            q.as_ptr(),
            q.as_ptr(),
            q.as_ptr(),
            6,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(st, HriStatus::WrongLength);
    let mut len = 0;
    assert_eq!(
        unsafe { hri_observer_state_len(o, &mut len) },
        HriStatus::Ok
    );
    assert_eq!(len, 23);
    let mut state = vec![0.0; len];
    assert_eq!(
        unsafe { hri_observer_state(o, state.as_mut_ptr(), len) },
        HriStatus::Ok
    );
    assert_eq!(hri_observer_reset(o), HriStatus::Ok);
    assert_eq!(
        unsafe { hri_observer_set_state(o, state.as_ptr(), len) },
        HriStatus::Ok
    );
    state[7] = f64::NAN;
    assert_eq!(
        unsafe { hri_observer_set_state(o, state.as_ptr(), len) },
        HriStatus::NonFinite
    );
    let zero = CString::new("gain_per_s = 0.0\n").unwrap();
    let mut o2 = 0;
    assert_eq!(
        unsafe { hri_observer_new(arm, zero.as_ptr(), &mut o2, err.as_mut_ptr(), err.len()) },
        HriStatus::Config
    );
    assert_eq!(hri_observer_destroy(o), HriStatus::Ok);
    assert_eq!(hri_arm_destroy(arm), HriStatus::Ok);
}
