//! Vectors from what a numpy user passes: a float64 vector (the fast path, no copy but into a
//! small buffer), a sequence of numbers, or any real numpy array that converts without loss
//! (float32, integers of at most 53 bits, a column or row of shape `(n, 1)` or `(1, n)`, a
//! strided view). Anything else is refused naming the argument and what it was.

use crate::ShapeError;
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// The values of a vector argument: up to 8 on the stack (a step's signals, an arm's joints),
/// more on the heap.
#[derive(Debug, Clone)]
pub(crate) enum Floats {
    /// Few values, inline.
    Small([f64; 8], usize),
    /// More.
    Big(Vec<f64>),
}

impl Default for Floats {
    fn default() -> Self {
        Floats::Small([0.0; 8], 0)
    }
}

impl std::ops::Deref for Floats {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        match self {
            Floats::Small(a, n) => &a[..*n],
            Floats::Big(v) => v,
        }
    }
}

impl Floats {
    fn of(s: &[f64]) -> Self {
        if s.len() <= 8 {
            let mut a = [0.0; 8];
            a[..s.len()].copy_from_slice(s);
            Floats::Small(a, s.len())
        } else {
            Floats::Big(s.to_vec())
        }
    }
}

/// The largest integer every smaller one of which a float64 holds exactly.
const EXACT_INT: f64 = 9_007_199_254_740_992.0;

/// `v` as a vector of floats, named `name` in a refusal (`expected` values, for its message;
/// the length itself is the boundary's to check).
pub(crate) fn floats(v: &Bound<'_, PyAny>, name: &str, expected: usize) -> PyResult<Floats> {
    if let Ok(a) = v.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        if let Ok(s) = ro.as_slice() {
            return Ok(Floats::of(s));
        }
    }
    if let Ok(t) = v.cast::<PyTuple>()
        && t.len() <= 8
        && let Some(f) = small(t.iter())
    {
        return Ok(f);
    }
    if let Ok(l) = v.cast::<PyList>()
        && l.len() <= 8
        && let Some(f) = small(l.iter())
    {
        return Ok(f);
    }
    if let Ok(a) = v.cast::<PyUntypedArray>() {
        return from_array(v.py(), a, name);
    }
    let values: Vec<f64> = v.extract().map_err(|_| {
        ShapeError::new_err(format!(
            "{name}: expected {expected} numbers (a real array or a sequence), got a {}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    Ok(Floats::of(&values))
}

/// Up to 8 numbers of a tuple or a list, without a heap copy; `None` if one is not a number
/// (the general path then says which).
fn small<'py>(items: impl ExactSizeIterator<Item = Bound<'py, PyAny>>) -> Option<Floats> {
    let mut a = [0.0; 8];
    let n = items.len();
    for (k, x) in items.enumerate() {
        a[k] = x.extract::<f64>().ok()?;
    }
    Some(Floats::Small(a, n))
}

/// A numpy array of any dtype and layout: converted when that loses nothing.
fn from_array(py: Python<'_>, a: &Bound<'_, PyUntypedArray>, name: &str) -> PyResult<Floats> {
    let dtype = a.dtype();
    let kind: char = dtype.getattr("kind")?.extract()?;
    let refuse = |why: String| ShapeError::new_err(format!("{name}: {why}"));
    if !matches!(kind, 'f' | 'i' | 'u' | 'b') || (kind == 'f' && dtype.itemsize() > 8) {
        return Err(refuse(format!(
            "an array of dtype {dtype}: expected real numbers (float64, float32 or integers)"
        )));
    }
    let shape = a.shape();
    let long = shape.iter().filter(|&&n| n != 1).count();
    if a.ndim() == 0 || long > 1 {
        return Err(refuse(format!(
            "an array of shape {shape:?}: expected a vector (one axis, or a row or a column)"
        )));
    }
    let np = py.import("numpy")?;
    let flat = np
        .call_method1("ascontiguousarray", (a, np.getattr("float64")?))?
        .call_method0("ravel")?;
    let values: Vec<f64> = flat.extract()?;
    if matches!(kind, 'i' | 'u')
        && let Some(x) = values.iter().find(|x| x.abs() > EXACT_INT)
    {
        return Err(refuse(format!(
            "the integer {x} is beyond 2^53, which float64 does not hold exactly"
        )));
    }
    Ok(Floats::of(&values))
}

/// A matrix argument's values by rows: a real 2-D numpy array (any shape: the boundary checks
/// the count), else a vector of `expected` values as [`floats`] takes it.
pub(crate) fn matrix(v: &Bound<'_, PyAny>, name: &str, expected: usize) -> PyResult<Vec<f64>> {
    if let Ok(a) = v.cast::<PyUntypedArray>()
        && a.ndim() == 2
    {
        let np = v.py().import("numpy")?;
        let flat = np.call_method1("ravel", (v,))?;
        return Ok(floats(&flat, name, expected)?.to_vec());
    }
    Ok(floats(v, name, expected)?.to_vec())
}

/// [`floats`] into `out` without moving a [`Floats`] (a step's signals: few values, every
/// sample): the number of values. More than 8 is refused as the wrong length it is.
#[inline]
pub(crate) fn fill(
    v: &Bound<'_, PyAny>,
    name: &str,
    expected: usize,
    out: &mut [f64; 8],
) -> PyResult<usize> {
    let too_long = |n: usize| {
        ShapeError::new_err(format!(
            "{name}: {n} values, expected {expected} (one per task axis)"
        ))
    };
    if let Ok(a) = v.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        if let Ok(s) = ro.as_slice() {
            if s.len() > 8 {
                return Err(too_long(s.len()));
            }
            out[..s.len()].copy_from_slice(s);
            return Ok(s.len());
        }
    }
    let f = floats(v, name, expected)?;
    if f.len() > 8 {
        return Err(too_long(f.len()));
    }
    out[..f.len()].copy_from_slice(&f);
    Ok(f.len())
}
