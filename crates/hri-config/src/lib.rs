//! The validation vocabulary every configuration of the workspace shares: one error for a value
//! out of its range ([`ValueError`]: the field, by its dotted path, and what is wrong with the
//! value), and the checks that produce it. A crate's own configuration error keeps the rules
//! that are its own (Theorem 1's `2Ks − I > 0`, the learning rate of (32)) and wraps this one
//! for the rest, so every message names the field and the value the same way.
//!
//! ```
//! use hri_config::{Problem, ValueError, each, positive};
//!
//! assert_eq!(positive("kappa_e_m", 0.8), Ok(0.8));
//! let e = each("ks", &[200.0, -1.0], positive).unwrap_err();
//! assert_eq!(e, ValueError::new("ks[1]", Problem::NotPositive(-1.0)));
//! assert_eq!(e.within("inner").to_string(), "`inner.ks[1]` must be finite and > 0, got -1");
//! ```

/// What is wrong with a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// It must be finite and `> 0`.
    #[error("must be finite and > 0, got {0}")]
    NotPositive(f64),
    /// It must be finite and above a bound other than 0.
    #[error("must be finite and > {bound}, got {value}")]
    NotAbove {
        /// The bound.
        bound: f64,
        /// The value.
        value: f64,
    },
    /// It must be finite and below a bound.
    #[error("must be finite and < {bound} ({why}), got {value}")]
    NotBelow {
        /// The bound.
        bound: f64,
        /// What the bound is.
        why: &'static str,
        /// The value.
        value: f64,
    },
    /// It must be finite and `≥ 0`.
    #[error("must be finite and >= 0, got {0}")]
    Negative(f64),
    /// It must be finite.
    #[error("must be finite, got {0}")]
    NonFinite(f64),
    /// A per-axis list has another length than the task has axes.
    #[error("must have {expected} entries (one per task axis), got {got}")]
    Length {
        /// The number of axes.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A per-joint list has another length than the arm has joints.
    #[error("must have {expected} entries (one per joint), got {got}")]
    JointCount {
        /// The number of joints.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// It must not exceed a bound in magnitude.
    #[error("must be within ±{limit}, got {value}")]
    Beyond {
        /// The bound.
        limit: f64,
        /// The value.
        value: f64,
    },
    /// A list that needs at least one entry is empty.
    #[error("needs at least one entry")]
    Empty,
    /// A list names one entry twice.
    #[error("names {0} twice")]
    Repeated(String),
    /// A direction with every component zero.
    #[error("must be a direction (a component other than 0), got {0:?}")]
    ZeroDirection(Vec<f64>),
    /// A direction that must leave the line of another one lies along it.
    #[error(
        "= {value:?} is parallel to `{other}` = {other_value:?}: give a direction off that line"
    )]
    Parallel {
        /// The value.
        value: Vec<f64>,
        /// The other field's name (a sibling of this one).
        other: String,
        /// The other field's value.
        other_value: Vec<f64>,
    },
    /// A whole number below its least value.
    #[error("must be at least {least}, got {got}")]
    TooFew {
        /// The least value.
        least: u64,
        /// The value.
        got: u64,
    },
    /// A count above the most the library runs (a bound against a run that never ends).
    #[error("must be at most {most}, got {got}")]
    TooMany {
        /// The most.
        most: u64,
        /// The value.
        got: u64,
    },
    /// A matrix given as a rotation that is not one: `RᵀR` off the identity by `deviation`
    /// (largest entry of `RᵀR − I`), or `det R ≤ 0` (a reflection).
    #[error(
        "must be a rotation (orthonormal, det +1): max |RᵀR − I| = {deviation:e}, det = {det}; \
         give an orthonormal matrix or a unit quaternion"
    )]
    NotARotation {
        /// The largest entry of `RᵀR − I`.
        deviation: f64,
        /// `det R`.
        det: f64,
    },
    /// A value a run cannot honour in the scenario it belongs to (a rate its step cannot
    /// resolve), with the bound and what sets it.
    #[error("= {value} is beyond {limit} ({reason})")]
    Implausible {
        /// The value.
        value: f64,
        /// The bound it exceeds.
        limit: f64,
        /// What sets the bound, in words.
        reason: String,
    },
}

/// A value of a configuration out of its range: the field (a dotted path, `ks[1]`,
/// `network.width`) and the [`Problem`], which holds the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` {problem}")]
pub struct ValueError {
    /// The field's path, relative to the configuration that was checked.
    pub field: String,
    /// What is wrong.
    pub problem: Problem,
}

impl ValueError {
    /// The error of `field`.
    pub fn new(field: impl Into<String>, problem: Problem) -> Self {
        Self {
            field: field.into(),
            problem,
        }
    }

    /// The same error with its field inside the table `table`: `ks[1]` within `inner` is
    /// `inner.ks[1]`. For a configuration nested in a larger one.
    pub fn within(mut self, table: &str) -> Self {
        self.field = format!("{table}.{}", self.field);
        if let Problem::Parallel { other, .. } = &mut self.problem {
            *other = format!("{table}.{other}");
        }
        self
    }
}

/// `value` if it is finite and `> 0`.
pub fn positive(field: &str, value: f64) -> Result<f64, ValueError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ValueError::new(field, Problem::NotPositive(value)))
    }
}

/// `value` if it is finite and `≥ 0`.
pub fn non_negative(field: &str, value: f64) -> Result<f64, ValueError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ValueError::new(field, Problem::Negative(value)))
    }
}

/// `value` if it is finite.
pub fn finite(field: &str, value: f64) -> Result<f64, ValueError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ValueError::new(field, Problem::NonFinite(value)))
    }
}

/// Every element of `values` passes `check`; the first that does not is named `field[i]`.
pub fn each(
    field: &str,
    values: &[f64],
    check: fn(&str, f64) -> Result<f64, ValueError>,
) -> Result<(), ValueError> {
    for (i, &v) in values.iter().enumerate() {
        if check("", v).is_err() {
            return check(&format!("{field}[{i}]"), v).map(|_| ());
        }
    }
    Ok(())
}

/// A per-axis list has exactly `expected` entries.
pub fn length(field: &str, got: usize, expected: usize) -> Result<(), ValueError> {
    if got == expected {
        Ok(())
    } else {
        Err(ValueError::new(field, Problem::Length { expected, got }))
    }
}

/// A per-joint list of `N` entries, each passing `check`, as an array.
pub fn joints<const N: usize>(
    field: &str,
    values: &[f64],
    check: fn(&str, f64) -> Result<f64, ValueError>,
) -> Result<[f64; N], ValueError> {
    if values.len() != N {
        return Err(ValueError::new(
            field,
            Problem::JointCount {
                expected: N,
                got: values.len(),
            },
        ));
    }
    each(field, values, check)?;
    let mut out = [0.0; N];
    out.copy_from_slice(values);
    Ok(out)
}

/// A per-axis list of `N` entries, each passing `check`, as an array.
pub fn axes<const N: usize>(
    field: &str,
    values: &[f64],
    check: fn(&str, f64) -> Result<f64, ValueError>,
) -> Result<[f64; N], ValueError> {
    length(field, values.len(), N)?;
    each(field, values, check)?;
    let mut out = [0.0; N];
    out.copy_from_slice(values);
    Ok(out)
}

/// The unit vector along `v`, for any finite `v` with a component other than zero, however
/// large or small its components: `v` is divided by its largest magnitude before its norm is
/// taken, so that `[1e200, 0, 1e200]` and `[1e-200, 0, 1e-200]` are the direction `[1, 0, 1]/√2`
/// (the plain `v / ‖v‖` overflows to zero, or underflows to a division by zero, for those).
///
/// ```
/// use hri_config::direction;
///
/// let [x, y, z] = direction("normal", [1e200, 0.0, 1e200])?;
/// assert!((x - 0.5f64.sqrt()).abs() < 1e-15 && y == 0.0 && z == x);
/// assert!(direction("normal", [0.0; 3]).is_err());
/// # Ok::<(), hri_config::ValueError>(())
/// ```
pub fn direction<const N: usize>(field: &str, v: [f64; N]) -> Result<[f64; N], ValueError> {
    for (i, &x) in v.iter().enumerate() {
        finite(&format!("{field}[{i}]"), x)?;
    }
    let largest = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !(largest > 0.0) {
        return Err(ValueError::new(field, Problem::ZeroDirection(v.to_vec())));
    }
    let scaled = v.map(|x| x / largest);
    let norm = scaled.iter().map(|x| x * x).sum::<f64>().sqrt();
    Ok(scaled.map(|x| x / norm))
}

/// A whole number of at least `least` (an iteration count, say).
pub fn at_least(field: &str, value: u64, least: u64) -> Result<u64, ValueError> {
    if value >= least {
        Ok(value)
    } else {
        Err(ValueError::new(
            field,
            Problem::TooFew { least, got: value },
        ))
    }
}

/// A whole number in `least..=most` (an iteration count that must end, say).
pub fn count_within(field: &str, value: u64, least: u64, most: u64) -> Result<u64, ValueError> {
    at_least(field, value, least)?;
    if value > most {
        return Err(ValueError::new(
            field,
            Problem::TooMany { most, got: value },
        ));
    }
    Ok(value)
}

/// A list with at least one entry and none twice.
pub fn distinct<T: PartialEq + std::fmt::Debug>(
    field: &str,
    items: &[T],
) -> Result<(), ValueError> {
    if items.is_empty() {
        return Err(ValueError::new(field, Problem::Empty));
    }
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(ValueError::new(field, Problem::Repeated(format!("{a:?}"))));
        }
    }
    Ok(())
}

/// A sample period (s): finite and `> 0`, validated once where it is made, so that a step that
/// takes one has no period to check (every loop's `step` and `advance` take a `Period`).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Period(f64);

impl Period {
    /// `seconds`, if finite and `> 0` (else the error names `period_s`).
    pub fn new(seconds: f64) -> Result<Self, ValueError> {
        positive("period_s", seconds).map(Self)
    }

    /// The period of a rate `hz` (finite and `> 0`; else the error names `rate_hz`).
    pub fn from_rate_hz(hz: f64) -> Result<Self, ValueError> {
        let hz = positive("rate_hz", hz)?;
        // A rate so small that its period overflows is not a rate either.
        positive("rate_hz", 1.0 / hz)
            .map_err(|_| ValueError::new("rate_hz", Problem::NotPositive(hz)))?;
        Ok(Self(1.0 / hz))
    }

    /// A period known when the program is written, checked when it is compiled in a `const`
    /// (`const DT: Period = Period::constant(1e-3);`), or at run time otherwise.
    ///
    /// # Panics
    ///
    /// If `seconds` is not finite and `> 0`.
    pub const fn constant(seconds: f64) -> Self {
        assert!(
            seconds > 0.0 && seconds < f64::INFINITY,
            "a period must be finite and > 0"
        );
        Self(seconds)
    }

    /// The period (s).
    pub const fn seconds(self) -> f64 {
        self.0
    }
}

/// An error and its sources, joined by `": "`, for a one-line message (a CSV cell, a log line):
/// the errors of this workspace say in their own text only what is theirs and keep the error
/// that caused them as their [`std::error::Error::source`].
pub fn chain(error: &dyn std::error::Error) -> String {
    let mut s = error.to_string();
    let mut next = error.source();
    while let Some(e) = next {
        s.push_str(": ");
        s.push_str(&e.to_string());
        next = e.source();
    }
    s
}

/// The largest text file the workspace reads as one: a scenario file or a robot description
/// (16 MiB; the bundled descriptions are under 100 kB, scenario files a few kB).
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// The text of a file the user named (a scenario, a robot description), read whole: refused
/// unless it is a regular file (a FIFO would block for ever, a device such as `/dev/zero`
/// never end) of at most `max_bytes` bytes (checked before reading, and again while reading a
/// file that grows), in UTF-8. The error is an [`std::io::Error`] whose message names the
/// kind of file or its size and the limit (`InvalidInput`, `FileTooLarge`, `InvalidData`).
pub fn read_text_file(path: &std::path::Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "not a regular file (a FIFO, a socket or a device)"
        };
        return Err(Error::new(ErrorKind::InvalidInput, format!("it is {kind}")));
    }
    let too_large = |n: u64| {
        Error::new(
            ErrorKind::FileTooLarge,
            format!("{n} bytes or more, above the limit of {max_bytes} bytes"),
        )
    };
    if meta.len() > max_bytes {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    std::fs::File::open(path)?
        .take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes)
        .map_err(|e| Error::new(ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_text_file_is_read_whole_or_refused_by_kind_and_size() {
        let dir = std::env::temp_dir().join(format!("hri-config-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let small = dir.join("small.toml");
        std::fs::write(&small, "name = \"x\"\n").unwrap();
        assert_eq!(read_text_file(&small, 100).unwrap(), "name = \"x\"\n");
        let e = read_text_file(&small, 4).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
        assert!(e.to_string().contains("limit of 4 bytes"), "{e}");
        let e = read_text_file(&dir, 100).unwrap_err();
        assert!(e.to_string().contains("a directory"), "{e}");
        std::fs::write(&small, [0xff, 0xfe]).unwrap();
        assert!(
            read_text_file(&small, 100)
                .unwrap_err()
                .to_string()
                .contains("UTF-8")
        );
        #[cfg(unix)]
        {
            let e = read_text_file(std::path::Path::new("/dev/zero"), 100).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn checks_name_the_field_and_the_value() {
        assert_eq!(positive("a", 1.0), Ok(1.0));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                positive("a", bad),
                Err(ValueError {
                    problem: Problem::NotPositive(_),
                    ..
                })
            ));
        }
        assert_eq!(non_negative("a", 0.0), Ok(0.0));
        assert_eq!(
            non_negative("a", -0.5),
            Err(ValueError::new("a", Problem::Negative(-0.5)))
        );
        assert_eq!(
            finite("w", f64::NEG_INFINITY).unwrap_err().to_string(),
            "`w` must be finite, got -inf"
        );
        assert_eq!(
            axes::<2>("k1", &[1.0], positive),
            Err(ValueError::new(
                "k1",
                Problem::Length {
                    expected: 2,
                    got: 1
                }
            ))
        );
        assert_eq!(axes::<2>("k1", &[1.0, 2.0], positive), Ok([1.0, 2.0]));
        assert_eq!(
            each("eta", &[0.5, f64::NAN, -1.0], positive)
                .unwrap_err()
                .field,
            "eta[1]"
        );
        assert_eq!(
            distinct::<u8>("inputs", &[]),
            Err(ValueError::new("inputs", Problem::Empty))
        );
        assert_eq!(
            distinct("inputs", &["e1", "e2", "e1"])
                .unwrap_err()
                .to_string(),
            "`inputs` names \"e1\" twice"
        );
    }

    #[test]
    fn a_direction_is_any_nonzero_finite_vector_at_any_scale() {
        let unit = direction("n", [1.0, 0.0, 1.0]).unwrap();
        for scale in [1e300, 1e200, 1e-200, 1e-310, f64::MAX / 2.0, 5e-324] {
            let d = direction("n", [scale, 0.0, scale]).unwrap();
            for k in 0..3 {
                assert!((d[k] - unit[k]).abs() < 1e-15, "{scale:e}: {d:?}");
            }
        }
        let d = direction("n", [f64::MAX, -f64::MAX, f64::MAX]).unwrap();
        assert!((d.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-15);
        assert_eq!(
            direction("n", [0.0, -0.0]).unwrap_err(),
            ValueError::new("n", Problem::ZeroDirection(vec![0.0, -0.0]))
        );
        assert_eq!(
            direction("n", [1.0, f64::INFINITY]).unwrap_err().field,
            "n[1]"
        );
        assert_eq!(direction("n", [f64::NAN, 1.0]).unwrap_err().field, "n[0]");
        assert_eq!(
            at_least("max_iterations", 0, 1).unwrap_err().to_string(),
            "`max_iterations` must be at least 1, got 0"
        );
    }

    #[test]
    fn a_period_is_finite_and_positive() {
        assert_eq!(Period::new(1e-3).unwrap().seconds(), 1e-3);
        assert_eq!(Period::from_rate_hz(500.0).unwrap().seconds(), 2e-3);
        for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(Period::new(bad).unwrap_err().field, "period_s");
            assert_eq!(Period::from_rate_hz(bad).unwrap_err().field, "rate_hz");
        }
        assert!(
            Period::from_rate_hz(1e-320).is_err(),
            "a period that overflows"
        );
        const DT: Period = Period::constant(1e-3);
        assert_eq!(DT, Period::new(1e-3).unwrap());
        assert!(std::panic::catch_unwind(|| Period::constant(-1.0)).is_err());
    }

    #[test]
    fn a_chain_joins_the_sources() {
        #[derive(Debug, thiserror::Error)]
        #[error("in `inner`")]
        struct Outer(#[source] ValueError);
        let e = Outer(ValueError::new("ks[1]", Problem::NotPositive(0.0)));
        assert_eq!(
            chain(&e),
            "in `inner`: `ks[1]` must be finite and > 0, got 0"
        );
    }
}
