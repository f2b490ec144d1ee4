//! The data: a caller's scratch for the algorithms, and the placements of one state.

use super::SerialChain;
use crate::spatial::{Articulated, Force, Inertia, Motion, Placement};
use nalgebra::Vector3;

/// A chain's identity for the placements a [`ChainData`] keeps: a number drawn once per chain
/// built (a clone has its parameters and so its number). Not part of a chain's value: two
/// chains built alike compare equal whatever their numbers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Identity(pub(super) u64);

impl Identity {
    pub(super) fn next() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Self(NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
    }
}

impl PartialEq for Identity {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Caller-owned scratch for the algorithms of a [`SerialChain`]: per-body placements,
/// velocities, accelerations, forces and inertias. Create one per thread with
/// [`ChainData::new`] and reuse it; nothing in it is read before an algorithm has written it.
///
/// It keeps the placements of the last `q` it was used at, with the chain they are of: the
/// algorithms called at one state (the tool's kinematics, then CRBA and RNEA) compute them
/// once. Any other chain or `q` recomputes them, so one scratch may serve any chain.
#[derive(Debug, Clone)]
pub struct ChainData<const N: usize> {
    /// The chain and the `q` (bit for bit) that `local` holds, and whether `world` is of them.
    pub(super) placed: Option<(u64, [u64; N], bool)>,
    pub(super) local: [Placement; N],
    pub(super) world: [Placement; N],
    pub(super) v: [Motion; N],
    pub(super) a: [Motion; N],
    pub(super) c: [Motion; N],
    pub(super) f: [Force; N],
    pub(super) composite: [Inertia; N],
    pub(super) articulated: [Articulated; N],
    pub(super) u_vec: [Force; N],
    pub(super) d: [f64; N],
    pub(super) u: [f64; N],
}

impl<const N: usize> ChainData<N> {
    /// Scratch for an `N`-joint chain (on the stack; about 0.7 kB per joint).
    pub fn new() -> Self {
        Self {
            placed: None,
            local: [Placement::IDENTITY; N],
            world: [Placement::IDENTITY; N],
            v: [Motion::ZERO; N],
            a: [Motion::ZERO; N],
            c: [Motion::ZERO; N],
            f: [Force::ZERO; N],
            composite: [Inertia::ZERO; N],
            articulated: [Articulated::ZERO; N],
            u_vec: [Force::ZERO; N],
            d: [0.0; N],
            u: [0.0; N],
        }
    }
}

impl<const N: usize> Default for ChainData<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The placements of every body at one `q`, borrowed from the scratch that holds them; what
/// [`SerialChain::forward_kinematics`] returns.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics<'a, const N: usize> {
    pub(super) chain: &'a SerialChain<N>,
    pub(super) world: &'a [Placement; N],
}

impl<const N: usize> Kinematics<'_, N> {
    /// Placement of body `i`'s frame (the frame of joint `i`'s child link) in the world.
    ///
    /// # Panics
    /// If `i >= N`.
    #[track_caller]
    pub fn body(&self, i: usize) -> Placement {
        self.world[i]
    }

    /// Placement of a link frame in the world, by its index in [`SerialChain::frames`].
    ///
    /// # Panics
    /// If `frame` is not an index of [`SerialChain::frames`].
    #[track_caller]
    pub fn frame(&self, frame: usize) -> Placement {
        let f = &self.chain.frames[frame];
        match f.body {
            Some(b) => self.world[b].compose(&f.placement),
            None => f.placement,
        }
    }

    /// The world position of the tool point (m).
    pub fn tool_position(&self) -> Vector3<f64> {
        self.world[N - 1].transform_point(&self.chain.tool)
    }
}
