//! The distinct rows of a batch of colours, and which one each row is: a batch with repeats (the
//! pixels of a photograph, a table with duplicated swatches) costs its distinct colours.
//!
//! Rows are equal when their numbers are equal bit for bit (`f64::to_bits`; so 0.0 and −0.0, or
//! two NaNs with different payloads, are different rows). A colour's solve depends on its
//! numbers alone ([`crate::core::solve::lockstep`]'s module doc: not on its neighbours in a
//! batch), so solving each distinct row once and copying its answer to the rows equal to it gives
//! every row the very spectrum, steps, status and residual that solving it alone gives. Unlike the
//! image engine's palettes ([`crate::core::image::distinct`]), no two colours on one ray through
//! black are merged: that would be equal only up to rounding.
//!
//! How: the row indices sorted (stably) by their rows' bits, `O(n log n)`, in parallel; each run
//! of equal rows is one entry, numbered in that order, and its first row (the lowest index) is
//! the one solved. Memory: 12 bytes per row (the sorted index and the entry).

use rayon::prelude::*;

/// The distinct rows of a batch (n rows of `width` numbers) and the entry of each row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Repeats {
    /// For each entry, the index of its first row.
    pub first: Vec<usize>,
    /// For each row, its entry (an index into `first`).
    pub entry: Vec<u32>,
}

impl Repeats {
    /// Groups the rows of `values` (row-major, `width` numbers per row; a trailing partial row
    /// is ignored). A batch of more than 2³² rows is beyond an entry's `u32`: each row is then
    /// its own entry.
    ///
    /// ```
    /// use metamer::core::solve::repeats::Repeats;
    /// let rows = [0.2, 0.4, 0.1, /* */ 0.5, 0.5, 0.5, /* */ 0.2, 0.4, 0.1];
    /// let r = Repeats::of(&rows, 3);
    /// assert_eq!(r.distinct(), 2);
    /// assert_eq!(r.entry[0], r.entry[2]);
    /// assert_eq!(r.first[r.entry[2] as usize], 0);
    /// ```
    pub fn of(values: &[f64], width: usize) -> Self {
        let n = values.len().checked_div(width).unwrap_or(0);
        if n > u32::MAX as usize || n < 2 {
            return Self::identity(n);
        }
        let row = |i: usize| &values[i * width..(i + 1) * width];
        let key = |a: &[f64], b: &[f64]| {
            a.iter()
                .map(|v| v.to_bits())
                .cmp(b.iter().map(|v| v.to_bits()))
        };
        let mut order: Vec<usize> = (0..n).collect();
        // Stable: within a run the rows keep their order, so a run's first is its lowest index.
        order.par_sort_by(|&i, &j| key(row(i), row(j)));
        let mut first = Vec::new();
        let mut entry = vec![0u32; n];
        for (k, &i) in order.iter().enumerate() {
            if k == 0 || key(row(order[k - 1]), row(i)).is_ne() {
                first.push(i);
            }
            entry[i] = (first.len() - 1) as u32;
        }
        Repeats { first, entry }
    }

    /// Every row its own entry.
    fn identity(n: usize) -> Self {
        Repeats {
            first: (0..n).collect(),
            entry: (0..n).map(|i| i as u32).collect(),
        }
    }

    /// How many distinct rows there are.
    pub fn distinct(&self) -> usize {
        self.first.len()
    }

    /// True when no row repeats another (then solving the rows in place needs no copying).
    pub fn all_distinct(&self) -> bool {
        self.first.len() == self.entry.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_rows_share_an_entry_whose_first_row_is_the_lowest() {
        let rows = [
            1.0, 2.0, /* 1 */ 3.0, 4.0, /* 2 */ 1.0, 2.0, /* 3 */ 3.0, 4.0,
            /* 4 */ 1.0, 2.0,
        ];
        let r = Repeats::of(&rows, 2);
        assert_eq!(r.distinct(), 2);
        assert!(!r.all_distinct());
        let (a, b) = (r.entry[0], r.entry[1]);
        assert_ne!(a, b);
        assert_eq!(r.entry, vec![a, b, a, b, a]);
        assert_eq!(r.first[a as usize], 0);
        assert_eq!(r.first[b as usize], 1);
    }

    #[test]
    fn rows_equal_only_up_to_sign_or_payload_stay_apart() {
        let nan2 = f64::from_bits(f64::NAN.to_bits() | 1);
        let rows = [0.0, -0.0, f64::NAN, nan2, f64::NAN];
        let r = Repeats::of(&rows, 1);
        assert_eq!(r.distinct(), 4, "{r:?}");
        assert_eq!(r.entry[2], r.entry[4]);
        assert_ne!(r.entry[0], r.entry[1]);
    }

    #[test]
    fn distinct_rows_are_each_their_own_entry() {
        let rows: Vec<f64> = (0..300).map(|i| i as f64 * 0.25).collect();
        let r = Repeats::of(&rows, 3);
        assert!(r.all_distinct());
        assert_eq!(r.distinct(), 100);
        // every row is the first of its entry
        for (i, &e) in r.entry.iter().enumerate() {
            assert_eq!(r.first[e as usize], i);
        }
        assert_eq!(Repeats::of(&[], 3).distinct(), 0);
        assert_eq!(Repeats::of(&[1.0, 2.0], 0).distinct(), 0);
        assert_eq!(Repeats::of(&[1.0, 2.0, 3.0], 3).entry, vec![0]);
    }
}
