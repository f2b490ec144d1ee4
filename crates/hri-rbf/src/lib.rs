//! Gaussian radial-basis-function (RBF) networks, eqs. (5)-(8) of the paper.
//!
//! A network of `s` nodes maps an input `Z ∈ R^q` to the activations
//!
//! ```text
//! h_i(Z) = exp(−‖Z − μ_i‖² / ρ_i²),   i = 1..s          (6)
//! ```
//!
//! and, with a weight vector `Ŵ ∈ R^s`, to the output `f̂(Z) = Ŵᵀ h(Z)` (7). The network itself
//! ([`RbfNetwork`]) holds only the immutable centres `μ_i` and widths `ρ_i`; weights belong to
//! whoever adapts them (a controller's state), so one network can serve many weight vectors.
//!
//! Evaluation writes into caller-provided buffers and never allocates
//! ([`RbfNetwork::activations_into`]); [`RbfNetwork::activations`] is the allocating
//! convenience written on top of it. `fit_least_squares` (cargo feature `fit`, on by default;
//! it brings in nalgebra's SVD) computes, offline, weights `W*` that approximate a sampled target function
//! and the sup residual `ε̄` on the samples — a computable stand-in for the ideal weights of (8)
//! (which minimise the sup error, not the squared error).
//!
//! # Example
//!
//! ```
//! use hri_rbf::{RbfNetwork, Width};
//!
//! // The paper's layout: 20 centres evenly spaced in [-1.5, 1.5], 6 inputs, ρ = 1.
//! let net = RbfNetwork::even_diagonal(6, 20, -1.5, 1.5, Width::Shared(1.0))?;
//! let z = [0.1, -0.2, 0.0, 0.3, 0.0, 0.05];
//! let mut h = vec![0.0; net.nodes()];
//! net.activations_into(&z, &mut h)?;
//! assert!(h.iter().all(|&v| v > 0.0 && v <= 1.0));
//! let w = vec![0.5; net.nodes()];
//! let y = hri_rbf::dot(&w, &h);
//! assert!(y > 0.0);
//! # Ok::<(), hri_rbf::RbfError>(())
//! ```

#[cfg(feature = "fit")]
mod fit;

#[cfg(feature = "fit")]
pub use fit::{LeastSquaresFit, fit_least_squares};

use serde::{Deserialize, Serialize};
use wide::f64x2;

mod exp2;

/// `[e^{x₀}, e^{x₁}]`, both in one pass of two SSE2 lanes, within 1 ulp of libm's `exp`: the two
/// exponentials that start each axis of the even-diagonal recurrence. Public for benchmarks and
/// for callers who need two exponentials at a time; beyond the paper.
#[inline]
pub fn exp_pair(x: [f64; 2]) -> [f64; 2] {
    exp2::exp2x(f64x2::from(x)).to_array()
}

/// Errors of this crate. `Copy`, so a real-time caller can return them.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RbfError {
    /// A parameter must be finite and strictly positive.
    #[error("`{field}` must be finite and > 0, got {value}")]
    NotPositive {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter must be finite.
    #[error("`{field}` must be finite, got {value}")]
    NonFinite {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// An interval `[lo, hi]` must have finite ends with `lo < hi`.
    #[error("`{field}` must be a finite interval with lo < hi, got [{lo}, {hi}]")]
    BadInterval {
        /// The parameter.
        field: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The number of nodes (or of points per dimension) is too small.
    #[error("`{field}` must be at least {min}, got {value}")]
    TooFew {
        /// The parameter.
        field: &'static str,
        /// Smallest admissible value.
        min: usize,
        /// Its value.
        value: usize,
    },
    /// The network would be too large: `nodes × dim` centre values beyond
    /// [`RbfNetwork::MAX_CENTRE_VALUES`] (refused before anything is allocated).
    #[error(
        "`{field}` = {value} gives {values} centre values (nodes × dim), more than the {max} a network may hold"
    )]
    TooMany {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: usize,
        /// `nodes × dim` (saturating).
        values: usize,
        /// [`RbfNetwork::MAX_CENTRE_VALUES`].
        max: usize,
    },
    /// A buffer or slice has the wrong length.
    #[error("`{what}` has length {got}, expected {expected}")]
    Length {
        /// Which buffer.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The least-squares problem could not be solved (non-finite solution).
    #[error("least-squares fit failed: the solution is not finite (ridge = {ridge})")]
    FitFailed {
        /// The ridge parameter in force.
        ridge: f64,
    },
}

/// Node widths `ρ_i` of eq. (6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Width {
    /// One width for every node (the paper's `ρ1 = 1`, `ρ2 = 10`).
    Shared(f64),
    /// One width per node.
    PerNode(Vec<f64>),
}

/// How the centres were laid out (kept for introspection and fast paths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layout {
    /// Centre `i` is `c_i · 1` (every input component equal to `c_i`), with `c_i` evenly
    /// spaced: `c_i = lo + i (hi − lo)/(s − 1)`. The paper's "centres evenly distributed in the
    /// span `[−1.5, 1.5]`".
    EvenDiagonal {
        /// First grid value.
        lo: f64,
        /// Last grid value.
        hi: f64,
    },
    /// A full tensor grid: every combination of per-dimension grid values.
    TensorGrid,
    /// Centres given explicitly by the user.
    Explicit,
}

/// An immutable Gaussian RBF network: centres `μ_i ∈ R^q` and widths `ρ_i`, eq. (6).
#[derive(Debug, Clone, PartialEq)]
pub struct RbfNetwork {
    dim: usize,
    nodes: usize,
    /// Node-major: centre `i` is `centres[i*dim .. (i+1)*dim]` (contiguous per node).
    centres: Vec<f64>,
    /// The same centres for the two-lane general path: pair `p` (nodes `2p`, `2p + 1`) is
    /// `[μ_2p[0], μ_2p+1[0], μ_2p[1], μ_2p+1[1], …]`; an odd last node is not included.
    pair_centres: Vec<f64>,
    /// `1/ρ_i²`.
    inv_width_sq: Vec<f64>,
    layout: Layout,
    /// The closed-form path for the even diagonal layout with one shared width.
    diag: Option<DiagonalFast>,
}

/// Precomputed constants of the even-diagonal fast path.
///
/// For centres `c_i · 1` with `c_i = lo + iΔ` and one width, the squared distance
/// `d_i² = ‖Z‖² − 2c_i ΣZ + q c_i²` is a quadratic in `i`, so `h_{i+1}/h_i` changes by the constant
/// factor `g = exp(−2qΔ²/ρ²)` from one node to the next. Starting at the node nearest the
/// minimum (the largest activation) and walking outward, every ratio is at most 1: nothing can
/// overflow, and only two exponentials are needed per evaluation instead of `s` (the first
/// ratios to the left and right multiply to `g`, so one exponential gives both while the
/// exponent is moderate).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DiagonalFast {
    lo: f64,
    step: f64,
    /// `1/Δ` and `1/q`, so that locating the peak needs no division.
    inv_step: f64,
    inv_q: f64,
    /// `s − 1` as a float: the last node index.
    last: f64,
    inv_w2: f64,
    /// `g = exp(a)` with `a = −2qΔ²/ρ²`, and `g³ = exp(3a)`, `g⁴ = exp(4a)`, `g⁵ = exp(5a)` (each
    /// from its own exponential, not by repeated products) for the two-chain walk.
    g: f64,
    g3: f64,
    g4: f64,
    g5: f64,
    /// The left first ratio is `g / r_right` while `|ln r_right|` is below this bound: 600 when
    /// `g` is a normal number, and −1 (never) when it underflows (very narrow widths, `2qΔ²/ρ²`
    /// beyond ~708): then `g` has lost its precision — or is 0 — while the left ratio itself
    /// may still be far from underflow, and it gets its own exponential.
    div_limit: f64,
}

fn check_positive(field: &'static str, value: f64) -> Result<(), RbfError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(RbfError::NotPositive { field, value })
    }
}

fn check_interval(field: &'static str, lo: f64, hi: f64) -> Result<(), RbfError> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        Ok(())
    } else {
        Err(RbfError::BadInterval { field, lo, hi })
    }
}

fn widths(width: &Width, nodes: usize) -> Result<Vec<f64>, RbfError> {
    match width {
        Width::Shared(rho) => {
            check_positive("width", *rho)?;
            Ok(vec![1.0 / (rho * rho); nodes])
        }
        Width::PerNode(rhos) => {
            if rhos.len() != nodes {
                return Err(RbfError::Length {
                    what: "width.per_node",
                    expected: nodes,
                    got: rhos.len(),
                });
            }
            rhos.iter()
                .map(|&rho| check_positive("width.per_node", rho).map(|()| 1.0 / (rho * rho)))
                .collect()
        }
    }
}

fn grid(lo: f64, hi: f64, n: usize, i: usize) -> f64 {
    // Exact end points; interior points by the affine formula.
    if i + 1 == n {
        hi
    } else {
        lo + (hi - lo) * (i as f64) / ((n - 1) as f64)
    }
}

impl RbfNetwork {
    /// The most centre values (`nodes × dim`) a network may hold: 2²⁴ (two copies of 128 MB).
    /// The paper's networks hold 100 and 120; larger requests are a configuration error, not an
    /// allocation failure.
    pub const MAX_CENTRE_VALUES: usize = 1 << 24;

    /// The paper's layout: `nodes` centres, centre `i` having every one of its `dim` components
    /// equal to `c_i = lo + i (hi − lo)/(nodes − 1)`. Needs `dim ≥ 1`, `nodes ≥ 2` (`s > 1`).
    pub fn even_diagonal(
        dim: usize,
        nodes: usize,
        lo: f64,
        hi: f64,
        width: Width,
    ) -> Result<Self, RbfError> {
        check_dim(dim)?;
        check_nodes("nodes", nodes)?;
        check_size("nodes", nodes, nodes, dim)?;
        check_interval("centre_range", lo, hi)?;
        let mut centres = Vec::with_capacity(nodes * dim);
        for i in 0..nodes {
            let c = grid(lo, hi, nodes, i);
            centres.extend(std::iter::repeat_n(c, dim));
        }
        let inv_width_sq = widths(&width, nodes)?;
        let step = (hi - lo) / (nodes - 1) as f64;
        let diag = match width {
            Width::Shared(_) => {
                let a = -2.0 * dim as f64 * step * step * inv_width_sq[0];
                let g = a.exp();
                Some(DiagonalFast {
                    lo,
                    step,
                    inv_step: 1.0 / step,
                    inv_q: 1.0 / dim as f64,
                    last: (nodes - 1) as f64,
                    inv_w2: inv_width_sq[0],
                    g,
                    g3: (3.0 * a).exp(),
                    g4: (4.0 * a).exp(),
                    g5: (5.0 * a).exp(),
                    div_limit: if g >= f64::MIN_POSITIVE { 600.0 } else { -1.0 },
                })
            }
            Width::PerNode(_) => None,
        };
        Ok(Self {
            dim,
            nodes,
            pair_centres: interleave_pairs(dim, &centres),
            centres,
            inv_width_sq,
            layout: Layout::EvenDiagonal { lo, hi },
            diag,
        })
    }

    /// A full tensor grid: `points_per_dim` values evenly spaced in each `ranges[k] = (lo, hi)`,
    /// all combinations, so `nodes = points_per_dimᵈⁱᵐ` (the first dimension varies fastest).
    pub fn tensor_grid(
        ranges: &[(f64, f64)],
        points_per_dim: usize,
        width: Width,
    ) -> Result<Self, RbfError> {
        let dim = ranges.len();
        check_dim(dim)?;
        check_nodes("points_per_dim", points_per_dim)?;
        for &(lo, hi) in ranges {
            check_interval("ranges", lo, hi)?;
        }
        let nodes = points_per_dim
            .checked_pow(u32::try_from(dim).unwrap_or(u32::MAX))
            .unwrap_or(usize::MAX);
        check_size("points_per_dim", points_per_dim, nodes, dim)?;
        let mut centres = Vec::with_capacity(nodes * dim);
        for node in 0..nodes {
            let mut rem = node;
            for &(lo, hi) in ranges {
                centres.push(grid(lo, hi, points_per_dim, rem % points_per_dim));
                rem /= points_per_dim;
            }
        }
        Ok(Self {
            dim,
            nodes,
            pair_centres: interleave_pairs(dim, &centres),
            centres,
            inv_width_sq: widths(&width, nodes)?,
            layout: Layout::TensorGrid,
            diag: None,
        })
    }

    /// Centres given explicitly, node-major: centre `i` is `centres[i*dim .. (i+1)*dim]`.
    pub fn from_centres(dim: usize, centres: &[f64], width: Width) -> Result<Self, RbfError> {
        check_dim(dim)?;
        if !centres.len().is_multiple_of(dim) {
            return Err(RbfError::Length {
                what: "centres",
                expected: (centres.len() / dim + 1) * dim,
                got: centres.len(),
            });
        }
        let nodes = centres.len() / dim;
        check_nodes("nodes", nodes)?;
        if let Some(&bad) = centres.iter().find(|c| !c.is_finite()) {
            return Err(RbfError::NonFinite {
                field: "centres",
                value: bad,
            });
        }
        Ok(Self {
            dim,
            nodes,
            centres: centres.to_vec(),
            pair_centres: interleave_pairs(dim, centres),
            inv_width_sq: widths(&width, nodes)?,
            layout: Layout::Explicit,
            diag: None,
        })
    }

    /// Input dimension `q`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of nodes `s`.
    pub fn nodes(&self) -> usize {
        self.nodes
    }

    /// The layout the centres came from.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Centre `μ_i` of node `i` (panics if `i ≥ nodes`).
    pub fn centre(&self, i: usize) -> &[f64] {
        &self.centres[i * self.dim..(i + 1) * self.dim]
    }

    /// Width `ρ_i` of node `i` (panics if `i ≥ nodes`).
    pub fn width(&self, i: usize) -> f64 {
        1.0 / self.inv_width_sq[i].sqrt()
    }

    /// Activations `h(Z)` of eq. (6) into `h` (length `nodes`), for an input `z` (length `dim`).
    /// Allocation-free. For the paper's layout (even diagonal, one shared width) this uses a
    /// recurrence with two exponentials instead of `s` (see the `DiagonalFast` notes in the
    /// source); it agrees with [`Self::activations_direct_into`] to a relative `1e-10` wherever
    /// the activation exceeds `1e-280`, and to an absolute `1e-280` below (tested, also for
    /// inputs up to `±f64::MAX`). An infinite input component gives activations 0, as (6) does
    /// (`exp(−∞)`), and a NaN one NaN activations: callers that need a typed fault check their
    /// signals first.
    #[inline]
    pub fn activations_into(&self, z: &[f64], h: &mut [f64]) -> Result<(), RbfError> {
        self.check_io(z, h)?;
        match self.diag {
            Some(d) => {
                self.activations_diagonal::<false>(&d, z, h, &[]);
            }
            None => self.activations_general(z, h),
        }
        Ok(())
    }

    /// The activations into `h` and the output `Ŵᵀh(Z)` of (7).
    #[inline]
    pub fn activations_dot_into(
        &self,
        z: &[f64],
        h: &mut [f64],
        weights: &[f64],
    ) -> Result<f64, RbfError> {
        self.check_io(z, h)?;
        if weights.len() != self.nodes {
            return Err(RbfError::Length {
                what: "weights",
                expected: self.nodes,
                got: weights.len(),
            });
        }
        match self.diag {
            Some(d) => Ok(self.activations_diagonal::<true>(&d, z, h, weights)),
            None => {
                self.activations_general(z, h);
                Ok(dot(weights, h))
            }
        }
    }

    /// The direct evaluation of (6): one squared distance and one libm exponential per node.
    /// Always available, and the reference the fast paths are tested against:
    /// [`Self::activations_into`] computes the same distances for every layout but the even
    /// diagonal one, with the exponentials two at a time (within 1 ulp of these).
    pub fn activations_direct_into(&self, z: &[f64], h: &mut [f64]) -> Result<(), RbfError> {
        self.check_io(z, h)?;
        self.activations_direct(z, h);
        Ok(())
    }

    fn check_io(&self, z: &[f64], h: &[f64]) -> Result<(), RbfError> {
        if z.len() != self.dim {
            return Err(RbfError::Length {
                what: "input z",
                expected: self.dim,
                got: z.len(),
            });
        }
        if h.len() != self.nodes {
            return Err(RbfError::Length {
                what: "activations h",
                expected: self.nodes,
                got: h.len(),
            });
        }
        Ok(())
    }

    /// Every layout but the even diagonal one: the distances as in [`Self::activations_direct`],
    /// the exponentials of node pairs in the two lanes of `exp2::exp2x` (no libm call, no
    /// register spills; an odd last node by libm).
    #[inline]
    fn activations_general(&self, z: &[f64], h: &mut [f64]) {
        let dim = self.dim;
        let mut hs = h.chunks_exact_mut(2);
        let mut ws = self.inv_width_sq.chunks_exact(2);
        // Two nodes per iteration, one per lane: the same sums in the same order as the scalar
        // distance, so the distances are bit-identical to the direct evaluation's.
        for ((hc, wc), pc) in (&mut hs)
            .zip(&mut ws)
            .zip(self.pair_centres.chunks_exact(2 * dim))
        {
            let mut d2 = f64x2::ZERO;
            for (&zk, mc) in z.iter().zip(pc.chunks_exact(2)) {
                let d = f64x2::splat(zk) - f64x2::from([mc[0], mc[1]]);
                d2 += d * d;
            }
            let e = exp2::exp2x(-d2 * f64x2::from([wc[0], wc[1]]));
            hc.copy_from_slice(e.as_array());
        }
        if let ([hl], [iw]) = (hs.into_remainder(), ws.remainder()) {
            *hl = (-squared_distance(z, &self.centres[(self.nodes - 1) * dim..]) * iw).exp();
        }
    }

    #[inline]
    fn activations_direct(&self, z: &[f64], h: &mut [f64]) {
        for ((hi, mu), &iw) in h
            .iter_mut()
            .zip(self.centres.chunks_exact(self.dim))
            .zip(&self.inv_width_sq)
        {
            *hi = (-squared_distance(z, mu) * iw).exp();
        }
    }

    /// The recurrence of [`DiagonalFast`] from the peak outward; with `DOT`, also `Σ w_i h_i`.
    ///
    /// Latency, not arithmetic, bounds this kernel at the paper's sizes, so every serial chain is
    /// kept short: the input sums use two accumulators, the peak is located without a division
    /// or a libm `round`, both walks advance two interleaved chains (see [`walk`]), and the output
    /// is accumulated inside the walks instead of by a serial pass afterwards.
    #[inline]
    fn activations_diagonal<const DOT: bool>(
        &self,
        d: &DiagonalFast,
        z: &[f64],
        h: &mut [f64],
        w: &[f64],
    ) -> f64 {
        let st = self.diagonal_start(d, z);
        if st.hp.is_nan() {
            return non_finite_input(z, h, w);
        }
        self.diagonal_walks::<DOT>(d, &st, h, w)
    }

    /// The per-input setup of the recurrence: the peak node, its activation and the first
    /// ratios on each side (the two exponentials). Independent across inputs, so
    /// [`Self::activations_dot_many`] runs it for all inputs before any walk.
    #[inline(always)]
    fn diagonal_start(&self, d: &DiagonalFast, z: &[f64]) -> Start {
        let q = self.dim as f64;
        let sum = sum2(z.iter().copied());
        if !sum.is_finite() {
            return Start::NONE;
        }
        // The node nearest the minimum of the quadratic, c* = ΣZ/q (ties may go either way: both
        // neighbours of a tie are equally large, so every ratio of the walk stays ≤ 1).
        let u = ((sum * d.inv_q - d.lo) * d.inv_step).clamp(0.0, d.last);
        // u rounded to an integer in floating point (adding and removing 1.5·2⁵² rounds to the
        // nearest, ties to even: 0 ≤ u < 2⁵¹), so the peak's centre does not wait for a
        // float → int → float round trip; the index for the walks is read off its bits.
        let shifted = u + exp2::SHIFT;
        let c = d.lo + (shifted - exp2::SHIFT) * d.step;
        // The integer itself is the low mantissa bits of `shifted` (same exponent as SHIFT).
        let peak = ((shifted.to_bits() - exp2::SHIFT.to_bits()) as usize).min(self.nodes - 1);
        // The peak itself by the exact (cancellation-free) distance.
        let d2 = sum2(z.iter().map(|&zk| (zk - c) * (zk - c)));
        // log of the first ratios: d²(c ± Δ) − d²(c) = Δ(±(2qc − 2ΣZ) + qΔ). Their product is g,
        // so one exponential gives both while the exponent is moderate
        // and `g` itself has not underflowed (`d.div_limit`).
        let lin = 2.0 * q * c - 2.0 * sum;
        let qd = q * d.step;
        let e_right = -d.step * (lin + qd) * d.inv_w2;
        // The peak's activation and the first right ratio, both exponentials at once.
        let [hp, r_right] = exp2::exp2x(f64x2::from([-d2 * d.inv_w2, e_right])).to_array();
        let r_left = if e_right.abs() < d.div_limit {
            d.g / r_right
        } else {
            (-d.step * (qd - lin) * d.inv_w2).exp()
        };
        Start {
            peak,
            hp,
            r_right,
            r_left,
        }
    }

    /// Both walks from the peak of `st`, a finite start (the callers hand a start of a
    /// non-finite sum to `non_finite_input` instead).
    ///
    /// Deliberately out of line: one copy serves every axis of both controllers, where four
    /// inlined copies make the hot code ~4 KB larger and the closed-loop RHS slower. The starts,
    /// by contrast, stay inline: their latencies overlap across axes.
    #[inline(never)]
    fn diagonal_walks<const DOT: bool>(
        &self,
        d: &DiagonalFast,
        st: &Start,
        h: &mut [f64],
        w: &[f64],
    ) -> f64 {
        let peak = st.peak;
        let (left, rest) = h.split_at_mut(peak);
        let (hpk, right) = rest.split_at_mut(1);
        hpk[0] = st.hp;
        let (w_left, w_right, w_peak) = if DOT {
            (&w[..peak], &w[peak + 1..], w[peak])
        } else {
            (&w[..0], &w[..0], 0.0)
        };
        let acc_r = walk::<DOT, false>(right, w_right, st.hp, st.r_right, d);
        let acc_l = walk::<DOT, true>(left, w_left, st.hp, st.r_left, d);
        if DOT {
            w_peak * st.hp + (acc_r + acc_l)
        } else {
            0.0
        }
    }

    /// [`Self::activations_dot_into`] for `K` independent inputs (one network, `K` weight
    /// vectors — e.g. a controller's per-axis networks): `h[k] = h(z[k])`, returning
    /// `(w[k]ᵀ h[k])_k`. The setup of every input (peak location and exponentials) runs before
    /// any walk, so the processor can overlap the inputs' latencies; the results are identical
    /// to `K` separate calls.
    #[inline]
    pub fn activations_dot_many<const K: usize>(
        &self,
        z: [&[f64]; K],
        h: [&mut [f64]; K],
        w: [&[f64]; K],
    ) -> Result<[f64; K], RbfError> {
        for k in 0..K {
            self.check_io(z[k], h[k])?;
            if w[k].len() != self.nodes {
                return Err(RbfError::Length {
                    what: "weights",
                    expected: self.nodes,
                    got: w[k].len(),
                });
            }
        }
        let mut out = [0.0; K];
        match self.diag {
            Some(d) => {
                // A plain loop (not `array::from_fn`, whose closure stays out of line).
                let mut starts = [Start::NONE; K];
                for (st, zk) in starts.iter_mut().zip(z) {
                    *st = self.diagonal_start(&d, zk);
                }
                for (k, hk) in h.into_iter().enumerate() {
                    out[k] = if starts[k].hp.is_nan() {
                        non_finite_input(z[k], hk, w[k])
                    } else {
                        self.diagonal_walks::<true>(&d, &starts[k], hk, w[k])
                    };
                }
            }
            None => {
                for (k, hk) in h.into_iter().enumerate() {
                    self.activations_general(z[k], hk);
                    out[k] = dot(w[k], hk);
                }
            }
        }
        Ok(out)
    }

    /// Allocating convenience: the activations `h(Z)` as a new vector.
    #[must_use = "the activations are returned, not stored"]
    pub fn activations(&self, z: &[f64]) -> Result<Vec<f64>, RbfError> {
        let mut h = vec![0.0; self.nodes];
        self.activations_into(z, &mut h)?;
        Ok(h)
    }

    /// The network output `Ŵᵀ h(Z)` of eq. (7), using `h` as scratch (length `nodes`).
    #[inline]
    pub fn output(&self, weights: &[f64], z: &[f64], h: &mut [f64]) -> Result<f64, RbfError> {
        self.activations_dot_into(z, h, weights)
    }
}

/// Which of up to [`InputSelection::MAX`] per-axis signals form a network input `Z`, in order: a
/// controller fills a fixed table of every signal it can offer and [`InputSelection::gather`]
/// picks `Z` from it — without a copy when the selection is the table's own prefix (the
/// paper's orders of `Z1` and `Z2`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputSelection {
    slots: Vec<u8>,
    identity: bool,
}

impl InputSelection {
    /// Table size: the most signals a selection can draw from.
    pub const MAX: usize = 8;

    /// A selection of table slots; every slot must be below [`Self::MAX`], and at least one
    /// given.
    pub fn new(slots: &[u8]) -> Result<Self, RbfError> {
        if slots.is_empty() {
            return Err(RbfError::TooFew {
                field: "inputs",
                min: 1,
                value: 0,
            });
        }
        if let Some(&bad) = slots.iter().find(|&&s| usize::from(s) >= Self::MAX) {
            return Err(RbfError::Length {
                what: "input slot",
                expected: Self::MAX,
                got: usize::from(bad),
            });
        }
        Ok(Self {
            slots: slots.to_vec(),
            identity: slots.iter().enumerate().all(|(k, &s)| usize::from(s) == k),
        })
    }

    /// Number of selected signals (the network's input dimension).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Never true (a selection has at least one slot); for API symmetry with [`Self::len`].
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// `Z = (table[slot_k])_k`, borrowed from `table` when the selection is its prefix, else
    /// written into `buf` (at least [`Self::len`] long; a shorter one yields a shorter `Z`).
    #[inline]
    pub fn gather<'a>(&self, table: &'a [f64; Self::MAX], buf: &'a mut [f64]) -> &'a [f64] {
        if self.identity {
            return &table[..self.slots.len()];
        }
        for (zk, &slot) in buf.iter_mut().zip(&self.slots) {
            *zk = table[usize::from(slot) & (Self::MAX - 1)];
        }
        // A short `buf` gives a short `Z`, which the network refuses (no panic here).
        &buf[..self.slots.len().min(buf.len())]
    }
}

/// Scratch space for the per-axis evaluations of one network ([`RbfNetwork::dot_axes`]): each
/// axis' gathered input and its activations, sized once for a number of axes and a network
/// (empty for none: a controller without a network). A controller's workspace.
#[derive(Debug, Clone)]
pub struct AxesWorkspace {
    z: Vec<f64>,
    h: Vec<f64>,
}

impl AxesWorkspace {
    /// Buffers for `axes` evaluations of `net` (none without a network).
    pub fn new(axes: usize, net: Option<&RbfNetwork>) -> Self {
        let (dim, nodes) = net.map_or((0, 0), |n| (n.dim(), n.nodes()));
        Self {
            z: vec![0.0; axes * dim],
            h: vec![0.0; axes * nodes],
        }
    }

    /// The activations of the last evaluation, axis-major (`axes × s`).
    pub fn activations(&self) -> &[f64] {
        &self.h
    }

    /// Panics, naming `owner` (the controller whose workspace it should be) and both sizes,
    /// unless this workspace is sized for `axes` evaluations of `net`.
    #[inline]
    #[track_caller]
    pub fn assert_fits(&self, axes: usize, net: Option<&RbfNetwork>, owner: &str) {
        let (dim, nodes) = net.map_or((0, 0), |n| (n.dim(), n.nodes()));
        assert!(
            self.h.len() == axes * nodes && self.z.len() == axes * dim,
            "the workspace holds {} activations and {} inputs, this loop needs {} and {} \
             ({owner}::workspace of another loop?)",
            self.h.len(),
            self.z.len(),
            axes * nodes,
            axes * dim
        );
    }
}

impl RbfNetwork {
    /// The `N` per-axis evaluations a controller makes, all set up before any walk (see
    /// [`Self::activations_dot_many`]): axis `j`'s input is `slots` gathered from `tables[j]`,
    /// its weights `w[j·s..(j+1)·s]`; returns `(wⱼᵀ hⱼ)ⱼ` and leaves the activations in `ws`.
    /// Fails on a workspace or weights of other sizes.
    #[inline]
    pub fn dot_axes<const N: usize>(
        &self,
        slots: &InputSelection,
        tables: &[[f64; InputSelection::MAX]; N],
        w: &[f64],
        ws: &mut AxesWorkspace,
    ) -> Result<[f64; N], RbfError> {
        let sn = self.nodes;
        if w.len() != N * sn {
            return Err(RbfError::Length {
                what: "weights",
                expected: N * sn,
                got: w.len(),
            });
        }
        let mut zbuf = ws.z.chunks_exact_mut(self.dim);
        let zs: [&[f64]; N] =
            std::array::from_fn(|j| slots.gather(&tables[j], zbuf.next().unwrap_or_default()));
        let mut hbuf = ws.h.chunks_exact_mut(sn);
        let hs: [&mut [f64]; N] = std::array::from_fn(|_| hbuf.next().unwrap_or_default());
        let wv: [&[f64]; N] = std::array::from_fn(|j| &w[j * sn..(j + 1) * sn]);
        self.activations_dot_many(zs, hs, wv)
    }
}

/// `‖z − μ‖²`, summed in component order (the order the two-lane general path keeps per lane).
#[inline(always)]
fn squared_distance(z: &[f64], mu: &[f64]) -> f64 {
    let mut d2 = 0.0;
    for (&zk, &mk) in z.iter().zip(mu) {
        let d = zk - mk;
        d2 += d * d;
    }
    d2
}

/// The centres of node pairs interleaved per component (see `RbfNetwork::pair_centres`).
fn interleave_pairs(dim: usize, centres: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(centres.len());
    for pair in centres.chunks_exact(2 * dim) {
        let (a, b) = pair.split_at(dim);
        for (&x, &y) in a.iter().zip(b) {
            out.push(x);
            out.push(y);
        }
    }
    out
}

/// `Σ a_i b_i` over the common length.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The per-input start of the even-diagonal recurrence (see [`RbfNetwork::activations_dot_many`]);
/// `hp` is NaN when `ΣZ` is not finite (the callers of the walks then use `non_finite_input`).
#[derive(Debug, Clone, Copy)]
struct Start {
    peak: usize,
    hp: f64,
    r_right: f64,
    r_left: f64,
}

impl Start {
    /// The start of an input whose sum `ΣZ` is not finite (NaN, or infinite or overflowed
    /// components): its activations come from `non_finite_input`, not from the walks.
    const NONE: Start = Start {
        peak: 0,
        hp: f64::NAN,
        r_right: f64::NAN,
        r_left: f64::NAN,
    };
}

/// The activations, and the output `wᵀh` (`w` may be empty without `DOT`), of an input whose
/// sum `ΣZ` is not finite: NaN if a component is NaN; otherwise (an infinite component, or
/// finite ones whose sum overflows, so that some `|Z_k| > f64::MAX / q`) every squared distance
/// is infinite and every activation 0, as in the direct evaluation (6).
#[cold]
fn non_finite_input(z: &[f64], h: &mut [f64], w: &[f64]) -> f64 {
    if z.iter().any(|v| v.is_nan()) {
        h.fill(f64::NAN);
        f64::NAN
    } else {
        h.fill(0.0);
        dot(w, h)
    }
}

/// A sum with two interleaved accumulators (half the dependency chain of a serial sum).
#[inline(always)]
fn sum2(mut it: impl Iterator<Item = f64>) -> f64 {
    let (mut a, mut b) = (0.0, 0.0);
    loop {
        match (it.next(), it.next()) {
            (Some(x), Some(y)) => {
                a += x;
                b += y;
            }
            (Some(x), None) => {
                a += x;
                break;
            }
            _ => break,
        }
    }
    a + b
}

/// One side of the diagonal recurrence: `out[k] = v0 Π_{i=0..k} r gⁱ` (`out` in walking order,
/// reversed in memory when `REV`), returning `Σ w_k out[k]` when `DOT` (`w` is ignored
/// otherwise).
///
/// Two interleaved chains halve the serial latency: `out[k+2] = out[k] · P_k` with
/// `P_k = r_{k+1} r_{k+2} = r² g^{2k+3}` and `P_{k+2} = P_k g⁴`. Every factor is at most 1 when
/// walking away from the peak, so nothing can overflow.
#[inline(always)]
fn walk<const DOT: bool, const REV: bool>(
    out: &mut [f64],
    w: &[f64],
    v0: f64,
    r: f64,
    d: &DiagonalFast,
) -> f64 {
    let m = out.len();
    if m < 2 {
        if m == 1 {
            out[0] = v0 * r;
            return if DOT { w[0] * out[0] } else { 0.0 };
        }
        return 0.0;
    }
    // The first two nodes in walking order, then the rest in pairs (walking order within each).
    let (first, rest, w_first, w_rest) = if REV {
        let (rest, first) = out.split_at_mut(m - 2);
        let (w_rest, w_first) = if DOT { w.split_at(m - 2) } else { (w, w) };
        (first, rest, w_first, w_rest)
    } else {
        let (first, rest) = out.split_at_mut(2);
        let (w_first, w_rest) = if DOT { w.split_at(2) } else { (w, w) };
        (first, rest, w_first, w_rest)
    };
    let (i0, i1) = if REV { (1, 0) } else { (0, 1) };
    let a = v0 * r;
    let b = a * (r * d.g);
    first[i0] = a;
    first[i1] = b;
    let r2 = r * r;
    let (pa, pb) = (r2 * d.g3, r2 * d.g5);
    // The two chains as the two lanes of one SSE2 register, in memory order: chain `a` (the
    // node nearer the peak of each pair) is the low lane walking right and the high lane walking
    // left, so every pair is loaded and stored without a shuffle. Lane-wise arithmetic is the
    // scalar arithmetic (separate multiply and add, no FMA): bit-identical results.
    let lanes = |x: f64, y: f64| {
        if REV {
            f64x2::from([y, x])
        } else {
            f64x2::from([x, y])
        }
    };
    let v = lanes(a, b);
    let st = Chains {
        v,
        p: lanes(pa, pb),
        acc: if DOT {
            f64x2::from([w_first[0], w_first[1]]) * v
        } else {
            f64x2::ZERO
        },
        g4: f64x2::splat(d.g4),
    };
    let a_lane = usize::from(REV);
    if REV {
        let mut pairs = rest.rchunks_exact_mut(2);
        let st = st.run::<DOT>(pairs.by_ref(), w_rest.rchunks_exact(2));
        st.finish::<DOT>(pairs.into_remainder().first_mut(), w_rest.first(), a_lane)
    } else {
        let mut pairs = rest.chunks_exact_mut(2);
        let st = st.run::<DOT>(pairs.by_ref(), w_rest.chunks_exact(2));
        st.finish::<DOT>(pairs.into_remainder().first_mut(), w_rest.last(), a_lane)
    }
}

/// The state of the two interleaved chains of [`walk`], one per lane, in the memory order of a
/// pair of nodes.
struct Chains {
    v: f64x2,
    p: f64x2,
    acc: f64x2,
    g4: f64x2,
}

impl Chains {
    /// Advance both chains over `pairs` (2-slices in memory order) with the matching weight
    /// pairs (ignored without `DOT`, when `w` may be shorter than `out`).
    #[inline(always)]
    fn run<'a, 'b, const DOT: bool>(
        mut self,
        pairs: impl Iterator<Item = &'a mut [f64]>,
        weights: impl Iterator<Item = &'b [f64]>,
    ) -> Self {
        if DOT {
            for (c, wc) in pairs.zip(weights) {
                self.v *= self.p;
                c.copy_from_slice(self.v.as_array());
                self.acc += f64x2::from([wc[0], wc[1]]) * self.v;
                self.p *= self.g4;
            }
        } else {
            for c in pairs {
                self.v *= self.p;
                c.copy_from_slice(self.v.as_array());
                self.p *= self.g4;
            }
        }
        self
    }

    /// The odd last node, if any (continuing chain `a`, in lane `a_lane`), and the output.
    #[inline(always)]
    fn finish<const DOT: bool>(
        self,
        last: Option<&mut f64>,
        w_last: Option<&f64>,
        a_lane: usize,
    ) -> f64 {
        let v = self.v.as_array();
        let p = self.p.as_array();
        let acc = self.acc.as_array();
        let (mut acc_a, acc_b) = (acc[a_lane], acc[1 - a_lane]);
        if let Some(o) = last {
            let a = v[a_lane] * p[a_lane];
            *o = a;
            if DOT {
                if let Some(&wl) = w_last {
                    acc_a += wl * a;
                }
            }
        }
        acc_a + acc_b
    }
}

fn check_dim(dim: usize) -> Result<(), RbfError> {
    if dim == 0 {
        Err(RbfError::TooFew {
            field: "dim",
            min: 1,
            value: 0,
        })
    } else {
        Ok(())
    }
}

/// The signals a controller's network is fed with, per axis: an inner loop's `Z1` or an outer
/// loop's `Z2` component ([`NetworkConfig::inputs`]).
pub trait NetworkInput:
    Copy + PartialEq + std::fmt::Debug + Serialize + serde::de::DeserializeOwned
{
    /// The paper's choice, in order (Section 4).
    fn paper() -> Vec<Self>;
    /// Where the signal sits in the per-axis table its loop builds (the table's declaration
    /// order), for [`InputSelection`].
    fn slot(self) -> u8;
}

/// What a user writes for a controller's per-axis RBF network, (5)-(8) with centres on the
/// diagonal: `nodes` evenly spaced centres `c_i · 1` in `centre_range`, one width, every
/// weight starting at `initial_weight`, fed with `inputs`. One type for the inner loop's
/// network `h1(Z1)` and the outer loop's `h2(Z2)`; `I` is the loop's input vocabulary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound(deserialize = "I: NetworkInput"))]
pub struct NetworkConfig<I: NetworkInput> {
    /// Nodes per axis `s` (the paper's 20 for both networks); at least 2.
    #[serde(deserialize_with = "deserialize_node_count")]
    pub nodes: usize,
    /// Centres evenly spaced in `[lo, hi]`, each `c_i · 1` (the paper's `[−1.5, 1.5]`).
    pub centre_range: [f64; 2],
    /// Width `ρ` (the paper's `ρ1 = 1`, `ρ2 = 10`), `> 0`.
    pub width: f64,
    /// Every weight at the start, `Ŵ(0)` (the paper's `Ŵ1(0) = 0`, `Ŵ2(0) = 2`), finite.
    pub initial_weight: f64,
    /// The signals forming the network's input, per axis, in order, none twice (default: the
    /// paper's).
    #[serde(default = "I::paper")]
    pub inputs: Vec<I>,
}

impl<I: NetworkInput> NetworkConfig<I> {
    /// The checks both loops make: a width finite and `> 0`, a finite initial weight, inputs
    /// given once each (fields named relative to the network: `width`, `inputs`).
    pub fn validate(&self) -> Result<(), hri_config::ValueError> {
        hri_config::positive("width", self.width)?;
        hri_config::finite("initial_weight", self.initial_weight)?;
        hri_config::distinct("inputs", &self.inputs)?;
        Ok(())
    }

    /// The network and the selection of its inputs from the loop's per-axis table.
    pub fn build(&self) -> Result<(RbfNetwork, InputSelection), RbfError> {
        let net = RbfNetwork::even_diagonal(
            self.inputs.len(),
            self.nodes,
            self.centre_range[0],
            self.centre_range[1],
            Width::Shared(self.width),
        )?;
        let slots: Vec<u8> = self.inputs.iter().map(|i| i.slot()).collect();
        Ok((net, InputSelection::new(&slots)?))
    }
}

/// Serde `deserialize_with` for a configuration's node count (`nodes`): a whole number, with
/// an error that names the field even where serde loses the key's path (inside an internally
/// tagged enum, e.g. the outer loop's `mode`). The range (≥ 2, and the size limit) is checked
/// when the network is built.
pub fn deserialize_node_count<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    struct Count;
    impl serde::de::Visitor<'_> for Count {
        type Value = usize;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("`nodes`: a whole number of nodes, at least 2")
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<usize, E> {
            usize::try_from(v).map_err(|_| E::custom(format!("`nodes` = {v} is too large")))
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<usize, E> {
            usize::try_from(v)
                .map_err(|_| E::custom(format!("`nodes` must be a whole number >= 2, got {v}")))
        }
    }
    d.deserialize_u64(Count)
}

/// `nodes × dim` within [`RbfNetwork::MAX_CENTRE_VALUES`] (`field` = `value` is the parameter
/// the user gave).
fn check_size(field: &'static str, value: usize, nodes: usize, dim: usize) -> Result<(), RbfError> {
    let values = nodes.saturating_mul(dim);
    if values > RbfNetwork::MAX_CENTRE_VALUES {
        Err(RbfError::TooMany {
            field,
            value,
            values,
            max: RbfNetwork::MAX_CENTRE_VALUES,
        })
    } else {
        Ok(())
    }
}

fn check_nodes(field: &'static str, n: usize) -> Result<(), RbfError> {
    if n < 2 {
        Err(RbfError::TooFew {
            field,
            min: 2,
            value: n,
        })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_diagonal_centres_are_the_paper_grid() {
        let net = RbfNetwork::even_diagonal(3, 20, -1.5, 1.5, Width::Shared(1.0)).unwrap();
        assert_eq!(net.centre(0), &[-1.5; 3]);
        assert_eq!(net.centre(19), &[1.5; 3]);
        let step = 3.0 / 19.0;
        assert!((net.centre(1)[2] - (-1.5 + step)).abs() < 1e-15);
        assert_eq!(net.width(7), 1.0);
    }

    #[test]
    fn tensor_grid_enumerates_all_combinations() {
        let net =
            RbfNetwork::tensor_grid(&[(0.0, 1.0), (-1.0, 1.0)], 3, Width::Shared(0.5)).unwrap();
        assert_eq!(net.nodes(), 9);
        assert_eq!(net.centre(0), &[0.0, -1.0]);
        assert_eq!(net.centre(1), &[0.5, -1.0]);
        assert_eq!(net.centre(8), &[1.0, 1.0]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = RbfNetwork::even_diagonal(2, 1, -1.0, 1.0, Width::Shared(1.0)).unwrap_err();
        assert!(e.to_string().contains("nodes"), "{e}");
        let e = RbfNetwork::even_diagonal(2, 5, 1.0, -1.0, Width::Shared(1.0)).unwrap_err();
        assert!(e.to_string().contains("centre_range"), "{e}");
        let e = RbfNetwork::even_diagonal(2, 5, -1.0, 1.0, Width::Shared(0.0)).unwrap_err();
        assert!(e.to_string().contains("width"), "{e}");
        let e = RbfNetwork::from_centres(2, &[0.0, 1.0, f64::NAN, 0.0], Width::Shared(1.0))
            .unwrap_err();
        assert!(matches!(e, RbfError::NonFinite { .. }));
        let e =
            RbfNetwork::even_diagonal(2, 3, -1.0, 1.0, Width::PerNode(vec![1.0, 2.0])).unwrap_err();
        assert!(matches!(
            e,
            RbfError::Length {
                expected: 3,
                got: 2,
                ..
            }
        ));
    }

    #[test]
    fn networks_too_large_to_allocate_are_refused_by_name() {
        let e =
            RbfNetwork::even_diagonal(6, 1_000_000_000, -1.0, 1.0, Width::Shared(1.0)).unwrap_err();
        assert!(matches!(e, RbfError::TooMany { field: "nodes", .. }), "{e}");
        assert!(e.to_string().contains("1000000000"), "{e}");
        let ranges = [(-1.0, 1.0); 20];
        let e = RbfNetwork::tensor_grid(&ranges, 10, Width::Shared(1.0)).unwrap_err();
        assert!(
            matches!(
                e,
                RbfError::TooMany {
                    field: "points_per_dim",
                    value: 10,
                    ..
                }
            ),
            "{e}"
        );
        // The boundary: exactly the limit is allowed (checked without building a network
        // that large).
        assert!(check_size("nodes", 1 << 22, 1 << 22, 4).is_ok());
        assert!(check_size("nodes", (1 << 22) + 1, (1 << 22) + 1, 4).is_err());
    }

    #[test]
    fn wrong_buffer_lengths_are_errors_not_panics() {
        let net = RbfNetwork::even_diagonal(2, 4, -1.0, 1.0, Width::Shared(1.0)).unwrap();
        let mut h = [0.0; 4];
        assert!(net.activations_into(&[0.0], &mut h).is_err());
        assert!(net.activations_into(&[0.0, 0.0], &mut h[..3]).is_err());
        assert!(net.output(&[1.0; 3], &[0.0, 0.0], &mut h).is_err());
    }

    #[test]
    fn input_selection_gathers_in_order_and_borrows_a_prefix() {
        let table = [10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0, 17.0];
        let mut buf = [0.0; 8];
        let id = InputSelection::new(&[0, 1, 2]).unwrap();
        let z = id.gather(&table, &mut buf);
        assert_eq!(z, &[10.0, 11.0, 12.0]);
        assert!(
            std::ptr::eq(z.as_ptr(), table.as_ptr()),
            "a prefix is borrowed, not copied"
        );
        let perm = InputSelection::new(&[7, 0, 3]).unwrap();
        assert_eq!(perm.gather(&table, &mut buf), &[17.0, 10.0, 13.0]);
        assert_eq!(perm.len(), 3);
        assert!(InputSelection::new(&[]).is_err());
        let e = InputSelection::new(&[1, 8]).unwrap_err();
        assert!(e.to_string().contains("input slot"), "{e}");
    }

    #[test]
    fn output_is_weighted_sum() {
        let net = RbfNetwork::from_centres(1, &[0.0, 1.0], Width::PerNode(vec![1.0, 2.0])).unwrap();
        let mut h = [0.0; 2];
        let y = net.output(&[2.0, 3.0], &[0.5], &mut h).unwrap();
        let expect = 2.0 * (-0.25f64).exp() + 3.0 * (-0.25f64 / 4.0).exp();
        assert!((y - expect).abs() < 1e-15);
    }
}

#[cfg(test)]
mod network_config_tests {
    use super::{NetworkConfig, NetworkInput};
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Signal {
        A,
        B,
    }

    impl NetworkInput for Signal {
        fn paper() -> Vec<Self> {
            vec![Signal::A, Signal::B]
        }
        fn slot(self) -> u8 {
            self as u8
        }
    }

    #[derive(Debug, Deserialize)]
    struct File {
        network: NetworkConfig<Signal>,
    }

    fn read(text: &str) -> Result<NetworkConfig<Signal>, String> {
        toml::from_str::<File>(text)
            .map(|f| f.network)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn one_network_config_reads_checks_and_builds() {
        let base =
            "[network]\nnodes = 4\ncentre_range = [-1.0, 1.0]\nwidth = 2.0\ninitial_weight = 0.5\n";
        let c = read(base).unwrap();
        assert_eq!(
            c.inputs,
            Signal::paper(),
            "the inputs default to the paper's"
        );
        let (net, _) = c.build().unwrap();
        assert_eq!(net.nodes(), 4);
        assert!(
            read(&format!("{base}widht = 1\n"))
                .unwrap_err()
                .contains("widht")
        );
        assert!(
            read(&format!("{base}inputs = [\"a\", \"c\"]\n"))
                .unwrap_err()
                .contains("`c`")
        );
        let mut bad = c.clone();
        bad.width = 0.0;
        assert_eq!(bad.validate().unwrap_err().field, "width");
        let mut bad = c.clone();
        bad.inputs = vec![Signal::B, Signal::B];
        assert_eq!(bad.validate().unwrap_err().field, "inputs");
        let mut bad = c;
        bad.initial_weight = f64::NAN;
        assert_eq!(
            bad.validate().unwrap_err().within("inner.network").field,
            "inner.network.initial_weight"
        );
    }
}
