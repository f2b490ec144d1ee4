//! The generalised-momentum observer of the external joint torques (De Luca & Mattone 2005;
//! Haddadin, De Luca & Albu-Schäffer 2017), for any [`SerialChain`], and the wrench at the tool
//! it stands for.

use hri_config::ValueError;
use hri_manipulator::{ChainData, SerialChain};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The observer's parameters (beyond the paper).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverConfig {
    /// The observer's gain `K_O` (1/s, the same on every joint), `> 0`: `r` follows the
    /// external torque as a first-order lag of time constant `1/K_O`.
    pub gain_per_s: f64,
    /// The damping `λ` of the wrench's pseudo-inverse `(J Jᵀ + λ² I)⁻¹ J` (m), `≥ 0`.
    pub pinv_damping_m: f64,
    /// The least singular value of the task's Jacobian (m/rad for the tool point's rows, its
    /// linear rows over the same unit for the whole frame's) below which no wrench is given
    /// (zero, flagged), `≥ 0`.
    pub singular_below: f64,
}

/// The observer's state between samples (serde).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct ObserverState<const N: usize> {
    /// `r`, the external joint torques' estimate (N·m or N).
    #[serde(with = "vector")]
    pub r: SVector<f64, N>,
    /// The last sample's `t`, `p = M q̇` and `β = τ + C̄ᵀq̇ − G`; `None` before the first.
    #[serde(with = "last")]
    last: Option<(f64, SVector<f64, N>, SVector<f64, N>)>,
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

/// The observer: immutable, stepped with its state and the chain's scratch.
#[derive(Debug, Clone)]
pub struct MomentumObserver<const N: usize> {
    chain: SerialChain<N>,
    config: ObserverConfig,
}

impl<const N: usize> MomentumObserver<N> {
    /// The observer of `chain` (the model whose dynamics the robot follows, gravity
    /// included as the robot's torques `τ` see it), every field of `config` checked.
    pub fn new(chain: SerialChain<N>, config: &ObserverConfig) -> Result<Self, ValueError> {
        hri_config::positive("gain_per_s", config.gain_per_s)?;
        hri_config::non_negative("pinv_damping_m", config.pinv_damping_m)?;
        hri_config::non_negative("singular_below", config.singular_below)?;
        Ok(Self {
            chain,
            config: *config,
        })
    }

    /// Its parameters.
    pub fn config(&self) -> &ObserverConfig {
        &self.config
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
        if let Some((last, _, _)) = state.last
            && !(t > last)
        {
            return Err(ObserverFault::NotLater { t, last });
        }
        let ch = &self.chain;
        let p = ch.crba(data, q) * q_dot;
        let beta = tau + ch.coriolis_matrix(data, q, q_dot).transpose() * q_dot
            - ch.gravity_torque(data, q);
        if let Some((last, p_prev, beta_prev)) = state.last {
            let dt = t - last;
            let dm = (p - p_prev) - (beta + beta_prev) * (0.5 * dt);
            let keep = (-self.config.gain_per_s * dt).exp();
            state.r = state.r * keep + dm * ((1.0 - keep) / dt);
        }
        state.last = Some((t, p, beta));
        Ok(state.r)
    }

    /// The force at the tool point the torques `r` stand for, `(J Jᵀ + λ² I)⁻¹ J r` with the
    /// tool point's 3 × N Jacobian at `q`; zero, flagged, near a singularity.
    pub fn tool_force(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<3> {
        let j = self.chain.tool_jacobian(data, q);
        let least = (j * j.transpose()).symmetric_eigenvalues().min();
        self.through(&j, least, r)
    }

    /// The wrench on the tool frame (force, then torque about the tool point, base frame) the
    /// torques `r` stand for, through the whole frame's 6 × N Jacobian (six joints at least).
    pub fn tool_wrench(
        &self,
        data: &mut ChainData<N>,
        q: &SVector<f64, N>,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<6> {
        let j = self.chain.tool_jacobian6(data, q);
        let least = (j * j.transpose()).symmetric_eigenvalues().min();
        self.through(&j, least, r)
    }

    /// `(J Jᵀ + λ² I)⁻¹ J r`, unless `J Jᵀ`'s least eigenvalue `least` puts the least singular
    /// value below the bound.
    fn through<const M: usize>(
        &self,
        j: &SMatrix<f64, M, N>,
        least: f64,
        r: &SVector<f64, N>,
    ) -> WrenchEstimate<M> {
        let sigma = least.max(0.0).sqrt();
        let lambda2 = self.config.pinv_damping_m * self.config.pinv_damping_m;
        let a = j * j.transpose() + SMatrix::<f64, M, M>::identity() * lambda2;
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
