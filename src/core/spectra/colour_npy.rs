//! Colours from a NumPy `.npy` file (`reconstruct --rgb-file colours.npy`): a batch with no text to
//! parse.
//!
//! The array is N colours of C numbers each, shape (N, C), or one colour, shape (C,); its dtype
//! float64 or float32 (either byte order; float32 is widened exactly), in C or Fortran order. What
//! the numbers mean, and how many a row must have, is the caller's (as for [`super::colour_rows`]).
//! Anything else (integers, strings, a structured or pickled array, three or more dimensions, no
//! colour, a file that ends early) is refused with what was found.

use crate::core::error::{Error, Result};
use npyz::{DType, NpyFile, Order, TypeChar};

/// The colours of a `.npy` file's bytes, one row each, in array order.
pub fn colour_array(bytes: &[u8]) -> Result<Vec<Vec<f64>>> {
    let bad = |why: String| Error::BadArgument(why);
    let file = NpyFile::new(bytes).map_err(|e| bad(format!("not a NumPy .npy array: {e}")))?;
    let shape = file.shape().to_vec();
    let (rows, columns) = match shape[..] {
        [c] => (1, c),
        [n, c] => (n, c),
        _ => {
            return Err(bad(format!(
                "an array of shape {shape:?}: colours are one row per colour, shape (N, C), or one \
                 colour, shape (C,)"
            )))
        }
    };
    if rows == 0 || columns == 0 {
        return Err(bad(format!("an array of shape {shape:?} holds no colour")));
    }
    let order = file.order();
    let dtype = file.dtype();
    let size = match &dtype {
        DType::Plain(t) if t.type_char() == TypeChar::Float => t.size_field(),
        _ => 0,
    };
    // A header can claim any shape: check it against the bytes there are before allocating.
    let needed = rows.checked_mul(columns).and_then(|n| n.checked_mul(size));
    if size > 0 && needed.is_none_or(|n| n > bytes.len() as u64) {
        return Err(bad(format!(
            "the array's data is cut short: shape {shape:?} of {size}-byte numbers needs more \
             than the file's {} bytes",
            bytes.len()
        )));
    }
    let ends_early = |e: std::io::Error| bad(format!("the array's data is cut short: {e}"));
    let values: Vec<f64> = match size {
        8 => file.into_vec::<f64>().map_err(ends_early)?,
        4 => file
            .into_vec::<f32>()
            .map_err(ends_early)?
            .into_iter()
            .map(f64::from)
            .collect(),
        _ => {
            return Err(bad(format!(
                "an array of dtype {}: colours are float64 or float32 (e.g. \
                 `numpy.save(path, rgb.astype(numpy.float64))`)",
                dtype.descr()
            )))
        }
    };
    let (rows, columns) = (rows as usize, columns as usize);
    // Element (i, j) is at i·C + j in C order, at j·N + i in Fortran order.
    Ok((0..rows)
        .map(|i| {
            (0..columns)
                .map(|j| match order {
                    Order::C => values[i * columns + j],
                    Order::Fortran => values[j * rows + i],
                })
                .collect()
        })
        .collect())
}
