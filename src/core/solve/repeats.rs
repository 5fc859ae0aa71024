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
//! How: each row's bits hashed (in parallel, in chunks that each first check a cancel flag),
//! the (hash, row) pairs sorted, `O(n log n)` on 16-byte keys, and each run of equal hashes split
//! into groups of rows whose bits are equal (a hash collision only splits a run further, so it
//! can never merge two different rows). Each group is one entry, numbered in that order, and its
//! first row (the lowest index) is the one solved. Memory while grouping: the (hash, row) pairs,
//! 16 bytes per row (twice that while they are gathered from the workers), the entry of each row,
//! 4 bytes, and the first row of each entry, 8.

use rayon::prelude::*;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows hashed per parallel chunk (between two cancel checks).
const CHUNK: usize = 1 << 16;

/// The distinct rows of a batch (n rows of `width` numbers) and the entry of each row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Repeats {
    /// For each entry, the index of its first row.
    pub first: Vec<usize>,
    /// For each row, its entry (an index into `first`); empty for a batch of more than 2³² rows,
    /// each then its own entry.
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
        Self::of_cancellable(values, width, &AtomicBool::new(false)).expect("never cancelled")
    }

    /// [`Repeats::of`], or None as soon as `cancel` is seen raised (checked between chunks of
    /// rows), so a caller can stop a large batch while its rows are still being grouped.
    pub fn of_cancellable(values: &[f64], width: usize, cancel: &AtomicBool) -> Option<Self> {
        let n = values.len().checked_div(width).unwrap_or(0);
        if n > u32::MAX as usize || n < 2 {
            return Some(Self::identity(n));
        }
        let row = |i: usize| &values[i * width..(i + 1) * width];
        let bits_equal = |i: usize, j: usize| {
            row(i)
                .iter()
                .zip(row(j))
                .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        let hashed: Option<Vec<Vec<(u64, u32)>>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                Some(
                    (c * CHUNK..((c + 1) * CHUNK).min(n))
                        .map(|i| {
                            let mut h = DefaultHasher::new();
                            for v in row(i) {
                                v.to_bits().hash(&mut h);
                            }
                            (h.finish(), i as u32)
                        })
                        .collect(),
                )
            })
            .collect();
        let mut order: Vec<(u64, u32)> = hashed?.into_iter().flatten().collect();
        // (By hash, then by row: within a run of one hash the rows keep their order.)
        order.par_sort_unstable();
        if cancel.load(Ordering::Relaxed) {
            return None;
        }
        let mut first = Vec::new();
        let mut entry = vec![0u32; n];
        let mut run_start = 0;
        let mut runs = 0usize;
        while run_start < n {
            runs += 1;
            if runs.is_multiple_of(CHUNK) && cancel.load(Ordering::Relaxed) {
                return None;
            }
            let hash = order[run_start].0;
            let run_end = order[run_start..]
                .iter()
                .position(|&(h, _)| h != hash)
                .map_or(n, |k| run_start + k);
            // The groups of this run: usually one; more only where different rows collide.
            let groups_from = first.len();
            for &(_, i) in &order[run_start..run_end] {
                let i = i as usize;
                let e = (groups_from..first.len())
                    .find(|&e| bits_equal(first[e], i))
                    .unwrap_or_else(|| {
                        first.push(i);
                        first.len() - 1
                    });
                entry[i] = e as u32;
            }
            run_start = run_end;
        }
        Some(Repeats { first, entry })
    }

    /// Every row its own entry (beyond 2³² rows, `entry` is left empty: no `u32` numbers them,
    /// and [`Repeats::all_distinct`] says there is nothing to copy).
    fn identity(n: usize) -> Self {
        Repeats {
            first: (0..n).collect(),
            entry: if n > u32::MAX as usize {
                Vec::new()
            } else {
                (0..n).map(|i| i as u32).collect()
            },
        }
    }

    /// How many distinct rows there are.
    pub fn distinct(&self) -> usize {
        self.first.len()
    }

    /// True when no row repeats another (then solving the rows in place needs no copying).
    pub fn all_distinct(&self) -> bool {
        self.entry.is_empty() || self.first.len() == self.entry.len()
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
    fn a_raised_cancel_flag_stops_the_grouping() {
        let rows = vec![0.5; 3 * 1000];
        assert!(Repeats::of_cancellable(&rows, 3, &AtomicBool::new(true)).is_none());
        let r = Repeats::of_cancellable(&rows, 3, &AtomicBool::new(false)).unwrap();
        assert_eq!((r.distinct(), r.first[0]), (1, 0));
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
