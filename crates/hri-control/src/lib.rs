//! The step protocol the controllers of the workspace share (the inner loop of `hri-blf`, the
//! outer loop of `hri-impedance`): a controller is immutable parameters and a flat state the
//! caller owns; at each instant it computes its **output** first (the command, or the reference
//! model's), from which, and only from which, follow either the **rates** of its state (for a
//! simulator that integrates controller and plant together) or the **sampled-data update** over a
//! controller period (for a robot's control loop). The protocol is in the types: the output is
//! an [`Evaluation`], which alone offers [`Evaluation::advance`], so an update always belongs to
//! the output it follows.
//!
//! ```
//! use hri_config::Period;
//! use hri_control::{ControlLoop, Evaluation};
//!
//! /// A leaky integrator `ẋ = u − x`, output `x`: the smallest controller.
//! struct Leaky;
//! struct Eval(f64, f64);
//! impl Evaluation for Eval {
//!     type Output = f64;
//!     fn output(&self) -> f64 {
//!         self.0
//!     }
//!     fn advance(self, state: &mut [f64], period: Period) {
//!         state[0] += period.seconds() * (self.1 - self.0);
//!     }
//! }
//! impl ControlLoop for Leaky {
//!     type Signals = f64;
//!     type Workspace = ();
//!     type Output = f64;
//!     type Fault = ();
//!     type Eval<'a> = Eval;
//!     const NAME: &'static str = "Leaky";
//!     fn state_len(&self) -> usize {
//!         1
//!     }
//!     fn output<'a>(&'a self, _t: f64, x: &[f64], u: &f64, _: &'a mut ()) -> Result<Eval, ()> {
//!         self.assert_state("state", x.len());
//!         Ok(Eval(x[0], *u))
//!     }
//! }
//! let mut x = [0.0];
//! let y = Leaky.step(0.0, &mut x, &1.0, &mut (), Period::constant(0.1)).unwrap();
//! assert_eq!((y, x[0]), (0.0, 0.1));
//! ```

use hri_config::Period;

/// A controller's output at one instant, which offers the update of its state that belongs to
/// it.
pub trait Evaluation {
    /// What the controller outputs (a `Copy` value, the command or a reference).
    type Output: Copy;

    /// The output.
    fn output(&self) -> Self::Output;

    /// The sampled-data update: the state advanced by forward Euler over `period` with the rates
    /// of this output (only after it, and once).
    fn advance(self, state: &mut [f64], period: Period);
}

/// A controller of the workspace: immutable parameters, a caller-owned flat state of
/// [`Self::state_len`] values and a workspace, and the output → update protocol.
pub trait ControlLoop {
    /// What the controller measures at an instant.
    type Signals;
    /// Scratch for one evaluation, sized once ([`Self::output`] fills it).
    type Workspace;
    /// What it outputs.
    type Output: Copy;
    /// A fault of the data (a real-time fault), `Copy` with the time and the value.
    type Fault;
    /// The output at an instant, borrowing what it was computed from.
    type Eval<'a>: Evaluation<Output = Self::Output>
    where
        Self: 'a;

    /// The controller's name in the messages of its size checks.
    const NAME: &'static str;

    /// The length of its state.
    fn state_len(&self) -> usize;

    /// The output at `t` from the state and the signals (nothing is updated).
    fn output<'a>(
        &'a self,
        t: f64,
        state: &[f64],
        signals: &Self::Signals,
        ws: &'a mut Self::Workspace,
    ) -> Result<Self::Eval<'a>, Self::Fault>;

    /// One sampled-data step: the output at `t`, then the state advanced by forward Euler over
    /// the period. On a fault the state is untouched.
    ///
    /// # Panics
    ///
    /// On a state or workspace of another size than this controller's (a programming error).
    #[track_caller]
    fn step(
        &self,
        t: f64,
        state: &mut [f64],
        signals: &Self::Signals,
        ws: &mut Self::Workspace,
        period: Period,
    ) -> Result<Self::Output, Self::Fault> {
        let ev = self.output(t, state, signals, ws)?;
        let out = ev.output();
        ev.advance(state, period);
        Ok(out)
    }

    /// That a buffer of the state (or of its rates), named `what`, has [`Self::state_len`]
    /// values: a programming error otherwise, reported at the caller.
    ///
    /// # Panics
    ///
    /// When it has not.
    #[inline]
    #[track_caller]
    fn assert_state(&self, what: &str, got: usize) {
        assert!(
            got == self.state_len(),
            "`{what}` has length {got}, expected {} ({}::state_len)",
            self.state_len(),
            Self::NAME
        );
    }
}
