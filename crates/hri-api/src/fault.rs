//! The one list of a controller's real-time faults, with the stable code and name that every
//! front end shows: C's `HriStatus` values, Python's `Supervised.step(...)["fault"]`, the
//! commands' messages.

use hri_cascade::{CascadeFault, InnerFault, OuterFault, SafeAction, WatchdogFault};

/// A fault of a supervised controller's sample: the watchdog's (the sample refused) or the
/// loops' (the sample stepped and refused by a loop). The code is stable across releases: C's
/// `HRI_STATUS_FAULT_*` values are these codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Fault {
    /// The sample's time is not later than the last accepted one.
    NotLater = 10,
    /// Too long since the last accepted sample (lost samples).
    Gap = 11,
    /// A measured signal or the time is not finite.
    NonFinite = 12,
    /// A fault of the loops not named below.
    Controller = 13,
    /// The cascade's command was not finite.
    NonFiniteCommand = 14,
    /// The inner loop's tracking error reached the barrier `κ_e` (24).
    BarrierReached = 15,
    /// A signal of the inner loop is not finite.
    InnerNonFinite = 16,
    /// The inner loop's weights `Ŵ1` are not finite.
    InnerWeights = 17,
    /// The outer loop's damping estimate left the Hurwitz region (28).
    HurwitzLost = 18,
    /// A signal or state of the outer loop is not finite.
    OuterNonFinite = 19,
    /// The pose task's orientation error reached its barrier `κ_o` (24) on the rotation (beyond
    /// the paper).
    OrientationBarrierReached = 21,
}

impl Fault {
    /// Every fault, in the order of their codes (20 is not a fault's: C's `HRI_STATUS_BUSY`).
    pub const ALL: [Fault; 11] = [
        Fault::NotLater,
        Fault::Gap,
        Fault::NonFinite,
        Fault::Controller,
        Fault::NonFiniteCommand,
        Fault::BarrierReached,
        Fault::InnerNonFinite,
        Fault::InnerWeights,
        Fault::HurwitzLost,
        Fault::OuterNonFinite,
        Fault::OrientationBarrierReached,
    ];

    /// The stable code.
    pub const fn code(self) -> u32 {
        self as u32
    }

    /// The stable name (snake case), as Python and the messages show it.
    pub const fn name(self) -> &'static str {
        match self {
            Fault::NotLater => "not_later",
            Fault::Gap => "gap",
            Fault::NonFinite => "non_finite",
            Fault::Controller => "controller",
            Fault::NonFiniteCommand => "non_finite_command",
            Fault::BarrierReached => "barrier_reached",
            Fault::InnerNonFinite => "inner_non_finite",
            Fault::InnerWeights => "inner_weights",
            Fault::HurwitzLost => "hurwitz_lost",
            Fault::OuterNonFinite => "outer_non_finite",
            Fault::OrientationBarrierReached => "orientation_barrier_reached",
        }
    }

    /// The fault of this name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The fault a watchdog reported.
    pub fn of_watchdog(f: &WatchdogFault) -> Self {
        match f {
            WatchdogFault::NotLater { .. } => Fault::NotLater,
            WatchdogFault::Gap { .. } => Fault::Gap,
            WatchdogFault::NonFinite { .. } => Fault::NonFinite,
            WatchdogFault::Controller { fault, .. } => Self::of_cascade(fault),
            WatchdogFault::NonFiniteCommand { .. } => Fault::NonFiniteCommand,
            _ => Fault::Controller,
        }
    }

    /// The fault a loop of the cascade reported.
    pub fn of_cascade(f: &CascadeFault) -> Self {
        match f {
            CascadeFault::Inner(InnerFault::BarrierReached { .. }) => Fault::BarrierReached,
            CascadeFault::Inner(InnerFault::OrientationBarrierReached { .. }) => {
                Fault::OrientationBarrierReached
            }
            CascadeFault::Inner(InnerFault::NonFiniteSignal { .. }) => Fault::InnerNonFinite,
            CascadeFault::Inner(InnerFault::NonFiniteWeight { .. }) => Fault::InnerWeights,
            CascadeFault::Outer(OuterFault::HurwitzLost { .. }) => Fault::HurwitzLost,
            CascadeFault::Outer(OuterFault::NonFinite { .. }) => Fault::OuterNonFinite,
            _ => Fault::Controller,
        }
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The name of the safe command a faulty sample got: `"hold_last"` or `"zero_force"`.
pub const fn action_name(a: SafeAction) -> &'static str {
    match a {
        SafeAction::HoldLast => "hold_last",
        SafeAction::ZeroForce => "zero_force",
    }
}

/// A faulty sample of a supervised controller (real-time: `Copy`, allocation-free): the fault,
/// the safe command's kind, and the watchdog's whole report (its `Display` names the time, the
/// signal and the value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Faulted {
    /// Which fault.
    pub fault: Fault,
    /// The safe command written.
    pub action: SafeAction,
    /// The watchdog's report.
    pub detail: WatchdogFault,
}
