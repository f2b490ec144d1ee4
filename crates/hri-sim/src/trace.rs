//! A pre-sized, row-major trace of named channels.

/// A trace sized up front: `capacity` rows of `channels` values, never reallocated. Rows beyond
/// the capacity are counted in [`Trace::dropped`] rather than stored, so a loop that records
/// into it never allocates.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trace {
    names: Vec<String>,
    units: Vec<String>,
    data: Vec<f64>,
    rows: usize,
    capacity: usize,
    dropped: usize,
}

impl Trace {
    /// A trace with the given `(name, unit)` channels and room for `capacity` rows.
    pub fn new(channels: &[(&str, &str)], capacity: usize) -> Self {
        Self {
            names: channels.iter().map(|c| c.0.to_string()).collect(),
            units: channels.iter().map(|c| c.1.to_string()).collect(),
            data: vec![0.0; channels.len() * capacity],
            rows: 0,
            capacity,
            dropped: 0,
        }
    }

    /// Channel names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Channel units.
    pub fn units(&self) -> &[String] {
        &self.units
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.names.len()
    }

    /// Rows recorded.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Rows that did not fit.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// The next row to fill, or `None` (counted as dropped) when the trace is full.
    pub fn next_row(&mut self) -> Option<&mut [f64]> {
        if self.rows == self.capacity {
            self.dropped += 1;
            return None;
        }
        let c = self.channels();
        let r = self.rows;
        self.rows += 1;
        Some(&mut self.data[r * c..(r + 1) * c])
    }

    /// Row `i` (panics if `i ≥ rows`).
    pub fn row(&self, i: usize) -> &[f64] {
        assert!(i < self.rows, "row {i} of {}", self.rows);
        let c = self.channels();
        &self.data[i * c..(i + 1) * c]
    }

    /// Index of a channel by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The values of channel `name` over all rows (allocates; for post-processing).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.index(name)?;
        Some((0..self.rows).map(|i| self.row(i)[j]).collect())
    }

    /// Iterate over the recorded rows.
    pub fn iter_rows(&self) -> impl Iterator<Item = &[f64]> {
        let c = self.channels().max(1);
        self.data[..self.rows * self.channels()].chunks_exact(c)
    }
}
