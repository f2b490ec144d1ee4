//! The controller's step and the arm's functions allocate nothing (a counting global
//! allocator; alone in its binary because the allocator counts every thread).

use hri::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static A: Counting = Counting;

const PANDA: &str = include_str!("../../hri-arm/scenarios/panda-adaptive.toml");

#[test]
fn step_and_the_arm_functions_allocate_nothing() {
    let text = CString::new(PANDA).unwrap();
    let (mut c, mut a) = (0, 0);
    assert_eq!(
        unsafe { hri_controller_new(text.as_ptr(), 1e-3, 3.0, null(), 0, &mut c, null_mut(), 0) },
        HriStatus::Ok
    );
    assert_eq!(
        unsafe { hri_arm_new_from_scenario(text.as_ptr(), null(), &mut a, null_mut(), 0) },
        HriStatus::Ok
    );
    let mut len = 0;
    assert_eq!(
        unsafe { hri_controller_state_len(c, &mut len) },
        HriStatus::Ok
    );
    let mut saved = vec![0.0; len];
    let q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7];
    let qd = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
    let (mut x, mut j, mut m, mut out7, mut tau) =
        ([0.0; 3], [0.0; 21], [0.0; 49], [0.0; 7], [0.0; 3]);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        unsafe {
            hri_arm_tool_position(a, q.as_ptr(), 7, x.as_mut_ptr(), 3);
            hri_arm_jacobian(a, q.as_ptr(), 7, j.as_mut_ptr(), 21);
            hri_arm_mass_matrix(a, q.as_ptr(), 7, m.as_mut_ptr(), 49);
            hri_arm_nle(a, q.as_ptr(), qd.as_ptr(), 7, out7.as_mut_ptr(), 7);
            hri_arm_aba(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                qd.as_ptr(),
                7,
                out7.as_mut_ptr(),
                7,
            );
            let xd = [x[0] + 0.01, x[1], x[2]];
            let zero = [0.0; 3];
            let f = [0.5, -0.2, 0.1];
            let s = hri_controller_step(
                c,
                t,
                x.as_ptr(),
                zero.as_ptr(),
                xd.as_ptr(),
                zero.as_ptr(),
                zero.as_ptr(),
                f.as_ptr(),
                3,
                tau.as_mut_ptr(),
            );
            assert_eq!(s, HriStatus::Ok);
            let (mut t_s, mut b_r) = (0.0, [0.0; 3]);
            let s = hri_controller_adapted(
                c,
                &mut t_s,
                std::ptr::null_mut(),
                b_r.as_mut_ptr(),
                std::ptr::null_mut(),
                3,
            );
            assert_eq!((s, t_s), (HriStatus::Ok, t));
            hri_arm_joint_torques(
                a,
                q.as_ptr(),
                qd.as_ptr(),
                7,
                tau.as_ptr(),
                null(),
                1e-3,
                out7.as_mut_ptr(),
                null_mut(),
                7,
            );
            // Faults take the same path: a NaN sample, a wrong length.
            let nan = [f64::NAN; 3];
            hri_controller_step(
                c,
                t + 0.0005,
                nan.as_ptr(),
                zero.as_ptr(),
                xd.as_ptr(),
                zero.as_ptr(),
                zero.as_ptr(),
                f.as_ptr(),
                3,
                tau.as_mut_ptr(),
            );
            hri_arm_nle(a, q.as_ptr(), qd.as_ptr(), 6, out7.as_mut_ptr(), 7);
            hri_controller_save(c, saved.as_mut_ptr(), len);
            hri_controller_restore(c, saved.as_ptr(), len);
        }
    }
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed) - before, 0);
    assert_eq!(hri_controller_destroy(c), HriStatus::Ok);
    assert_eq!(hri_arm_destroy(a), HriStatus::Ok);
}
