//! Colours from a NumPy `.npy` file (`reconstruct --rgb-file colours.npy`): a batch with no text to
//! parse.
//!
//! The array holds colours of C numbers along its last axis: a table (N, C), one colour (C,), or
//! an image (H, W, C) or any other (…, C), whose leading shape [`colour_array_shaped`] gives back;
//! its dtype float64 or float32 (either byte order; float32 is widened exactly), in C or Fortran
//! order. What the numbers mean, and how many a row must have, is the caller's (as for
//! [`super::colour_rows`]). Anything else (integers, strings, a structured or pickled array, a
//! scalar, no colour, a file that ends early) is refused with what was found.
//!
//! The header is a Python literal, which npyz parses with a backtracking grammar: brackets nested
//! a few dozen deep took it half a minute on a 200-byte file (found by the fuzz target `rgb_npy`).
//! A real header is a dict holding a shape tuple, two deep, so a header nested deeper than
//! [`MAX_HEADER_DEPTH`] is refused before npyz reads it ([`header_depth`]).

use crate::core::error::{Error, Result};
use npyz::{DType, NpyFile, Order, TypeChar};

/// How deep brackets may nest in a header: 2 for any array of plain numbers (the dict, the shape
/// tuple), 4 for a structured dtype (a list of field tuples with their shapes), with room.
pub const MAX_HEADER_DEPTH: usize = 6;

/// The deepest nesting of `(`, `[` and `{` in the header of a `.npy` file's bytes, or `None` when
/// the bytes do not begin as one (npyz then says what is wrong).
///
/// The format: the magic `\x93NUMPY`, a major and a minor version byte, the header's length
/// (2 bytes little-endian in version 1, 4 in versions 2 and 3), then the header's text. Brackets
/// inside quoted strings count too, which can only refuse more.
pub fn header_depth(bytes: &[u8]) -> Option<usize> {
    let rest = bytes.strip_prefix(b"\x93NUMPY")?;
    let (&major, rest) = rest.split_first()?;
    let rest = rest.get(1..)?;
    let (len, header) = match major {
        1 => (
            u16::from_le_bytes(rest.get(..2)?.try_into().ok()?) as usize,
            &rest[2..],
        ),
        _ => (
            u32::from_le_bytes(rest.get(..4)?.try_into().ok()?) as usize,
            &rest[4..],
        ),
    };
    let header = &header[..len.min(header.len())];
    let (mut depth, mut deepest) = (0usize, 0usize);
    for &b in header {
        match b {
            b'(' | b'[' | b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Some(deepest)
}

/// A message of several lines (npyz's header parser draws the place of a syntax error over
/// several) as one: its first line and its last, which says what was expected.
fn one_line(message: &str) -> String {
    let lines: Vec<&str> = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    match lines[..] {
        [] => String::new(),
        [only] => only.to_string(),
        [first, .., last] => format!("{first} … {}", last.trim_start_matches("= ")),
    }
}

/// The colours of a `.npy` file's bytes, one row each, in array order.
pub fn colour_array(bytes: &[u8]) -> Result<Vec<Vec<f64>>> {
    colour_array_shaped(bytes).map(|(rows, _)| rows)
}

/// The colours of a `.npy` array of any shape (…, C) — a table (N, C), one colour (C,), an image
/// (H, W, C) — one row each in C order of the leading axes, and those axes' shape (`[]` for one
/// colour, `[N]`, `[H, W]`), so results can be given back in the input's shape.
pub fn colour_array_shaped(bytes: &[u8]) -> Result<(Vec<Vec<f64>>, Vec<usize>)> {
    let bad = |why: String| Error::BadArgument(why);
    if let Some(depth) = header_depth(bytes).filter(|&d| d > MAX_HEADER_DEPTH) {
        return Err(bad(format!(
            "not a NumPy .npy array: its header nests brackets {depth} deep (a NumPy header is a \
             dict holding a shape tuple, 2 deep)"
        )));
    }
    let file = NpyFile::new(bytes).map_err(|e| {
        bad(format!(
            "not a NumPy .npy array: {}",
            one_line(&e.to_string())
        ))
    })?;
    let shape = file.shape().to_vec();
    let Some((&columns, lead)) = shape.split_last() else {
        return Err(bad(
            "a scalar array: colours have their channels along the last axis, shape (…, C)".into(),
        ));
    };
    let rows = lead
        .iter()
        .try_fold(1u64, |n, &d| n.checked_mul(d))
        .unwrap_or(u64::MAX);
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
    let lead: Vec<usize> = lead.iter().map(|&d| d as usize).collect();
    // Element (i, j), i the row's C-order index over the leading axes and j the channel, is at
    // i·C + j in C order. In Fortran order the first axis varies fastest: the row's own index
    // over the leading axes in that order, f(i) = Σ_d i_d·Π_{e<d} n_e, plus j·N.
    let strides: Vec<usize> = lead
        .iter()
        .scan(1, |stride, &n| {
            let s = *stride;
            *stride *= n;
            Some(s)
        })
        .collect();
    let fortran = |i: usize| {
        let (mut rest, mut at) = (i, 0);
        for (&n, &stride) in lead.iter().zip(&strides).rev() {
            at += (rest % n) * stride;
            rest /= n;
        }
        at
    };
    let rows_out = (0..rows)
        .map(|i| {
            (0..columns)
                .map(|j| match order {
                    Order::C => values[i * columns + j],
                    Order::Fortran => values[j * rows + fortran(i)],
                })
                .collect()
        })
        .collect();
    Ok((rows_out, lead))
}
