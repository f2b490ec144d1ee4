//! Serde for `[T; M]` with a const-generic `M` (serde implements arrays of each fixed length,
//! not of a generic one): a sequence of `M` elements, as serde writes a fixed array.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub(crate) fn serialize<T: Serialize, S: Serializer, const M: usize>(
    a: &[T; M],
    s: S,
) -> Result<S::Ok, S::Error> {
    s.collect_seq(a.iter())
}

pub(crate) fn deserialize<'de, T: Deserialize<'de>, D: Deserializer<'de>, const M: usize>(
    d: D,
) -> Result<[T; M], D::Error> {
    let v = Vec::<T>::deserialize(d)?;
    let found = v.len();
    v.try_into()
        .map_err(|_| D::Error::invalid_length(found, &format!("{M} elements").as_str()))
}

/// `[0.0; M]`, the default of an optional per-axis array.
pub(crate) fn zeros<const M: usize>() -> [f64; M] {
    [0.0; M]
}
