//! The generalised-momentum observer of the external joint torques (De Luca & Mattone 2005;
//! Haddadin, De Luca & Albu-Schäffer 2017), for any [`SerialChain`], and the wrench at the tool
//! it stands for.

use hri_config::ValueError;
use hri_manipulator::{ChainData, Manipulator, SerialChain};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The observer's parameters (beyond the paper).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverConfig {
    /// The observer's gain `K_O` (1/s, the same on every joint), `> 0`: `r` follows the
    /// external torque as a first-order lag of time constant `1/K_O`.
    pub gain_per_s: f64,
    /// The damping `λ` of the wrench's pseudo-inverse `(J Jᵀ + λ² I)⁻¹ J` (m), `≥ 0`; 0 by
    /// default.
    #[serde(default)]
    pub pinv_damping_m: f64,
    /// The least singular value of the task's Jacobian (m/rad for the tool point's rows, its
    /// linear rows over the same unit for the whole frame's) below which no wrench is given
    /// (zero, flagged), `≥ 0`; 0 by default.
    #[serde(default)]
    pub singular_below: f64,
    /// How the torques `τ` read at the samples are integrated between them; `trapezoid` by
    /// default.
    #[serde(default)]
    pub torque_quadrature: TorqueQuadrature,
}

/// How the observer integrates the torques read at its samples over the interval between two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueQuadrature {
    /// `τ` varies continuously between samples (a torque sensor's reading of a smooth torque):
    /// the trapezoid of its two readings.
    #[default]
    Trapezoid,
    /// Each reading is the torque held since the sample before (a sampled controller's
    /// command, held by the drives): the reading at the interval's end, whole. The model's
    /// terms `C̄ᵀq̇ − Ḡ` still by the trapezoid.
    Held,
}

/// The observer's state between samples (serde).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct ObserverState<const N: usize> {
    /// `r`, the external joint torques' estimate (N·m or N).
    #[serde(with = "vector")]
    pub r: SVector<f64, N>,
    /// The last sample's `t`, `p = M q̇` and what the rule carries to the next sample (`β = τ +
    /// C̄ᵀq̇ − G` by the trapezoid, `C̄ᵀq̇ − G` with held torques); `None` before the first.
    #[serde(with = "last")]
    last: Option<(f64, SVector<f64, N>, SVector<f64, N>)>,
}

impl<const N: usize> ObserverState<N> {
    /// How many values [`Self::to_values`] writes: `3N + 2`.
    pub const VALUES: usize = 3 * N + 2;

    /// The state as flat values, for a caller that keeps it outside Rust (a checkpoint, a C or
    /// Python caller): `[r (N), l, t, p (N), carry (N)]`, `l` 1 once a sample was taken (the
    /// rest 0 before).
    pub fn to_values(&self, out: &mut [f64]) {
        out[..N].copy_from_slice(self.r.as_slice());
        out[N] = f64::from(u8::from(self.last.is_some()));
        let (t, p, c) = self
            .last
            .unwrap_or((0.0, SVector::zeros(), SVector::zeros()));
        out[N + 1] = t;
        out[N + 2..2 * N + 2].copy_from_slice(p.as_slice());
        out[2 * N + 2..3 * N + 2].copy_from_slice(c.as_slice());
    }

    /// The state [`Self::to_values`] wrote; `field` names the argument in the error.
    pub fn from_values(field: &str, v: &[f64]) -> Result<Self, ValueError> {
        hri_config::length(field, v.len(), Self::VALUES)?;
        hri_config::each(field, v, hri_config::finite)?;
        let last = match v[N] {
            0.0 => None,
            1.0 => Some((
                v[N + 1],
                SVector::from_column_slice(&v[N + 2..2 * N + 2]),
                SVector::from_column_slice(&v[2 * N + 2..]),
            )),
            other => {
                return Err(ValueError::new(
                    format!("{field}[{N}]"),
                    hri_config::Problem::Beyond {
                        limit: 1.0,
                        value: other,
                    },
                ));
            }
        };
        Ok(Self {
            r: SVector::from_column_slice(&v[..N]),
            last,
        })
    }
}

impl<const N: usize> Default for ObserverState<N> {
    fn default() -> Self {
        Self {
            r: SVector::zeros(),
            last: None,
        }
    }
}

/// A sample the observer cannot use (real-time: `Copy`).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ObserverFault {
    /// A signal is not finite.
    #[error("t = {t} s: the momentum observer's {signal}[{index}] is not finite ({value})")]
    NonFinite {
        /// The sample's time (s).
        t: f64,
        /// `"t"`, `"q"`, `"q_dot"` or `"tau"`.
        signal: &'static str,
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The sample's time is not after the last one's.
    #[error("t = {t} s is not after the momentum observer's last sample at {last} s")]
    NotLater {
        /// The sample's time (s).
        t: f64,
        /// The last one's (s).
        last: f64,
    },
}

/// The wrench the observed torques stand for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchEstimate<const M: usize> {
    /// `(J Jᵀ + λ² I)⁻¹ J r`: the force (N) and, on the whole frame, the torque (N·m), base
    /// frame; zero when `singular`.
    pub wrench: SVector<f64, M>,
    /// Whether the Jacobian's least singular value was below the bound (no wrench given).
    pub singular: bool,
}

/// The observer's discrete rule and its wrench, for any model of the arm: the chain's own
/// algorithms ([`MomentumObserver`]) or any [`Manipulator`]'s joint-space model (a closed
/// loop's plant). Immutable, its configuration checked once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumRule {
    config: ObserverConfig,
}

impl MomentumRule {
    /// The rule of `config`, every field checked (the error names it).
    pub fn new(config: &ObserverConfig) -> Result<Self, ValueError> {
        hri_config::positive("gain_per_s", config.gain_per_s)?;
        hri_config::non_negative("pinv_damping_m", config.pinv_damping_m)?;
        hri_config::non_negative("singular_below", config.singular_below)?;
        Ok(Self { config: *config })
    }

    /// Its parameters.
    pub fn config(&self) -> &ObserverConfig {
        &self.config
    }

    /// One sample of [`MomentumObserver::step`]'s rule with the model of `arm`: `p = M̄(q) q̇`,
    /// `β = τ + C̄(q, q̇)ᵀq̇ − Ḡ(q)` from its joint-space model (`C̄` in Christoffel form, as
    /// [`Manipulator::joint_coriolis`] gives it). Allocation-free; the state is left as it was
    /// on a fault.
    pub fn step_arm<A: Manipulator<N, M>, const N: usize, const M: usize>(
        &self,
        arm: &A,
        state: &mut ObserverState<N>,
        t: f64,
        (q, q_dot, tau): (&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
    ) -> Result<SVector<f64, N>, ObserverFault> {
        check(t, &[("q", q), ("q_dot", q_dot), ("tau", tau)])?;
        let p = arm.joint_inertia(q) * q_dot;
        let gamma = arm.joint_coriolis(q, q_dot).transpose() * q_dot - arm.joint_gravity(q);
        self.advance(state, t, p, (tau, gamma))
    }

    /// The rule at a sample with its momentum `p`, the torques read `τ` and the model's terms
    /// `γ = C̄ᵀq̇ − Ḡ` (the signals checked). The state carries `β = τ + γ` (trapezoid) or `γ`
    /// (held torques) to the next sample.
    fn advance<const N: usize>(
        &self,
        state: &mut ObserverState<N>,
        t: f64,
        p: SVector<f64, N>,
        (tau, gamma): (&SVector<f64, N>, SVector<f64, N>),
    ) -> Result<SVector<f64, N>, ObserverFault> {
        if let Some((last, _, _)) = state.last
            && !(t > last)
        {
            return Err(ObserverFault::NotLater { t, last });
        }
        let carry = match self.config.torque_quadrature {
            TorqueQuadrature::Trapezoid => tau + gamma,
            TorqueQuadrature::Held => gamma,
        };
        if let Some((last, p_prev, carry_prev)) = state.last {
            let dt = t - last;
            let known = match self.config.torque_quadrature {
                TorqueQuadrature::Trapezoid => (carry + carry_prev) * 0.5,
                TorqueQuadrature::Held => tau + (gamma + carry_prev) * 0.5,
            };
            let dm = (p - p_prev) - known * dt;
            let keep = (-self.config.gain_per_s * dt).exp();
            state.r = state.r * keep + dm * ((1.0 - keep) / dt);
        }
        state.last = Some((t, p, carry));
        Ok(state.r)
    }

    /// The wrench the torques `r` stand for through a task Jacobian `j` (`M × N`):
    /// `(J Jᵀ + λ² I)⁻¹ J r`, zero and flagged when `J`'s least singular value is below the
    /// bound (or `J` has more rows than columns).
    pub fn wrench<const M: usize, const N: usize>(
        &self,
        j: &SMatrix<f64, M, N>,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<M> {
        let jjt = j * j.transpose();
        let least = least_eigenvalue(jjt);
        let sigma = least.max(0.0).sqrt();
        let lambda2 = self.config.pinv_damping_m * self.config.pinv_damping_m;
        let a = jjt + SMatrix::<f64, M, M>::identity() * lambda2;
        match a.cholesky() {
            Some(ch) if sigma >= self.config.singular_below && N >= M => WrenchEstimate {
                wrench: ch.solve(&(j * r)),
                singular: false,
            },
            _ => WrenchEstimate {
                wrench: SVector::zeros(),
                singular: true,
            },
        }
    }
}

/// The observer of a serial chain: immutable, stepped with its state and the chain's scratch.
#[derive(Debug, Clone)]
pub struct MomentumObserver<const N: usize> {
    chain: SerialChain<N>,
    rule: MomentumRule,
}

impl<const N: usize> MomentumObserver<N> {
    /// The observer of `chain` (the model whose dynamics the robot follows, gravity
    /// included as the robot's torques `τ` see it), every field of `config` checked.
    pub fn new(chain: SerialChain<N>, config: &ObserverConfig) -> Result<Self, ValueError> {
        Ok(Self {
            chain,
            rule: MomentumRule::new(config)?,
        })
    }

    /// Its parameters.
    pub fn config(&self) -> &ObserverConfig {
        self.rule.config()
    }

    /// One sample at time `t` (s) with the joints at `q`, `q_dot` and the torques `tau` the
    /// drives applied (everything but the external ones): the new `r`.
    ///
    /// The continuous observer is `r = K_O (p − p₀ − ∫(τ + C̄ᵀq̇ − G + r) dt)`, `p = M q̇`, so
    /// that `ṙ = K_O (τ_ext − r)`. Discretely, between samples `Δt` apart, the momentum the
    /// known torques do not explain, `Δm = Δp − Δt (β_k + β_{k−1})/2` (`β = τ + C̄ᵀq̇ − G`, the
    /// trapezoid rule), is the external torque's impulse, and `r` is advanced exactly for an
    /// external torque constant over the step: `r_k = e^{−K_O Δt} r_{k−1} + (1 − e^{−K_O Δt})
    /// Δm / Δt` (so a constant `τ_ext` gives `r = τ_ext (1 − e^{−K_O t})` at the samples, to
    /// the trapezoid's error). The first sample sets `p₀` (`r = 0`). Allocation-free; the
    /// state is left as it was on a fault.
    pub fn step(
        &self,
        data: &mut ChainData<N>,
        state: &mut ObserverState<N>,
        t: f64,
        (q, q_dot, tau): (&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
    ) -> Result<SVector<f64, N>, ObserverFault> {
        check(t, &[("q", q), ("q_dot", q_dot), ("tau", tau)])?;
        let ch = &self.chain;
        let p = ch.crba(data, q) * q_dot;
        let gamma =
            ch.coriolis_matrix(data, q, q_dot).transpose() * q_dot - ch.gravity_torque(data, q);
        self.rule.advance(state, t, p, (tau, gamma))
    }

    /// The force at the tool point the torques `r` stand for, `(J Jᵀ + λ² I)⁻¹ J r` with the
    /// tool point's 3 × N Jacobian at `q`; zero, flagged, near a singularity.
    pub fn tool_force(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<3> {
        self.rule.wrench(&self.chain.tool_jacobian(data, q), r)
    }

    /// The wrench on the tool frame (force, then torque about the tool point, base frame) the
    /// torques `r` stand for, through the whole frame's 6 × N Jacobian (six joints at least).
    pub fn tool_wrench(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<6> {
        self.rule.wrench(&self.chain.tool_jacobian6(data, q), r)
    }
}

/// The least eigenvalue of a symmetric `M × M` matrix by cyclic Jacobi rotations (nalgebra's
/// symmetric eigensolver needs bounds on `M` that a task of any dimension cannot carry);
/// allocation-free, to rounding after a few sweeps for the task sizes here (`M ≤ 6`).
fn least_eigenvalue<const M: usize>(mut a: SMatrix<f64, M, M>) -> f64 {
    for _ in 0..32 {
        let off: f64 = (0..M)
            .flat_map(|i| (0..M).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)] * a[(i, j)])
            .sum();
        let scale: f64 = (0..M).map(|i| a[(i, i)] * a[(i, i)]).sum();
        if off <= f64::EPSILON * f64::EPSILON * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..M {
            for q in p + 1..M {
                if a[(p, q)] != 0.0 {
                    rotate(&mut a, p, q);
                }
            }
        }
    }
    (0..M).map(|i| a[(i, i)]).fold(f64::INFINITY, f64::min)
}

/// One Jacobi rotation zeroing `a[(p, q)]` (`a ← Gᵀ a G`).
fn rotate<const M: usize>(a: &mut SMatrix<f64, M, M>, p: usize, q: usize) {
    let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * a[(p, q)]);
    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
    let t = if theta == 0.0 { 1.0 } else { t };
    let c = 1.0 / (t * t + 1.0).sqrt();
    let s = t * c;
    for k in 0..M {
        let (akp, akq) = (a[(k, p)], a[(k, q)]);
        a[(k, p)] = c * akp - s * akq;
        a[(k, q)] = s * akp + c * akq;
    }
    for k in 0..M {
        let (apk, aqk) = (a[(p, k)], a[(q, k)]);
        a[(p, k)] = c * apk - s * aqk;
        a[(q, k)] = s * apk + c * aqk;
    }
}

/// Every signal finite, else the first that is not.
fn check<const N: usize>(
    t: f64,
    signals: &[(&'static str, &SVector<f64, N>)],
) -> Result<(), ObserverFault> {
    if !t.is_finite() {
        return Err(ObserverFault::NonFinite {
            t,
            signal: "t",
            index: 0,
            value: t,
        });
    }
    for (signal, v) in signals {
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ObserverFault::NonFinite {
                t,
                signal,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// A vector as a list.
mod vector {
    use nalgebra::SVector;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(super) fn serialize<S: Serializer, const N: usize>(
        v: &SVector<f64, N>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<SVector<f64, N>, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        if v.len() != N {
            return Err(serde::de::Error::invalid_length(
                v.len(),
                &"one value per joint",
            ));
        }
        Ok(SVector::from_column_slice(&v))
    }
}

/// The last sample as `[t, p..., β...]`, or absent.
mod last {
    use nalgebra::SVector;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    type Last<const N: usize> = Option<(f64, SVector<f64, N>, SVector<f64, N>)>;

    pub(super) fn serialize<S: Serializer, const N: usize>(
        v: &Last<N>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        v.map(|(t, p, b)| {
            let mut flat = vec![t];
            flat.extend_from_slice(p.as_slice());
            flat.extend_from_slice(b.as_slice());
            flat
        })
        .serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<Last<N>, D::Error> {
        let Some(v) = Option::<Vec<f64>>::deserialize(d)? else {
            return Ok(None);
        };
        if v.len() != 1 + 2 * N {
            return Err(serde::de::Error::invalid_length(v.len(), &"1 + 2 N values"));
        }
        Ok(Some((
            v[0],
            SVector::from_column_slice(&v[1..=N]),
            SVector::from_column_slice(&v[1 + N..]),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::least_eigenvalue;
    use nalgebra::{Matrix3, Matrix6, SMatrix};

    #[test]
    fn least_eigenvalue_is_nalgebras() {
        let b = SMatrix::<f64, 6, 7>::from_fn(|i, j| ((i * 7 + j) as f64 * 0.37).sin());
        let a: Matrix6<f64> = b * b.transpose();
        let want = a.symmetric_eigenvalues().min();
        assert!(
            (least_eigenvalue(a) - want).abs() < 1e-12 * a.norm(),
            "{want}"
        );
        let d = Matrix3::from_diagonal(&nalgebra::Vector3::new(3.0, 1e-9, 2.0));
        assert!((least_eigenvalue(d) - 1e-9).abs() < 1e-20);
        let planar = nalgebra::Matrix2::new(2.0, 1.0, 1.0, 2.0);
        assert!((least_eigenvalue(planar) - 1.0).abs() < 1e-14);
    }
}
