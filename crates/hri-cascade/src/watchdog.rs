//! A watchdog around the sampled-data controller, for a robot's control loop. **Beyond the
//! paper**, which assumes every sample arrives on time and finite.
//!
//! [`Supervised::step`] checks each sample before the cascade sees it and always returns a
//! finite command:
//!
//! | what arrives | fault | the cascade | command |
//! |---|---|---|---|
//! | a sample on time, finite | — | stepped | its `τ` |
//! | a timestamp not later than the last accepted one (repeated or reordered sample) | [`WatchdogFault::NotLater`] | not stepped | safe |
//! | a gap since the last accepted sample over `max_gap_periods` periods (lost samples, or the first good sample after a run of faulty ones that long) | [`WatchdogFault::Gap`] | not stepped; the sample becomes the new time base | zero force |
//! | a non-finite time or measurement | [`WatchdogFault::NonFinite`] (the signal, axis, value) | not stepped | safe |
//! | a fault of the loops themselves (barrier, Hurwitz, …) | [`WatchdogFault::Controller`] | untouched (the cascade leaves it) | safe |
//! | a non-finite command (cannot happen with validated loops; checked anyway) | [`WatchdogFault::NonFiniteCommand`] | stepped | safe |
//!
//! The safe command is the last finite command, held for the first faulty sample after a good
//! one (at most one period), then **zero task force** from the second on: the robot is left to
//! its own gravity compensation and brakes, which this crate does not know. A good sample ends
//! the fault and steps the cascade again.
//!
//! **The interval.** After a sample's outputs the cascade advances over the interval measured
//! since the last accepted sample ([`Cascade::step_over`]), not its nominal period — the last
//! interval standing for the next, which is not known yet, so that the time integrated is the
//! time that passed, one sample behind: a loop run at 500 Hz on a 1 kHz scenario integrates
//! 2 ms per sample, and a sample after a lost one integrates both periods.
//! The interval is bounded by the gap limit (beyond it the sample is a [`WatchdogFault::Gap`]);
//! the first sample (after [`Supervised::initial_state`] or a restart) advances by the
//! nominal period, and so does an interval within [`NOMINAL_SLACK`] of it (sample times
//! computed as `k·T` in floating point), so that a loop on its nominal clock gives the sampled
//! study's numbers bit for bit.

use crate::{Cascade, CascadeFault, CascadeState, InnerOutput, OuterOutput, OuterSignals, Period};
use hri_config::{Problem, ValueError};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The relative difference from the nominal period within which a measured interval is taken as
/// the period itself (the rounding of `k·T` timestamps is below 1e-12 relative for any run of a
/// year at 1 kHz; a clock's jitter of a nanosecond at 1 kHz is 1e-6).
pub const NOMINAL_SLACK: f64 = 1e-9;

fn default_max_gap() -> f64 {
    3.0
}

/// What a user writes for the watchdog.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WatchdogConfig {
    /// The longest interval between two accepted samples, in periods, before the controller's
    /// state is stale (`> 1`; 3 by default: two samples may be lost).
    #[serde(default = "default_max_gap")]
    pub max_gap_periods: f64,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        Self {
            max_gap_periods: default_max_gap(),
        }
    }
}

/// Why a sample was not stepped (real-time: `Copy`, allocation-free).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WatchdogFault {
    /// The timestamp is not later than the last accepted sample's.
    #[error("t = {t} s is not later than the last accepted sample at {last} s")]
    NotLater {
        /// This sample's time (s).
        t: f64,
        /// The last accepted sample's time (s).
        last: f64,
    },
    /// Too long since the last accepted sample.
    #[error(
        "t = {t} s: {periods:.2} periods since the last accepted sample at {last} s (limit {limit})"
    )]
    Gap {
        /// This sample's time (s).
        t: f64,
        /// The last accepted sample's time (s).
        last: f64,
        /// The interval in periods.
        periods: f64,
        /// The limit in periods.
        limit: f64,
    },
    /// A non-finite time or measurement.
    #[error("t = {t} s: measured {signal}[{axis}] = {value} is not finite")]
    NonFinite {
        /// This sample's time (s; itself non-finite when `signal` is `"t"`).
        t: f64,
        /// The signal: `"t"`, `"x"`, `"x_dot"`, `"x_d"`, `"x_d_dot"`, `"x_d_ddot"` or `"f_h"`.
        signal: &'static str,
        /// The axis (0 for `"t"`).
        axis: usize,
        /// The value.
        value: f64,
    },
    /// The loops faulted.
    #[error("t = {t} s: {fault}")]
    Controller {
        /// This sample's time (s).
        t: f64,
        /// The loops' fault.
        fault: CascadeFault,
    },
    /// The cascade returned a non-finite command.
    #[error("t = {t} s: the command's axis {axis} is {value}")]
    NonFiniteCommand {
        /// This sample's time (s).
        t: f64,
        /// The axis.
        axis: usize,
        /// The value.
        value: f64,
    },
}

/// What the command of a faulty sample is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafeAction {
    /// The last finite command, held (the first faulty sample after a good one).
    HoldLast,
    /// Zero task force (from the second faulty sample on, or with no good sample yet).
    ZeroForce,
}

/// The result of one supervised sample: always a finite command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<const N: usize> {
    /// The task-space command to send (N), finite.
    pub tau: SVector<f64, N>,
    /// `Ok` with the loops' outputs, or the fault and the safe action taken.
    pub status: Result<(OuterOutput<N>, InnerOutput<N>), (WatchdogFault, SafeAction)>,
}

/// What a [`Supervised`] cascade's watchdog remembers between samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatchdogMemory<const N: usize> {
    /// The last accepted sample's time (s), if any.
    pub last_t: Option<f64>,
    /// The last finite command (N), held for the first faulty sample after a good one.
    pub last_tau: Option<SVector<f64, N>>,
    /// Faulty samples since the last good one.
    pub faulty_since_good: u32,
}

/// A [`Cascade`] behind a watchdog; see the module's docs for what it checks and commands.
#[derive(Debug, Clone)]
pub struct Supervised<const N: usize> {
    cascade: Cascade<N>,
    max_gap_periods: f64,
}

/// The state of a [`Supervised`] cascade: the cascade's state and what the watchdog remembers.
#[derive(Debug, Clone)]
pub struct SupervisedState<const N: usize> {
    /// The cascade's state.
    pub cascade: CascadeState,
    last_t: Option<f64>,
    last_tau: Option<SVector<f64, N>>,
    faulty_since_good: u32,
}

impl<const N: usize> SupervisedState<N> {
    /// The time of the last accepted sample (s), if any.
    pub fn last_accepted(&self) -> Option<f64> {
        self.last_t
    }

    /// What the watchdog remembers between samples, to save with [`SupervisedState::cascade`]
    /// (a checkpoint of a controller, a pickled one) and [`SupervisedState::set_memory`] later.
    pub fn memory(&self) -> WatchdogMemory<N> {
        WatchdogMemory {
            last_t: self.last_t,
            last_tau: self.last_tau,
            faulty_since_good: self.faulty_since_good,
        }
    }

    /// Restore [`SupervisedState::memory`].
    pub fn set_memory(&mut self, memory: WatchdogMemory<N>) {
        self.last_t = memory.last_t;
        self.last_tau = memory.last_tau;
        self.faulty_since_good = memory.faulty_since_good;
    }
}

impl<const N: usize> Supervised<N> {
    /// A watchdog around `cascade`; `max_gap_periods` must be finite and `> 1`.
    pub fn new(cascade: Cascade<N>, config: &WatchdogConfig) -> Result<Self, ValueError> {
        let g = config.max_gap_periods;
        if !(g > 1.0) || !g.is_finite() {
            return Err(ValueError::new(
                "max_gap_periods",
                Problem::NotAbove {
                    bound: 1.0,
                    value: g,
                },
            ));
        }
        Ok(Self {
            cascade,
            max_gap_periods: g,
        })
    }

    /// The cascade inside.
    pub fn cascade(&self) -> &Cascade<N> {
        &self.cascade
    }

    /// The start state ([`Cascade::initial_state`]), no sample accepted yet.
    pub fn initial_state(
        &self,
        x_b0: &[f64],
        x_b_dot0: &[f64],
    ) -> Result<SupervisedState<N>, hri_impedance::ConfigError> {
        Ok(SupervisedState {
            cascade: self.cascade.initial_state(x_b0, x_b_dot0)?,
            last_t: None,
            last_tau: None,
            faulty_since_good: 0,
        })
    }

    fn check(&self, t: f64, s: &OuterSignals<N>, last: Option<f64>) -> Result<(), WatchdogFault> {
        if !t.is_finite() {
            return Err(WatchdogFault::NonFinite {
                t,
                signal: "t",
                axis: 0,
                value: t,
            });
        }
        if let Some((signal, axis, value)) = s.first_non_finite() {
            return Err(WatchdogFault::NonFinite {
                t,
                signal,
                axis,
                value,
            });
        }
        if let Some(last) = last {
            if !(t > last) {
                return Err(WatchdogFault::NotLater { t, last });
            }
            let periods = (t - last) / self.cascade.period().seconds();
            // A relative slack of 1e-9 for the rounding of sample times (3 periods of 1 ms
            // read 3.0000000000000027 from t = 0.099 to 0.102).
            if periods > self.max_gap_periods * (1.0 + 1e-9) {
                return Err(WatchdogFault::Gap {
                    t,
                    last,
                    periods,
                    limit: self.max_gap_periods,
                });
            }
        }
        Ok(())
    }

    fn safe(&self, st: &mut SupervisedState<N>, fault: WatchdogFault) -> Command<N> {
        st.faulty_since_good = st.faulty_since_good.saturating_add(1);
        // Holding is for one period after a good sample; after a gap the last command is
        // already older than that.
        let hold = match (st.faulty_since_good, st.last_tau, fault) {
            (_, _, WatchdogFault::Gap { .. }) => None,
            (1, Some(tau), _) => Some(tau),
            _ => None,
        };
        let (tau, action) = match hold {
            Some(tau) => (tau, SafeAction::HoldLast),
            None => (SVector::zeros(), SafeAction::ZeroForce),
        };
        Command {
            tau,
            status: Err((fault, action)),
        }
    }

    /// One sample at time `t` with the measured signals `s`: checked, then stepped through the
    /// cascade, or refused with a named fault and the safe command. Allocation-free; the command
    /// is finite whatever the input.
    ///
    /// # Panics
    ///
    /// On a state made by another cascade of other sizes (a programming error).
    #[track_caller]
    pub fn step(&self, t: f64, s: &OuterSignals<N>, st: &mut SupervisedState<N>) -> Command<N> {
        if let Err(fault) = self.check(t, s, st.last_t) {
            if let WatchdogFault::Gap { .. } = fault {
                // The sample is on the clock: the next one on time is accepted again.
                st.last_t = Some(t);
            }
            return self.safe(st, fault);
        }
        let nominal = self.cascade.period();
        let interval = match st.last_t {
            Some(last)
                if ((t - last) - nominal.seconds()).abs() > NOMINAL_SLACK * nominal.seconds() =>
            {
                // t > last was checked; a positive finite interval is a period.
                Period::new(t - last).unwrap_or(nominal)
            }
            _ => nominal,
        };
        match self
            .cascade
            .step_over(t, interval, s, &mut st.cascade, |_| SVector::zeros())
        {
            Ok((oo, io)) => {
                if let Some((axis, &value)) =
                    io.tau.iter().enumerate().find(|(_, x)| !x.is_finite())
                {
                    st.last_t = Some(t);
                    return self.safe(st, WatchdogFault::NonFiniteCommand { t, axis, value });
                }
                st.last_t = Some(t);
                st.last_tau = Some(io.tau);
                st.faulty_since_good = 0;
                Command {
                    tau: io.tau,
                    status: Ok((oo, io)),
                }
            }
            Err(fault) => self.safe(st, WatchdogFault::Controller { t, fault }),
        }
    }
}
