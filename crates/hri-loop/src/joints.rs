//! The joints' speed and effort against the limits the robot's description gives them
//! (**beyond the paper**, whose planar arm has none): a watch the plant updates at every
//! accepted step (continuous loop) or sample (sampled loop), allocation-free, that keeps each
//! joint's peak and the first time it went over, and — when told to — stops the run there.
//!
//! What is compared: the joint's speed `|q̇_i|` (rad/s, m/s for a prismatic joint) and the
//! effort its drive delivers `|τ̄_i|` (N·m, N): the command's joint torques, with the gravity
//! torques `Ḡ(q)` when the robot adds them through the same drives, and what the drives hold
//! when their limits are modelled. A limit that is infinite or zero (what a description without
//! `<limit>`, or with `effort="0"`, gives: a joint that may not move or push at all is not what
//! such a file means) is not watched.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// What a run does when a joint's speed or effort goes over its description's limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OverLimit {
    /// Run on, and report every joint's peak and the first time it went over (the run's
    /// `joint_limits`, the summary, the console). The default.
    #[default]
    Report,
    /// Stop the run at the first excursion, a fault naming the joint, the value and the limit
    /// (what a robot's own safety layer does).
    Stop,
}

/// Which limit a [`JointRateFault`] names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The joint's speed `|q̇_i|` against the description's `velocity`.
    Speed,
    /// The drive's effort `|τ̄_i|` against the description's `effort`.
    Effort,
}

impl Quantity {
    /// The quantity in words and the description's attribute that limits it
    /// (`("speed", "velocity")`, `("effort", "effort")`).
    pub fn words(self) -> (&'static str, &'static str) {
        match self {
            Quantity::Speed => ("speed", "velocity"),
            Quantity::Effort => ("effort", "effort"),
        }
    }
}

/// A joint's speed or effort over its description's limit, with [`OverLimit::Stop`] (a
/// real-time fault, `Copy`; the joint by its index, named by the plant's message).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "t = {t} s: joint {joint}'s {} |{value}| is over the description's {} limit {limit}",
    quantity.words().0,
    quantity.words().1
)]
pub struct JointRateFault {
    /// Time (s).
    pub t: f64,
    /// Index of the joint.
    pub joint: usize,
    /// Which limit.
    pub quantity: Quantity,
    /// The joint's speed (rad/s or m/s) or effort (N·m or N), signed.
    pub value: f64,
    /// The limit.
    pub limit: f64,
}

/// One quantity's running peak on one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Peak {
    value: f64,
    t: f64,
    /// The first time it went over the limit; NaN while it has not.
    over_from: f64,
}

const NONE: Peak = Peak {
    value: 0.0,
    t: f64::NAN,
    over_from: f64::NAN,
};

/// The watch of an `N`-joint arm's speed and effort against their limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointWatch<const N: usize> {
    /// `[speed, effort]` limits per joint; `+∞` where not watched.
    limits: [[f64; N]; 2],
    action: OverLimit,
    peaks: [[Peak; N]; 2],
}

impl<const N: usize> JointWatch<N> {
    /// The watch of joints whose description gives `speed` and `effort` limits (`+∞` or `0`:
    /// not watched); `None` when no joint has a limit to watch.
    pub fn new(speed: [f64; N], effort: [f64; N], action: OverLimit) -> Option<Self> {
        let watched = |l: f64| if l > 0.0 { l } else { f64::INFINITY };
        let limits = [speed.map(watched), effort.map(watched)];
        limits
            .iter()
            .flatten()
            .any(|l| l.is_finite())
            .then_some(Self {
                limits,
                action,
                peaks: [[NONE; N]; 2],
            })
    }

    /// Take the joints' speeds `qd` and drive efforts `effort` at time `t` (`None`: the effort
    /// could not be computed there). Allocation-free. With [`OverLimit::Stop`], the first
    /// excursion is the fault.
    pub fn update(
        &mut self,
        t: f64,
        qd: &SVector<f64, N>,
        effort: Option<&SVector<f64, N>>,
    ) -> Result<(), JointRateFault> {
        self.take(Quantity::Speed, t, qd)?;
        match effort {
            Some(e) => self.take(Quantity::Effort, t, e),
            None => Ok(()),
        }
    }

    fn take(&mut self, q: Quantity, t: f64, v: &SVector<f64, N>) -> Result<(), JointRateFault> {
        let k = q as usize;
        for i in 0..N {
            let (a, limit, p) = (v[i].abs(), self.limits[k][i], &mut self.peaks[k][i]);
            if a > p.value {
                (p.value, p.t) = (a, t);
            }
            if a > limit && p.over_from.is_nan() {
                p.over_from = t;
                if self.action == OverLimit::Stop {
                    return Err(JointRateFault {
                        t,
                        joint: i,
                        quantity: q,
                        value: v[i],
                        limit,
                    });
                }
            }
        }
        Ok(())
    }

    /// Length of [`JointWatch::save`].
    pub const SAVED_LEN: usize = 6 * N;

    /// The peaks, for a checkpoint: `[value, t, over_from]` per joint, speed then effort.
    pub fn save(&self) -> impl Iterator<Item = f64> + '_ {
        self.peaks
            .iter()
            .flatten()
            .flat_map(|p| [p.value, p.t, p.over_from])
    }

    /// Restore what [`JointWatch::save`] gave (`saved` of [`JointWatch::SAVED_LEN`]).
    pub fn restore(&mut self, saved: &[f64]) {
        for (p, s) in self.peaks.iter_mut().flatten().zip(saved.chunks_exact(3)) {
            *p = Peak {
                value: s[0],
                t: s[1],
                over_from: s[2],
            };
        }
    }

    /// Start again (a new run from the start).
    pub fn clear(&mut self) {
        self.peaks = [[NONE; N]; 2];
    }

    /// The report, one entry per joint, named by `names` (`q[i]` where it has none).
    pub fn report(&self, names: &[String]) -> Vec<JointPeaks> {
        let limit = |l: f64| l.is_finite().then_some(l);
        let over = |p: &Peak| (!p.over_from.is_nan()).then_some(p.over_from);
        let at = |p: &Peak| (!p.t.is_nan()).then_some(p.t);
        (0..N)
            .map(|i| {
                let [s, e] = [&self.peaks[0][i], &self.peaks[1][i]];
                JointPeaks {
                    joint: names.get(i).cloned().unwrap_or_else(|| format!("q[{i}]")),
                    speed_limit: limit(self.limits[0][i]),
                    peak_speed: s.value,
                    peak_speed_t_s: at(s),
                    speed_over_from_s: over(s),
                    effort_limit: limit(self.limits[1][i]),
                    peak_effort: e.value,
                    peak_effort_t_s: at(e),
                    effort_over_from_s: over(e),
                }
            })
            .collect()
    }
}

/// One joint's speed and effort over a run against its description's limits (the units of
/// the description: rad/s and N·m, m/s and N for a prismatic joint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointPeaks {
    /// The joint's name in the description.
    pub joint: String,
    /// The description's `velocity` limit; `None` when it gives none (or 0).
    pub speed_limit: Option<f64>,
    /// The largest `|q̇_i|` over the accepted steps or samples.
    pub peak_speed: f64,
    /// When it was reached (s).
    pub peak_speed_t_s: Option<f64>,
    /// The first time the speed went over its limit (s); `None` when it never did.
    pub speed_over_from_s: Option<f64>,
    /// The description's `effort` limit; `None` when it gives none (or 0).
    pub effort_limit: Option<f64>,
    /// The largest `|τ̄_i|` the drive delivered.
    pub peak_effort: f64,
    /// When it was reached (s).
    pub peak_effort_t_s: Option<f64>,
    /// The first time the effort went over its limit (s); `None` when it never did.
    pub effort_over_from_s: Option<f64>,
}

/// Every joint's excursions over its description's limits, in words
/// ([`JointPeaks::excursions`] of each; empty when none): what a run's report says of them.
pub fn limit_excursions(joints: &[JointPeaks]) -> Vec<String> {
    joints.iter().flat_map(JointPeaks::excursions).collect()
}

impl JointPeaks {
    /// Whether the joint went over either limit.
    pub fn exceeded(&self) -> bool {
        self.speed_over_from_s.is_some() || self.effort_over_from_s.is_some()
    }

    /// The excursions in words, one per limit exceeded: the joint, the quantity, its peak, the
    /// limit, the peak in per cent of it and the first time it went over.
    pub fn excursions(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut say = |what: &str, peak: f64, limit: Option<f64>, from: Option<f64>| {
            if let (Some(limit), Some(from)) = (limit, from) {
                out.push(format!(
                    "joint `{}`: {what} peaked at {peak:.4} against the description's limit \
                     {limit} ({:.0} %), over it from t = {from:.4} s",
                    self.joint,
                    100.0 * peak / limit
                ));
            }
        };
        say(
            "speed",
            self.peak_speed,
            self.speed_limit,
            self.speed_over_from_s,
        );
        say(
            "effort",
            self.peak_effort,
            self.effort_limit,
            self.effort_over_from_s,
        );
        out
    }
}
