//! A serial chain of rigid bodies with revolute and prismatic joints: the `n`-joint arm of
//! eq. (1), with its rigid-body algorithms.
//!
//! The model ([`SerialChain`]) is immutable once built (from a robot description's parts,
//! [`SerialChain::from_parts`]; the crate `hri-urdf` builds it from URDF); every
//! algorithm takes it, a caller-owned scratch [`ChainData`] and the state, and allocates
//! nothing (the Model/Data split of Pinocchio). Body `i` is the rigid body moved by joint `i`
//! (together with everything fixed to it); its frame is the frame of that joint's child link.
//!
//! | quantity | algorithm | function |
//! |---|---|---|
//! | every link frame | forward kinematics | [`SerialChain::forward_kinematics`] |
//! | `τ = M̄ q̈ + C̄ q̇ + Ḡ` | recursive Newton-Euler (RNEA) | [`SerialChain::rnea`] |
//! | `C̄ q̇ + Ḡ` | RNEA at `q̈ = 0` | [`SerialChain::nonlinear_effects`] |
//! | `Ḡ` | RNEA at `q̇ = q̈ = 0` | [`SerialChain::gravity_torque`] |
//! | `M̄` | composite rigid body (CRBA) | [`SerialChain::crba`] |
//! | `q̈` | articulated body (ABA) | [`SerialChain::aba`] |
//! | `C̄` (Christoffel form, Property 1) | composite form of `Σ Jᵀ(I J̇ + B J)` | [`SerialChain::coriolis_matrix`] |
//! | `x`, `J`, `J̇`, `J̇ q̇` of the tool point | geometric | [`SerialChain::tool_jacobian`] … |
//! | `T`, `U` | body sums | [`SerialChain::kinetic_energy`], [`SerialChain::potential_energy`] |

use crate::spatial::{Force, Inertia, Motion, Placement, axis_angle, cross_motion_matrix, skew};
use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

/// What a joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`); position in rad.
    Revolute,
    /// Translation along the axis (URDF `prismatic`); position in m.
    Prismatic,
}

/// A joint's limits as the robot description gives them. Kept on the model for the layers
/// that enforce them; the dynamics algorithms do not read them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); `−∞` for a continuous joint.
    pub lower: f64,
    /// Highest position (rad or m); `+∞` for a continuous joint.
    pub upper: f64,
    /// Largest speed (rad/s or m/s); `+∞` when not given.
    pub velocity: f64,
    /// Largest effort (N·m or N); `+∞` when not given.
    pub effort: f64,
}

/// One joint of a chain: its name in the robot description, kind, axis and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// Joint name.
    pub name: String,
    /// Name of the link it moves (whose frame is the body's frame).
    pub child_link: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint's frame.
    pub axis: Vector3<f64>,
    /// Limits.
    pub limits: JointLimits,
}

/// A named link frame: which body carries it and where on that body it sits.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrame {
    /// Link name.
    pub name: String,
    /// The body it is fixed to; `None` for a link fixed to the base (the world).
    pub body: Option<usize>,
    /// Its placement in that body's frame (or in the world for `body = None`).
    pub placement: Placement,
}

/// The parts of a chain the algorithms read, per joint, by value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Link {
    pub(crate) kind: JointKind,
    pub(crate) axis: Vector3<f64>,
    /// The joint's frame at zero position, in the parent body's frame (the world for joint 0).
    pub(crate) parent_placement: Placement,
    /// The body's inertia about its frame (everything rigidly attached is folded in).
    pub(crate) inertia: Inertia,
}

/// One body of a chain as a description gives it: the joint that moves it, that joint's frame
/// at zero position in the previous body's frame (the world's for the first), and the body's
/// inertia about its frame, with everything rigidly attached folded in.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainBody {
    /// The joint (its axis is normalised by [`SerialChain::from_parts`]).
    pub joint: ChainJoint,
    /// The joint's frame at zero position in the parent body's frame.
    pub parent_placement: Placement,
    /// The body's inertia about its frame.
    pub inertia: Inertia,
}

/// Everything a [`SerialChain`] is made of, for [`SerialChain::from_parts`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChainParts<const N: usize> {
    /// The robot's name.
    pub name: String,
    /// The bodies, base to tip.
    pub bodies: [ChainBody; N],
    /// Every link frame worth naming (FK gives all of them).
    pub frames: Vec<LinkFrame>,
    /// The tool point in the last body's frame (m).
    pub tool_in_last_body_m: Vector3<f64>,
    /// The name of the frame the tool point was given in, and the offset given in it (m), as
    /// the user asked (kept for [`SerialChain::tool`]).
    pub tool_frame: String,
    /// See `tool_frame`.
    pub tool_offset_m: Vector3<f64>,
    /// Gravitational acceleration in the world frame (m/s²).
    pub gravity_m_s2: Vector3<f64>,
}

/// An `N`-joint serial chain with a tool point: joint dynamics of eq. (1) and the kinematics of
/// a 3-D point task. Built by [`SerialChain::from_parts`] (from URDF by `hri-urdf`); immutable.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialChain<const N: usize> {
    pub(crate) name: String,
    pub(crate) links: [Link; N],
    pub(crate) joints: [ChainJoint; N],
    pub(crate) frames: Vec<LinkFrame>,
    /// Tool point in the last body's frame (m).
    pub(crate) tool: Vector3<f64>,
    /// The frame the tool point is given in, and the offset the user asked for.
    pub(crate) tool_frame: String,
    pub(crate) tool_offset: Vector3<f64>,
    /// Gravitational acceleration in the world frame (m/s²).
    pub(crate) gravity: Vector3<f64>,
    pub(crate) singularity_tol: f64,
    /// Which chain a [`ChainData`]'s placements were computed for.
    pub(crate) identity: Identity,
}

/// A chain's identity for the placements a [`ChainData`] keeps: a number drawn once per chain
/// built (a clone has its parameters and so its number). Not part of a chain's value: two
/// chains built alike compare equal whatever their numbers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Identity(u64);

impl Identity {
    fn next() -> Self {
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
    placed: Option<(u64, [u64; N], bool)>,
    local: [Placement; N],
    world: [Placement; N],
    v: [Motion; N],
    a: [Motion; N],
    c: [Motion; N],
    f: [Force; N],
    composite: [Inertia; N],
    articulated: [Matrix6<f64>; N],
    u_vec: [Vector6<f64>; N],
    d: [f64; N],
    u: [f64; N],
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
            articulated: [Matrix6::zeros(); N],
            u_vec: [Vector6::zeros(); N],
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
    chain: &'a SerialChain<N>,
    world: &'a [Placement; N],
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

fn bad(field: String, problem: hri_config::Problem) -> hri_config::ValueError {
    hri_config::ValueError::new(field, problem)
}

fn finite3(field: String, v: &Vector3<f64>) -> Result<(), hri_config::ValueError> {
    for (i, x) in v.iter().enumerate() {
        hri_config::finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(())
}

impl<const N: usize> SerialChain<N> {
    /// A chain from its parts, checked: at least one body; every placement, axis, inertia and
    /// the gravity finite; every axis non-zero (normalised here); every body with a positive
    /// mass. A description's loader names its own elements in its errors before it gets here;
    /// these errors name the part (`bodies[2].inertia.mass`).
    pub fn from_parts(parts: ChainParts<N>) -> Result<Self, hri_config::ValueError> {
        use hri_config::Problem;
        if N == 0 {
            return Err(bad("bodies".into(), Problem::Empty));
        }
        finite3("gravity_m_s2".into(), &parts.gravity_m_s2)?;
        finite3("tool_in_last_body_m".into(), &parts.tool_in_last_body_m)?;
        let mut bodies = parts.bodies;
        for (i, b) in bodies.iter_mut().enumerate() {
            let at = |f: &str| format!("bodies[{i}].{f}");
            finite3(
                at("parent_placement.translation"),
                &b.parent_placement.translation,
            )?;
            for (k, x) in b.parent_placement.rotation.iter().enumerate() {
                hri_config::finite(&format!("{}[{k}]", at("parent_placement.rotation")), *x)?;
            }
            // Normalised at any scale: an axis written [0, 0, 1e200] is the z axis.
            let axis = hri_config::direction(&at("joint.axis"), b.joint.axis.into())?;
            b.joint.axis = Vector3::from(axis);
            hri_config::positive(&at("inertia.mass"), b.inertia.mass)?;
            finite3(at("inertia.first_moment"), &b.inertia.first_moment)?;
            for (k, x) in b.inertia.rotational.iter().enumerate() {
                hri_config::finite(&format!("{}[{k}]", at("inertia.rotational")), *x)?;
            }
        }
        let links = bodies.each_ref().map(|b| Link {
            kind: b.joint.kind,
            axis: b.joint.axis,
            parent_placement: b.parent_placement,
            inertia: b.inertia,
        });
        Ok(SerialChain {
            name: parts.name,
            links,
            joints: bodies.map(|b| b.joint),
            frames: parts.frames,
            tool: parts.tool_in_last_body_m,
            tool_frame: parts.tool_frame,
            tool_offset: parts.tool_offset_m,
            gravity: parts.gravity_m_s2,
            singularity_tol: crate::DEFAULT_SINGULARITY_TOL,
            identity: Identity::next(),
        })
    }

    /// The robot's name in its description.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[ChainJoint; N] {
        &self.joints
    }

    /// Every link frame of the description (links fixed to the base and links folded into a
    /// body included), in the description's order.
    pub fn frames(&self) -> &[LinkFrame] {
        &self.frames
    }

    /// Index of a link frame by name, for [`Kinematics::frame`].
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The link frame that carries the tool point, and the point's offset in it (m).
    pub fn tool(&self) -> (&str, Vector3<f64>) {
        (&self.tool_frame, self.tool_offset)
    }

    /// Gravitational acceleration in the world frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Body `i`'s mass (kg), with everything rigidly attached to it.
    ///
    /// # Panics
    /// If `i >= N`.
    #[track_caller]
    pub fn body_mass(&self, i: usize) -> f64 {
        self.links[i].inertia.mass
    }

    /// The total moving mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertia.mass).sum()
    }

    /// The motion subspace of joint `i` in its body's frame.
    #[inline]
    fn subspace(&self, i: usize) -> Motion {
        let l = &self.links[i];
        match l.kind {
            JointKind::Revolute => Motion {
                angular: l.axis,
                linear: Vector3::zeros(),
            },
            JointKind::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: l.axis,
            },
        }
    }

    /// `Sᵢᵀ f`: the joint-space component of a body force.
    #[inline]
    fn project(&self, i: usize, f: &Force) -> f64 {
        let l = &self.links[i];
        match l.kind {
            JointKind::Revolute => l.axis.dot(&f.angular),
            JointKind::Prismatic => l.axis.dot(&f.linear),
        }
    }

    /// Joint `i`'s placement in its parent body at position `qi`.
    #[inline]
    fn local_placement(&self, i: usize, qi: f64) -> Placement {
        let l = &self.links[i];
        let p = &l.parent_placement;
        match l.kind {
            JointKind::Revolute => Placement {
                rotation: p.rotation * axis_angle(&l.axis, qi),
                translation: p.translation,
            },
            JointKind::Prismatic => Placement {
                rotation: p.rotation,
                translation: p.translation + p.rotation * (l.axis * qi),
            },
        }
    }

    /// The joints' placements at `q` in `data` (kept there for the next algorithm at `q`).
    #[inline]
    fn fill_local(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) {
        let bits: [u64; N] = std::array::from_fn(|i| q[i].to_bits());
        if data
            .placed
            .is_some_and(|(id, b, _)| id == self.identity.0 && b == bits)
        {
            return;
        }
        for i in 0..N {
            data.local[i] = self.local_placement(i, q[i]);
        }
        data.placed = Some((self.identity.0, bits, false));
    }

    /// The bodies' world placements from the joints' (after [`Self::fill_local`]).
    #[inline]
    fn fill_world(&self, data: &mut ChainData<N>) {
        if let Some((_, _, world @ false)) = &mut data.placed {
            *world = true;
        } else {
            return;
        }
        data.world[0] = data.local[0];
        for i in 1..N {
            data.world[i] = data.world[i - 1].compose(&data.local[i]);
        }
    }

    /// The base's spatial acceleration that stands for gravity (`−g`, linear).
    #[inline]
    fn base_acceleration(&self) -> Motion {
        Motion {
            angular: Vector3::zeros(),
            linear: -self.gravity,
        }
    }

    /// Forward kinematics: the world placement of every body at `q`, returned as a view of the
    /// scratch that holds them ([`Kinematics::body`], [`Kinematics::frame`] for any link).
    pub fn forward_kinematics<'d>(
        &'d self,
        data: &'d mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> Kinematics<'d, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        Kinematics {
            chain: self,
            world: &data.world,
        }
    }

    /// Inverse dynamics by the recursive Newton-Euler algorithm: the joint efforts
    /// `τ = M̄(q) q̈ + C̄(q, q̇) q̇ + Ḡ(q)` of eq. (1) in joint space (Featherstone, *Rigid Body
    /// Dynamics Algorithms*, Table 5.1; gravity as a base acceleration `−g`).
    pub fn rnea(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.fill_local(data, q);
        let a0 = self.base_acceleration();
        for i in 0..N {
            let x = &data.local[i];
            let s = self.subspace(i);
            let (vp, ap) = if i == 0 {
                (Motion::ZERO, a0)
            } else {
                (data.v[i - 1], data.a[i - 1])
            };
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            let v = x.inv_act_motion(&vp).add_scaled(&s, qd[i]);
            let a = x
                .inv_act_motion(&ap)
                .add_scaled(&s, qdd[i])
                .add_scaled(&v.cross_motion(&vj), 1.0);
            let inertia = &self.links[i].inertia;
            data.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
            data.v[i] = v;
            data.a[i] = a;
        }
        let mut tau = SVector::<f64, N>::zeros();
        for i in (0..N).rev() {
            tau[i] = self.project(i, &data.f[i]);
            if i > 0 {
                let fp = data.local[i].act_force(&data.f[i]);
                data.f[i - 1] += fp;
            }
        }
        tau
    }

    /// The nonlinear effects `C̄(q, q̇) q̇ + Ḡ(q)`: RNEA at `q̈ = 0`.
    pub fn nonlinear_effects(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(data, q, qd, &SVector::zeros())
    }

    /// The gravity torques `Ḡ(q) = ∂U/∂q`: RNEA at `q̇ = q̈ = 0`.
    pub fn gravity_torque(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.rnea(data, q, &SVector::zeros(), &SVector::zeros())
    }

    /// The joint-space inertia `M̄(q)` by the composite rigid body algorithm (Featherstone,
    /// Table 6.2), symmetric by construction.
    pub fn crba(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.fill_local(data, q);
        for i in 0..N {
            data.composite[i] = self.links[i].inertia;
        }
        for i in (1..N).rev() {
            let child = data.composite[i].act(&data.local[i]);
            data.composite[i - 1] += child;
        }
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let mut f = data.composite[i].mul_motion(&self.subspace(i));
            m[(i, i)] = self.project(i, &f);
            let mut j = i;
            while j > 0 {
                f = data.local[j].act_force(&f);
                j -= 1;
                let mij = self.project(j, &f);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
        m
    }

    /// Forward dynamics by the articulated body algorithm (Featherstone, Table 7.1): the
    /// joint accelerations `q̈ = M̄⁻¹(τ − C̄ q̇ − Ḡ)` for joint efforts `τ`, in `O(N)`.
    ///
    /// Returns non-finite values when the chain is singular at `q` (a body with no inertia
    /// about its joint); [`crate::Manipulator::forward_dynamics_joint`] turns that into an
    /// error.
    pub fn aba(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.fill_local(data, q);
        // Pass 1: velocities, velocity-product accelerations, rigid-body inertias and biases.
        for i in 0..N {
            let s = self.subspace(i);
            let vp = if i == 0 { Motion::ZERO } else { data.v[i - 1] };
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            let v = data.local[i].inv_act_motion(&vp).add_scaled(&s, qd[i]);
            data.c[i] = v.cross_motion(&vj);
            let inertia = &self.links[i].inertia;
            data.articulated[i] = inertia.matrix();
            data.f[i] = v.cross_force(&inertia.mul_motion(&v));
            data.v[i] = v;
        }
        // Pass 2: articulated inertias and biases, tip to base.
        for i in (0..N).rev() {
            let s = self.subspace(i).to_vector();
            let ia = data.articulated[i];
            let u_vec = ia * s;
            let d = s.dot(&u_vec);
            let u = tau[i] - self.project(i, &data.f[i]);
            data.u_vec[i] = u_vec;
            data.d[i] = d;
            data.u[i] = u;
            if i > 0 {
                let inv_d = 1.0 / d;
                let ia_a = ia - u_vec * u_vec.transpose() * inv_d;
                let pa = data.f[i].to_vector() + ia_a * data.c[i].to_vector() + u_vec * (u * inv_d);
                let x = &data.local[i];
                let parent = transform_articulated(&ia_a, x);
                data.articulated[i - 1] += parent;
                let pf = x.act_force(&Force::from_vector(&pa));
                data.f[i - 1] += pf;
            }
        }
        // Pass 3: accelerations, base to tip.
        let a0 = self.base_acceleration();
        let mut qdd = SVector::<f64, N>::zeros();
        for i in 0..N {
            let ap = if i == 0 { a0 } else { data.a[i - 1] };
            let a_prime = data.local[i].inv_act_motion(&ap).to_vector() + data.c[i].to_vector();
            let qi = (data.u[i] - data.u_vec[i].dot(&a_prime)) / data.d[i];
            qdd[i] = qi;
            let s = self.subspace(i).to_vector();
            data.a[i] = Motion::from_vector(&(a_prime + s * qi));
        }
        qdd
    }

    /// The Coriolis matrix `C̄(q, q̇)` in the form that makes `dM̄/dt − 2C̄` skew-symmetric
    /// (Property 1) and `C̄ q̇` the velocity terms of [`Self::nonlinear_effects`]: with the
    /// world-frame body Jacobians `J_k` and inertias `I_k`,
    /// `C̄ = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, `B_k = ½ (v_k×* I_k − I_k v_k× + (I_k v_k)×̄*)`
    /// (Echeandia & Wensing, 2021), summed over the composite bodies so that
    /// `C̄_ij = S_iᵀ (I^C_m Ṡ_j + B^C_m S_j)`, `m = max(i, j)`. `O(N²)`; not for the control loop.
    pub fn coriolis_matrix(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        let mut s_w = [Vector6::<f64>::zeros(); N];
        let mut sd_w = [Vector6::<f64>::zeros(); N];
        let mut ic = [Matrix6::<f64>::zeros(); N];
        let mut bc = [Matrix6::<f64>::zeros(); N];
        let mut v = Motion::ZERO;
        for i in 0..N {
            let s = data.world[i].act_motion(&self.subspace(i));
            v = v.add_scaled(&s, qd[i]);
            s_w[i] = s.to_vector();
            sd_w[i] = v.cross_motion(&s).to_vector();
            let inertia = self.links[i].inertia.act(&data.world[i]);
            let im = inertia.matrix();
            let h = inertia.mul_motion(&v);
            let crm = cross_motion_matrix(&v);
            // v×* = −(v×)ᵀ; (f ×̄*) m := m ×* f.
            let crf = -crm.transpose();
            let bar = force_cross_bar(&h);
            ic[i] = im;
            bc[i] = (crf * im - im * crm + bar) * 0.5;
        }
        for i in (1..N).rev() {
            let (ici, bci) = (ic[i], bc[i]);
            ic[i - 1] += ici;
            bc[i - 1] += bci;
        }
        let mut c = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for j in 0..N {
                let m = i.max(j);
                c[(i, j)] = s_w[i].dot(&(ic[m] * sd_w[j] + bc[m] * s_w[j]));
            }
        }
        c
    }

    /// The world position of the tool point (m).
    pub fn tool_position(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> Vector3<f64> {
        self.forward_kinematics(data, q).tool_position()
    }

    /// The tool point's Jacobian `J(q) = ∂x/∂q` (3 × N, world frame): column `i` is
    /// `zᵢ × (x − oᵢ)` for a revolute joint and `zᵢ` for a prismatic one.
    pub fn tool_jacobian(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> SMatrix<f64, 3, N> {
        self.fill_local(data, q);
        self.fill_world(data);
        let p = data.world[N - 1].transform_point(&self.tool);
        let mut j = SMatrix::<f64, 3, N>::zeros();
        for i in 0..N {
            let w = &data.world[i];
            let z = w.rotation * self.links[i].axis;
            let col = match self.links[i].kind {
                JointKind::Revolute => z.cross(&(p - w.translation)),
                JointKind::Prismatic => z,
            };
            j.set_column(i, &col);
        }
        j
    }

    /// Tool position and Jacobian together, sharing the kinematics.
    pub fn tool_kinematics(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        let j = self.tool_jacobian(data, q);
        (data.world[N - 1].transform_point(&self.tool), j)
    }

    /// The time derivative `J̇(q, q̇)` of [`Self::tool_jacobian`]: with `ωᵢ` the angular
    /// velocity of body `i`, `żᵢ = ωᵢ × zᵢ` and the column of a revolute joint
    /// `żᵢ × (x − oᵢ) + zᵢ × (ẋ − ȯᵢ)`.
    pub fn tool_jacobian_dot(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, 3, N> {
        let j = self.tool_jacobian(data, q);
        let p = data.world[N - 1].transform_point(&self.tool);
        let pd = j * qd;
        // World angular velocity and the velocity of each joint's origin.
        let mut omega = Vector3::zeros();
        let mut jd = SMatrix::<f64, 3, N>::zeros();
        let mut prev_origin = Vector3::zeros();
        let mut prev_origin_dot = Vector3::zeros();
        for i in 0..N {
            let w = &data.world[i];
            let z = w.rotation * self.links[i].axis;
            let o = w.translation;
            // o rides on the parent body (and slides along z for a prismatic joint).
            let mut o_dot = prev_origin_dot + omega.cross(&(o - prev_origin));
            if self.links[i].kind == JointKind::Prismatic {
                o_dot += z * qd[i];
            } else {
                omega += z * qd[i];
            }
            let z_dot = omega.cross(&z);
            let col = match self.links[i].kind {
                JointKind::Revolute => z_dot.cross(&(p - o)) + z.cross(&(pd - o_dot)),
                JointKind::Prismatic => z_dot,
            };
            jd.set_column(i, &col);
            prev_origin = o;
            prev_origin_dot = o_dot;
        }
        jd
    }

    /// `J̇(q, q̇) q̇`: the tool point's acceleration at `q̈ = 0` without gravity, by one
    /// forward pass of body velocities and accelerations.
    pub fn tool_acceleration_bias(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.fill_local(data, q);
        let mut v = Motion::ZERO;
        let mut a = Motion::ZERO;
        let mut r = Matrix3::identity();
        for i in 0..N {
            let x = &data.local[i];
            let s = self.subspace(i);
            let vj = Motion {
                angular: s.angular * qd[i],
                linear: s.linear * qd[i],
            };
            v = x.inv_act_motion(&v).add_scaled(&s, qd[i]);
            a = x.inv_act_motion(&a).add_scaled(&v.cross_motion(&vj), 1.0);
            r *= x.rotation;
        }
        let t = &self.tool;
        let v_p = v.linear + v.angular.cross(t);
        let a_p = a.linear + a.angular.cross(t) + v.angular.cross(&v_p);
        r * a_p
    }

    /// Kinetic energy `T = ½ Σ vᵢᵀ Iᵢ vᵢ = ½ q̇ᵀ M̄ q̇` (J).
    pub fn kinetic_energy(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> f64 {
        self.fill_local(data, q);
        let mut v = Motion::ZERO;
        let mut t = 0.0;
        for i in 0..N {
            v = data.local[i]
                .inv_act_motion(&v)
                .add_scaled(&self.subspace(i), qd[i]);
            t += self.links[i].inertia.mul_motion(&v).dot(&v);
        }
        0.5 * t
    }

    /// Potential energy `U = −Σ mᵢ gᵀ cᵢ` (J), zero with every centre of mass at the world
    /// origin's height.
    pub fn potential_energy(&self, data: &mut ChainData<N>, q: &SVector<f64, N>) -> f64 {
        self.fill_local(data, q);
        self.fill_world(data);
        let mut u = 0.0;
        for i in 0..N {
            let w = &data.world[i];
            let inertia = &self.links[i].inertia;
            let h_world = w.rotation * inertia.first_moment + w.translation * inertia.mass;
            u -= self.gravity.dot(&h_world);
        }
        u
    }
}

/// A joint outside its position limits (a real-time fault: `Copy`; the joint by its index in
/// [`SerialChain::joints`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("joint {joint} at {value} outside its limits [{lower}, {upper}]")]
pub struct LimitCrossed {
    /// Index of the joint in [`SerialChain::joints`].
    pub joint: usize,
    /// Its position (rad or m).
    pub value: f64,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

fn default_ik_damping() -> f64 {
    0.05
}
fn default_ik_tolerance() -> f64 {
    1e-10
}
fn default_ik_iterations() -> usize {
    500
}
fn default_ik_step() -> f64 {
    0.2
}

/// Options of the damped-least-squares inverse kinematics ([`SerialChain::inverse_kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkOptions {
    /// The damping `λ` of `Δq = Jᵀ(J Jᵀ + λ² I)⁻¹ e` (m), `> 0`: larger is steadier near
    /// singularities, slower near the solution. 0.05 m by default.
    #[serde(default = "default_ik_damping")]
    pub damping_m: f64,
    /// Position error at which the solution is accepted (m), `> 0`; 1e-10 m by default.
    #[serde(default = "default_ik_tolerance")]
    pub tolerance_m: f64,
    /// Iterations before the target is declared unreachable, at least 1; 500 by default.
    #[serde(default = "default_ik_iterations")]
    pub max_iterations: usize,
    /// Largest joint step per iteration (rad or m, the largest component), `> 0`; 0.2 by
    /// default.
    #[serde(default = "default_ik_step")]
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            damping_m: default_ik_damping(),
            tolerance_m: default_ik_tolerance(),
            max_iterations: default_ik_iterations(),
            max_step: default_ik_step(),
        }
    }
}

/// Why [`SerialChain::inverse_kinematics`] found no posture.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// An option out of range.
    #[error(transparent)]
    Options(#[from] hri_config::ValueError),
    /// A non-finite target or start posture.
    #[error("{what} has a non-finite component {index} = {value}")]
    NonFinite {
        /// `"target"` or `"start posture"`.
        what: &'static str,
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// No posture reaches the target from the start (it is out of reach, or the iteration
    /// stalled at a singularity).
    #[error(
        "target {target:?} m not reached from the start posture: {residual_m:e} m left after {iterations} iterations"
    )]
    Unreachable {
        /// The target (m).
        target: [f64; 3],
        /// The distance left (m).
        residual_m: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The posture found puts a joint outside its limits.
    #[error(
        "the posture reaching {target:?} m puts joint `{joint}` at {value}, outside [{lower}, {upper}]"
    )]
    OutsideLimits {
        /// The target (m).
        target: [f64; 3],
        /// The joint's name.
        joint: String,
        /// Its position (rad or m).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}

impl<const N: usize> SerialChain<N> {
    /// `Ok` when every joint is within its position limits, else the first that is not.
    pub fn check_limits(&self, q: &SVector<f64, N>) -> Result<(), LimitCrossed> {
        for (i, j) in self.joints.iter().enumerate() {
            let value = q[i];
            if !(value >= j.limits.lower && value <= j.limits.upper) {
                return Err(LimitCrossed {
                    joint: i,
                    value,
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// A posture that puts the tool point at `target` (world frame, m), by damped least squares
    /// from `start`: `Δq = Jᵀ(J Jᵀ + λ² I)⁻¹ (x* − x(q))`, each step scaled to at most
    /// [`IkOptions::max_step`]. On a redundant arm the result is the one the iteration reaches
    /// from `start` (start from the posture you want to stay near). The posture found must lie
    /// within the joint limits; otherwise [`IkError::OutsideLimits`] names the joint.
    pub fn inverse_kinematics(
        &self,
        data: &mut ChainData<N>,
        target: &Vector3<f64>,
        start: &SVector<f64, N>,
        options: &IkOptions,
    ) -> Result<SVector<f64, N>, IkError> {
        hri_config::positive("damping_m", options.damping_m)?;
        hri_config::positive("tolerance_m", options.tolerance_m)?;
        hri_config::positive("max_step", options.max_step)?;
        hri_config::at_least("max_iterations", options.max_iterations as u64, 1)?;
        for (what, values) in [
            ("target", target.as_slice()),
            ("start posture", start.as_slice()),
        ] {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(IkError::NonFinite { what, index, value });
            }
        }
        let lambda2 = options.damping_m * options.damping_m;
        let mut q = *start;
        let mut residual = f64::INFINITY;
        let mut iterations = 0;
        while iterations < options.max_iterations {
            let (x, j) = self.tool_kinematics(data, &q);
            let e = target - x;
            residual = e.norm();
            if residual <= options.tolerance_m {
                break;
            }
            let a = j * j.transpose() + Matrix3::identity() * lambda2;
            let Some(ch) = a.cholesky() else { break };
            let mut dq = j.transpose() * ch.solve(&e);
            let largest = dq.abs().max();
            if largest > options.max_step {
                dq *= options.max_step / largest;
            }
            q += dq;
            iterations += 1;
        }
        if !(residual <= options.tolerance_m) {
            return Err(IkError::Unreachable {
                target: [target.x, target.y, target.z],
                residual_m: residual,
                iterations,
            });
        }
        if let Err(c) = self.check_limits(&q) {
            return Err(IkError::OutsideLimits {
                target: [target.x, target.y, target.z],
                joint: self.joints[c.joint].name.clone(),
                value: c.value,
                lower: c.lower,
                upper: c.upper,
            });
        }
        Ok(q)
    }
}

/// `X* I X⁻¹` for the placement `x` of a child frame: a 6×6 articulated inertia given in the
/// child frame, expressed in the parent frame, by 3×3 blocks (`I = [[A, B], [Bᵀ, C]]`).
#[inline]
fn transform_articulated(ia: &Matrix6<f64>, x: &Placement) -> Matrix6<f64> {
    let r = &x.rotation;
    let rt = r.transpose();
    let a = r * ia.fixed_view::<3, 3>(0, 0) * rt;
    let b = r * ia.fixed_view::<3, 3>(0, 3) * rt;
    let c = r * ia.fixed_view::<3, 3>(3, 3) * rt;
    let t = skew(&x.translation);
    // [[1, T], [0, 1]] [[A, B], [Bᵀ, C]] [[1, 0], [Tᵀ, 1]] with Tᵀ = −T.
    let tc = t * c;
    let b2 = b + tc;
    let a2 = a + t * b.transpose() - b * t - tc * t;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a2);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c);
    out
}

/// The matrix of `m ↦ m ×* h` for a fixed force `h = (n, f)`: `[[−[n], −[f]], [−[f], 0]]`.
fn force_cross_bar(h: &Force) -> Matrix6<f64> {
    let sn = skew(&h.angular);
    let sf = skew(&h.linear);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-sn));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sf));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sf));
    m
}

/// The chain as the plant of eq. (1) with its 3-D tool point as the task (`M = 3`). Each call
/// uses a fresh [`ChainData`] on the stack (no allocation); for repeated calls at one state, the
/// inherent methods with a reused scratch avoid recomputing the kinematics.
impl<const N: usize> crate::Manipulator<N, 3> for SerialChain<N> {
    /// The chain's scratch, which keeps one state's placements for the algorithms after the
    /// first: on it one closed-loop evaluation runs forward kinematics once.
    type Scratch = ChainData<N>;

    fn kinematics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
    ) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        self.tool_kinematics(data, q)
    }

    fn joint_dynamics_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let m = self.crba(data, q);
        (m, self.nonlinear_effects(data, q, qd))
    }

    fn accel_map_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 3, N>,
    ) -> Result<crate::AccelMap<N, 3>, crate::KinematicsError> {
        let m = self.crba(data, q);
        let Some(ch) = m.cholesky() else {
            return Err(crate::KinematicsError::Singular {
                det_abs: crate::determinant_and_inverse(&m).0.abs(),
                tol: 0.0,
            });
        };
        Ok(crate::AccelMap {
            gain: ch.solve(&j.transpose()),
            bias: -ch.solve(&self.nonlinear_effects(data, q, qd)),
        })
    }

    fn jacobian_dot_times_velocity_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.tool_acceleration_bias(data, q, qd)
    }

    fn forward_dynamics_with_added_mass_in(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector3<f64>,
        f_0: &Vector3<f64>,
        m_add: &Matrix3<f64>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        let j = self.tool_jacobian(data, q);
        let jt = j.transpose();
        let jd_qd = self.tool_acceleration_bias(data, q, qd);
        let m = self.crba(data, q) + jt * m_add * j;
        let rhs = jt * (tau_cartesian + f_0 - m_add * jd_qd) - self.nonlinear_effects(data, q, qd);
        crate::solve_spd(m, rhs)
    }

    fn joint_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.crba(&mut ChainData::new(), q)
    }

    fn joint_coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.coriolis_matrix(&mut ChainData::new(), q, qd)
    }

    fn joint_gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.gravity_torque(&mut ChainData::new(), q)
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        SerialChain::potential_energy(self, &mut ChainData::new(), q)
    }

    fn forward_kinematics(&self, q: &SVector<f64, N>) -> Vector3<f64> {
        self.tool_position(&mut ChainData::new(), q)
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 3, N> {
        self.tool_jacobian(&mut ChainData::new(), q)
    }

    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, 3, N> {
        self.tool_jacobian_dot(&mut ChainData::new(), q, qd)
    }

    fn joint_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.nonlinear_effects(&mut ChainData::new(), q, qd)
    }

    fn joint_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.joint_dynamics_in(&mut ChainData::new(), q, qd)
    }

    fn jacobian_dot_times_velocity(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64> {
        self.tool_acceleration_bias(&mut ChainData::new(), q, qd)
    }

    fn kinematics(&self, q: &SVector<f64, N>) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        self.tool_kinematics(&mut ChainData::new(), q)
    }

    fn singularity_tol(&self) -> f64 {
        self.singularity_tol
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        SerialChain::kinetic_energy(self, &mut ChainData::new(), q, qd)
    }

    fn accel_map_given_jacobian(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        j: &SMatrix<f64, 3, N>,
    ) -> Result<crate::AccelMap<N, 3>, crate::KinematicsError> {
        self.accel_map_in(&mut ChainData::new(), q, qd, j)
    }

    fn forward_dynamics_joint(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_joint: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        for (index, &value) in q.iter().chain(qd.iter()).enumerate() {
            if !value.is_finite() {
                return Err(crate::KinematicsError::NonFinite { index, value });
            }
        }
        let data = &mut ChainData::new();
        let qdd = self.aba(data, q, qd, tau_joint);
        if qdd.iter().any(|v| !v.is_finite()) {
            // Finite state, non-finite accelerations: M̄ is singular here (or τ is not finite).
            let m = self.crba(data, q);
            return Err(crate::KinematicsError::Singular {
                det_abs: crate::determinant_and_inverse(&m).0.abs(),
                tol: 0.0,
            });
        }
        Ok(qdd)
    }

    fn forward_dynamics_with_added_mass(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_cartesian: &Vector3<f64>,
        f_0: &Vector3<f64>,
        m_add: &Matrix3<f64>,
    ) -> Result<SVector<f64, N>, crate::KinematicsError> {
        self.forward_dynamics_with_added_mass_in(
            &mut ChainData::new(),
            q,
            qd,
            tau_cartesian,
            f_0,
            m_add,
        )
    }
}
