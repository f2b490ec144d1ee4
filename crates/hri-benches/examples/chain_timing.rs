//! The project's chain algorithms timed the way `pinocchio/bench.cpp` times Pinocchio's: `N`
//! random states of a bundled arm (q uniform within the joint limits, v and a in [-1, 1],
//! tau in [-10, 10]), the whole set `RUNS` times, ns per call of each run, the minimum the
//! figure; printed as `name min median`. `cargo xtask bench --against-pinocchio` runs it beside
//! Pinocchio in turn (a comparison tool; the speed goals themselves are criterion's,
//! `benches/chain.rs`).
//!
//! The arm: the Panda (7 joints, to `panda_hand_tcp`), the UR5 (6, to `tool0`) or the UR5's
//! first three joints (to `forearm_link`), so that a result is not one arm's.
//!
//! A fourth argument times that algorithm alone (for a profiler):
//!
//!     cargo run --release -p hri-benches --example chain_timing -- N RUNS [panda | ur5 | ur5-3] [ALGORITHM]

use hri_manipulator::{ChainData, SerialChain};
use hri_urdf::FromUrdf;
use nalgebra::SVector;
use std::hint::black_box;
use std::time::Instant;

/// splitmix64: a seeded uniform in [0, 1) without a dependency.
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

type State<const N: usize> = [SVector<f64, N>; 4];

fn states<const N: usize>(chain: &SerialChain<N>, n: usize) -> Vec<State<N>> {
    let mut u = Uniform(7);
    (0..n)
        .map(|_| {
            let q = SVector::from_fn(|k, _| {
                let l = chain.joints()[k].limits;
                l.lower + (l.upper - l.lower) * u.next()
            });
            let mut sym = |s: f64| SVector::<f64, N>::from_fn(|_, _| s * (2.0 * u.next() - 1.0));
            let (v, a, t) = (sym(1.0), sym(1.0), sym(10.0));
            [q, v, a, t]
        })
        .collect()
}

fn time<const N: usize>(
    name: &str,
    s: &[State<N>],
    runs: usize,
    mut f: impl FnMut(&State<N>) -> f64,
) {
    if std::env::args().nth(4).is_some_and(|only| only != name) {
        return;
    }
    let mut sink = 0.0;
    for x in s.iter().take(20_000) {
        sink += f(x);
    }
    let mut per: Vec<f64> = (0..runs)
        .map(|_| {
            let t0 = Instant::now();
            for x in s {
                sink += f(black_box(x));
            }
            t0.elapsed().as_nanos() as f64 / s.len() as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    println!("{name} {:.1} {:.1}", per[0], per[per.len() / 2]);
    black_box(sink);
}

/// Every algorithm on `chain` over `n` states, `runs` runs each.
fn run<const N: usize>(chain: &SerialChain<N>, n: usize, runs: usize) {
    let s = states(chain, n);
    let mut d = ChainData::new();
    time("rnea", &s, runs, |[q, v, a, _]| {
        chain.rnea(&mut d, q, v, a)[0]
    });
    time("fk", &s, runs, |[q, ..]| {
        chain.forward_kinematics(&mut d, q).body(N - 1).translation[0]
    });
    time("crba", &s, runs, |[q, ..]| chain.crba(&mut d, q)[(0, 0)]);
    time("aba", &s, runs, |[q, v, _, t]| {
        chain.aba(&mut d, q, v, t)[0]
    });
    time("jacobian6", &s, runs, |[q, ..]| {
        chain.tool_jacobian6(&mut d, q)[(0, 0)]
    });
}

fn main() {
    let usage =
        "usage: chain_timing N RUNS [panda | ur5 | ur5-3] [rnea | fk | crba | aba | jacobian6]";
    let arg = |i: usize, default: usize| {
        std::env::args()
            .nth(i)
            .map_or(Ok(default), |a| a.parse::<usize>())
            .unwrap_or_else(|e| panic!("argument {i}: {e} ({usage})"))
    };
    let (n, runs) = (arg(1, 200_000).max(1), arg(2, 5).max(1));
    match std::env::args().nth(3).as_deref().unwrap_or("panda") {
        "panda" => run(&hri_urdf::panda(), n, runs),
        "ur5" => run(&hri_urdf::ur5(), n, runs),
        // The UR5 to its forearm: shoulder pan, shoulder lift and elbow, the other joints cut off.
        "ur5-3" => run(&ur5_three(), n, runs),
        other => panic!("arm {other:?}: {usage}"),
    }
}

/// The UR5's first three joints, to the forearm link's origin (the wrist's joints locked at 0).
fn ur5_three() -> SerialChain<3> {
    let mut options = hri_urdf::ChainOptions::to_link(UR5_THREE_TIP);
    options.locked_joints = ["wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
        .map(|j| (j.to_owned(), 0.0))
        .into();
    // The bundled file and a link on it: cannot fail.
    SerialChain::from_urdf_str(hri_urdf::UR5_URDF, &options).expect("the UR5 to its forearm")
}

/// Where the three-joint arm ends (Pinocchio's side keeps the same joints: export_model.py).
const UR5_THREE_TIP: &str = "forearm_link";
