//! Sweeps of scenario variants, beyond the paper: many runs of one scenario with a grid
//! (`PATH=V1,V2,...`: every combination), seeded draws (`PATH=LO:HI[:log]`: uniform,
//! log-uniform, or whole numbers for a whole-number field) and fixed changes (`PATH=VALUE`) of
//! any of its values, the paths being the scenario file's dotted keys
//! ([`hri_scenarios::StudyConfig::with_value`]).
//!
//! The command line's `cargo xtask sweep` and the Python package's `Sweep` are front-ends of this
//! crate, so a sweep described the same way gives the same table from either.
//!
//! * **Every variant from its index.** [`SweepSpec::variant`] builds variant `k` from `k` alone:
//!   its grid point, and its draws from the generator of stream `k` of the seed. Nothing is
//!   built ahead, any subset of the variants is the same as in the whole sweep, and memory stays
//!   flat in the number of variants ([`SweepSpec::write`] streams rows [`CHUNK`] at a time).
//! * **Shards.** Shard `I` of `N` ([`Shard`]) holds the variants `k ≡ I (mod N)`; its file
//!   carries the sweep's [`SweepSpec::hash`] and a closing line. [`ShardSet::scan`] checks a
//!   directory of them (one sweep, one count, no duplicate, none missing, none cut short) and
//!   [`ShardSet::write`] gives the table of the unsharded run, byte for byte.
//!
//! ```
//! use hri_sweep::{Shard, SweepInput};
//!
//! let spec = SweepInput {
//!     t_final_s: Some(0.2),
//!     grid: vec!["inner.k1=5,10".into()],
//!     vary: vec!["inner.kappa_e_m=0.8:0.9".into()],
//!     n: Some(2),
//!     ..SweepInput::default()
//! }
//! .build()?;
//! assert_eq!(spec.len(), 4);
//! let mut whole = Vec::new();
//! spec.write(None, &mut whole, &|| {})?;
//! let shard = Shard::parse("1/2")?;
//! let mut part = Vec::new();
//! spec.write(Some(shard), &mut part, &|| {})?;
//! let whole = String::from_utf8(whole).unwrap();
//! let part = String::from_utf8(part).unwrap();
//! // Rows 1 and 3, as in the whole table.
//! let rows: Vec<&str> = whole.lines().skip(1).collect();
//! assert!(part.contains(rows[1]) && part.contains(rows[3]) && !part.contains(rows[0]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
pub mod shard;
mod spec;
mod table;

pub use error::SweepError;
pub use shard::{MergeError, Shard, ShardProblem, ShardSet};
pub use spec::{
    DEFAULT_VARY, Dim, FORMAT, PAPER_SWEEP_T_FINAL_S, Scale, SweepInput, SweepSpec, VERSION,
    Variant, parse_set,
};
pub use table::{AnySpec, CHUNK, Row, Summary, cell};
