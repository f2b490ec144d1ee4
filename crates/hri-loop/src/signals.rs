//! What the plan and the noise of any study's loop are made of: the desired motion at an
//! instant ([`Desired`]) and the seeded generator of measurement noise ([`Noise`]).

use nalgebra::SVector;

/// Position, velocity and acceleration of a desired trajectory at one instant, in `M` task
/// axes (2 for the paper's planar path, 3 for an arm's path in space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Desired<const M: usize = 2> {
    /// `x_d` (m).
    pub p: SVector<f64, M>,
    /// `ẋ_d` (m/s).
    pub v: SVector<f64, M>,
    /// `ẍ_d` (m/s²).
    pub a: SVector<f64, M>,
}

/// A small deterministic generator (SplitMix64) with Gaussian samples by Box-Muller, so that
/// noisy scenarios are reproducible bit for bit without an extra dependency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Noise {
    state: u64,
}

impl Noise {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed ^ 0x9E37_79B9_7F4A_7C15,
        }
    }

    /// The generator of stream `stream` of `seed`: a different, reproducible sequence for each
    /// pair, found from the pair alone (not from the streams before it), so that item `k` of a
    /// long series of draws (a sweep's variant `k`) can be drawn without drawing items `0..k`.
    pub fn stream(seed: u64, stream: u64) -> Self {
        let mut g = Self::new(seed);
        let a = g.next_u64();
        let mut h = Self::new(a ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        Self::new(h.next_u64())
    }

    /// The generator's state, to keep it in a checkpoint's flat values ([`Self::from_state`]).
    pub fn state(&self) -> u64 {
        self.state
    }

    /// The generator at a state [`Self::state`] gave.
    pub fn from_state(state: u64) -> Self {
        Self { state }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `(0, 1]`.
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}
