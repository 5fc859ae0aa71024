//! A batch's results as NumPy files (`reconstruct --rgb-file X --out Y.npz`), for batches too
//! large to format and parse as text.
//!
//! An `.npz` is what `numpy.savez` writes: a zip archive (stored, not compressed) holding one
//! `.npy` per named array, so `numpy.load("Y.npz")["values"]` is an (N, L) float64 array. The
//! arrays are the fields of the JSON record, one entry per colour along the first axis (table in
//! [`solution_arrays`] and [`method_arrays`]); a `.npy` holds the spectra alone. Either file is
//! written whole or not at all ([`crate::core::partial_file`]).

use crate::core::error::{Error, Result};
use crate::core::methods::record::MethodRecord;
use crate::core::partial_file::{write_error, PartialFile};
#[cfg(doc)]
use crate::core::solve::record::SolutionRecord;
use crate::core::solve::record::{de2000, relative_residual, setup_notes, solution_notes};
use crate::core::solve::{Reachability, Setup, Solution};
use crate::core::spectra::colour_input::ColourInput;
use npyz::{DType, WriteOptions, WriterBuilder};
use rayon::prelude::*;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The numbers or words of one array, flattened in C order.
#[derive(Debug, Clone, PartialEq)]
pub enum ArrayData<'a> {
    /// float64 (`<f8`).
    F64(Vec<f64>),
    /// float64 (`<f8`), the rows of a matrix where they already are (a batch's spectra are
    /// written from the solutions, not first copied into one block).
    F64Rows(Vec<&'a [f64]>),
    /// int64 (`<i8`).
    I64(Vec<i64>),
    /// bool (`|b1`).
    Bool(Vec<bool>),
    /// Unicode text (`<U` as long as the longest).
    Text(Vec<String>),
}

/// One named array of an `.npz`.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedArray<'a> {
    /// The key `numpy.load` gives it.
    pub name: String,
    /// Its shape (`[]` for a scalar).
    pub shape: Vec<u64>,
    /// Its values, flattened in C order (as many as the shape's product).
    pub data: ArrayData<'a>,
}

impl<'a> NamedArray<'a> {
    fn new(name: &str, shape: &[usize], data: ArrayData<'a>) -> Self {
        Self {
            name: name.to_string(),
            shape: shape.iter().map(|&n| n as u64).collect(),
            data,
        }
    }

    /// Writes the array as one `.npy` file's bytes.
    fn write_npy<W: Write>(&self, w: W) -> std::io::Result<()> {
        match &self.data {
            ArrayData::F64(v) => write_values(w, "<f8", &self.shape, v),
            ArrayData::F64Rows(rows) => write_iter(
                w,
                "<f8",
                &self.shape,
                rows.iter().flat_map(|r| r.iter().copied()),
            ),
            ArrayData::I64(v) => write_values(w, "<i8", &self.shape, v),
            ArrayData::Bool(v) => write_values(w, "|b1", &self.shape, v),
            ArrayData::Text(v) => {
                let dtype = dtype(&format!("<U{}", text_width(v)));
                let mut out = WriteOptions::<str>::new()
                    .dtype(dtype)
                    .shape(&self.shape)
                    .writer(w)
                    .begin_nd()?;
                for s in v {
                    out.push(s)?;
                }
                out.finish()
            }
        }
    }

    /// An upper bound of the `.npy`'s size in bytes (header at most 4 KiB).
    fn size_bound(&self) -> u64 {
        let items = match &self.data {
            ArrayData::F64(v) => v.len() as u64 * 8,
            ArrayData::F64Rows(rows) => rows.iter().map(|r| r.len() as u64 * 8).sum(),
            ArrayData::I64(v) => v.len() as u64 * 8,
            ArrayData::Bool(v) => v.len() as u64,
            ArrayData::Text(v) => v.len() as u64 * text_width(v) as u64 * 4,
        };
        items + 4096
    }
}

/// The dtype a type string names (`<f8`, `|b1`, `<U10`).
fn dtype(text: &str) -> DType {
    DType::Plain(text.parse().expect("a valid type string"))
}

/// Writes `values` as one `.npy` of dtype `type_string` and shape `shape`: npyz writes the header,
/// then the little-endian bytes go out in blocks (npyz would write them one value at a time, which
/// was most of the time of a large batch's file).
fn write_values<W: Write, T: LittleEndian>(
    w: W,
    type_string: &str,
    shape: &[u64],
    values: &[T],
) -> std::io::Result<()> {
    write_iter(w, type_string, shape, values.iter().copied())
}

/// [`write_values`] for values given by an iterator (a matrix's rows in turn, where they are).
fn write_iter<W: Write, T: LittleEndian>(
    mut w: W,
    type_string: &str,
    shape: &[u64],
    values: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    WriteOptions::new_header_only()
        .dtype(dtype(type_string))
        .shape(shape)
        .writer(&mut w)
        .write_header_only()?;
    let mut block = Vec::with_capacity(BLOCK_VALUES * 8);
    for v in values {
        v.put(&mut block);
        if block.len() >= BLOCK_VALUES * 8 {
            w.write_all(&block)?;
            block.clear();
        }
    }
    w.write_all(&block)
}

/// Values per block of [`write_values`].
const BLOCK_VALUES: usize = 8192;

/// A value as the bytes of its `.npy` dtype (`<f8`, `<i8`, `|b1`).
trait LittleEndian: Copy {
    /// Appends the value's bytes.
    fn put(self, out: &mut Vec<u8>);
}

impl LittleEndian for f64 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl LittleEndian for i64 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl LittleEndian for bool {
    fn put(self, out: &mut Vec<u8>) {
        out.push(u8::from(self));
    }
}

/// numpy's fixed-width text (`<U`): as many UTF-32 units (chars) as the longest entry, at least 1.
fn text_width(v: &[String]) -> usize {
    v.iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0)
        .max(1)
}

/// Writes `arrays` as an `.npz` at `path`, whole or not at all.
pub fn write_npz(path: &Path, arrays: &[NamedArray<'_>]) -> Result<()> {
    let (partial, file) = PartialFile::create(path)?;
    let failed = |e: std::io::Error| write_error(path, e);
    let mut zip = zip::ZipWriter::new(BufWriter::new(file));
    for array in arrays {
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            // Zip64 only where an entry could pass 4 GiB, so small files stay plain zip.
            .large_file(array.size_bound() >= u64::from(u32::MAX));
        zip.start_file(npyz::npz::file_name_from_array_name(&array.name), options)
            .map_err(|e| write_error(path, e))?;
        if let ArrayData::Text(_) = array.data {
            // npyz writes text char by char: into memory, then into the entry (and its CRC) at once.
            let mut bytes = Vec::with_capacity(array.size_bound() as usize);
            array.write_npy(&mut bytes).map_err(failed)?;
            zip.write_all(&bytes).map_err(failed)?;
        } else {
            // Numbers go out in blocks already (`write_values`).
            array.write_npy(&mut zip).map_err(failed)?;
        }
    }
    let out = zip.finish().map_err(|e| write_error(path, e))?;
    let file = out.into_inner().map_err(|e| write_error(path, e.error()))?;
    partial.place(file)
}

/// Writes one array as a `.npy` at `path`, whole or not at all (its name is not stored).
pub fn write_npy(path: &Path, array: &NamedArray<'_>) -> Result<()> {
    let (partial, file) = PartialFile::create(path)?;
    let mut out = BufWriter::new(file);
    array
        .write_npy(&mut out)
        .map_err(|e| write_error(path, e))?;
    let file = out.into_inner().map_err(|e| write_error(path, e.error()))?;
    partial.place(file)
}

/// The spectra of a batch as one (N, L) float64 array named `values`.
pub fn spectra_array<'a>(spectra: &[&'a [f64]]) -> Result<NamedArray<'a>> {
    matrix("values", spectra)
}

/// The rows of a field of every record, as one (N, K) array (K the common length).
fn matrix<'a>(name: &str, rows: &[&'a [f64]]) -> Result<NamedArray<'a>> {
    let k = rows.first().map_or(0, |r| r.len());
    if let Some(i) = rows.iter().position(|r| r.len() != k) {
        return Err(Error::Mismatch {
            what: format!("{name} of batch row {}", i + 1),
            expected: k,
            found: rows[i].len(),
        });
    }
    Ok(NamedArray::new(
        name,
        &[rows.len(), k],
        ArrayData::F64Rows(rows.to_vec()),
    ))
}

/// The arrays every record has, first: `wavelengths_nm` (L,), then `values` (N, L), `target` and
/// `achieved` (N, C), from each record's (values, target, achieved).
fn grid_and_spectra<'a>(
    wavelengths_nm: &[f64],
    rows: impl Iterator<Item = (&'a [f64], &'a [f64], &'a [f64])>,
) -> Result<Vec<NamedArray<'a>>> {
    let (mut values, mut target, mut achieved) = (Vec::new(), Vec::new(), Vec::new());
    for (v, t, a) in rows {
        values.push(v);
        target.push(t);
        achieved.push(a);
    }
    Ok(vec![
        NamedArray::new(
            "wavelengths_nm",
            &[wavelengths_nm.len()],
            ArrayData::F64(wavelengths_nm.to_vec()),
        ),
        matrix("values", &values)?,
        matrix("target", &target)?,
        matrix("achieved", &achieved)?,
    ])
}

/// The solver's results as arrays, N = `solutions.len()`, L wavelengths, C channels: the fields
/// of each one's [`SolutionRecord`], computed by the same functions ([`relative_residual`],
/// [`de2000`], the notes), without building a record per colour (for a large batch that was the
/// larger part of the time).
///
/// | name | shape, dtype | what |
/// |------|--------------|------|
/// | `wavelengths_nm` | (L,) f8 | the grid |
/// | `values` | (N, L) f8 | the spectra |
/// | `target`, `achieved` | (N, C) f8 | the colour asked for, the colour the spectrum gives |
/// | `residual`, `relative_residual` | (N,) f8 | ‖target − achieved‖, and over ‖target‖ |
/// | `de2000` | (N,) f8 | ΔE2000 (three-channel spaces only; absent otherwise) |
/// | `steps` | (N,) i8 | correction steps |
/// | `status`, `spectrum_from` | (N,) U | as in the JSON record; `invalid` and `none` for a row of `invalid` (no colour: its numbers are NaN) |
/// | `reachability_decided` | (N,) b1 | whether reachability was decided for the row |
/// | `nearest_reachable` | (N, C) f8 | the reachable colour nearest the target (NaN where not decided) |
/// | `distance_to_reachable`, `distance_lower_bound` | (N,) f8 | (NaN where not decided) |
/// | `elapsed_s` | (N,) f8 | solver time per row |
/// | `notes` | (N,) U | the record's notes, one per line (an invalid row's: its reason) |
/// | `settings` | () U | the settings as JSON (`settings_json`) |
///
/// (NaN marks "not decided" only beside `reachability_decided`, which says so.)
pub fn solution_arrays<'a>(
    solutions: &'a [Solution],
    invalid: &[Option<String>],
    setup: &Setup,
    input: ColourInput,
    settings_json: &str,
) -> Result<Vec<NamedArray<'a>>> {
    let n = solutions.len();
    // A row that is no colour: status `invalid`, its reason as its note, no ΔE or time.
    let bad = |i: usize| invalid.get(i).and_then(Option::as_deref);
    let column = |f: &dyn Fn(&Solution) -> f64| solutions.iter().map(f).collect::<Vec<_>>();
    let channels = setup.space.channels();
    let grid = setup.settings.grid.wavelengths_nm();
    let rows = solutions
        .iter()
        .map(|s| (&s.values[..], &s.target.0[..], &s.achieved.0[..]));
    let mut arrays = grid_and_spectra(&grid, rows)?;
    arrays.extend([
        NamedArray::new("residual", &[n], ArrayData::F64(column(&|s| s.residual))),
        NamedArray::new(
            "relative_residual",
            &[n],
            ArrayData::F64(column(&relative_residual)),
        ),
    ]);
    // (ΔE2000 and the notes are the per-row work of this table: in parallel.)
    let de: Option<Vec<f64>> = solutions
        .par_iter()
        .enumerate()
        .map(|(i, s)| de2000(s, setup).map(|d| if bad(i).is_some() { f64::NAN } else { d }))
        .collect();
    if let Some(de) = de {
        arrays.push(NamedArray::new("de2000", &[n], ArrayData::F64(de)));
    }
    fn reach(s: &Solution) -> Option<&Reachability> {
        s.reachability.as_ref()
    }
    let nearest: Vec<f64> = solutions
        .iter()
        .flat_map(|s| match reach(s) {
            // (Every reachability's nearest colour has one value per channel.)
            Some(r) => r.nearest.clone(),
            None => vec![f64::NAN; channels],
        })
        .collect();
    // The settings' notes are the same for every row; each row adds its own.
    let setup_notes = setup_notes(setup, input);
    let notes = solutions
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let mut all = setup_notes.clone();
            match bad(i) {
                Some(why) => all.push(why.to_string()),
                None => all.extend(solution_notes(s)),
            }
            all.join("\n")
        })
        .collect();
    let names = |f: fn(&Solution) -> &'static str, invalid: &'static str| {
        solutions
            .iter()
            .enumerate()
            .map(|(i, s)| if bad(i).is_some() { invalid } else { f(s) }.to_string())
            .collect::<Vec<_>>()
    };
    arrays.extend([
        NamedArray::new(
            "steps",
            &[n],
            ArrayData::I64(solutions.iter().map(|s| s.steps as i64).collect()),
        ),
        NamedArray::new(
            "status",
            &[n],
            ArrayData::Text(names(|s| s.status.name(), "invalid")),
        ),
        NamedArray::new(
            "spectrum_from",
            &[n],
            ArrayData::Text(names(|s| s.finish.name(), "none")),
        ),
        NamedArray::new(
            "reachability_decided",
            &[n],
            ArrayData::Bool(solutions.iter().map(|s| reach(s).is_some()).collect()),
        ),
        NamedArray::new("nearest_reachable", &[n, channels], ArrayData::F64(nearest)),
        NamedArray::new(
            "distance_to_reachable",
            &[n],
            ArrayData::F64(column(&|s| reach(s).map_or(f64::NAN, |r| r.distance))),
        ),
        NamedArray::new(
            "distance_lower_bound",
            &[n],
            ArrayData::F64(column(&|s| {
                reach(s).map_or(f64::NAN, |r| r.distance_lower_bound)
            })),
        ),
        NamedArray::new(
            "elapsed_s",
            &[n],
            ArrayData::F64(
                solutions
                    .iter()
                    .enumerate()
                    .map(|(i, s)| bad(i).map_or(s.elapsed.as_secs_f64(), |_| f64::NAN))
                    .collect(),
            ),
        ),
        NamedArray::new("notes", &[n], ArrayData::Text(notes)),
        NamedArray::new(
            "settings",
            &[],
            ArrayData::Text(vec![settings_json.to_string()]),
        ),
    ]);
    Ok(arrays)
}

/// A reference method's records as arrays: `wavelengths_nm`, `values`, `target`, `achieved`,
/// `residual`, `de2000`, `elapsed_s` as for the solver ([`solution_arrays`]), `iterations` (N,) i8,
/// `converged` (N,) b1, and the scalars `method`, `settings` and `frame` (U).
pub fn method_arrays(records: &[MethodRecord]) -> Result<Vec<NamedArray<'_>>> {
    let n = records.len();
    let column = |f: fn(&MethodRecord) -> f64| records.iter().map(f).collect::<Vec<_>>();
    let first = records.first();
    let scalar = |name: &str, f: fn(&MethodRecord) -> String| {
        NamedArray::new(
            name,
            &[],
            ArrayData::Text(vec![first.map(f).unwrap_or_default()]),
        )
    };
    let grid = first.map_or(&[][..], |r| &r.wavelengths_nm[..]);
    let rows = records
        .iter()
        .map(|r| (&r.values[..], &r.target[..], &r.achieved[..]));
    let mut arrays = grid_and_spectra(grid, rows)?;
    arrays.extend([
        NamedArray::new("residual", &[n], ArrayData::F64(column(|r| r.residual))),
        NamedArray::new("de2000", &[n], ArrayData::F64(column(|r| r.de2000))),
        NamedArray::new(
            "iterations",
            &[n],
            ArrayData::I64(records.iter().map(|r| r.iterations as i64).collect()),
        ),
        NamedArray::new(
            "converged",
            &[n],
            ArrayData::Bool(records.iter().map(|r| r.converged).collect()),
        ),
        NamedArray::new("elapsed_s", &[n], ArrayData::F64(column(|r| r.elapsed_s))),
        scalar("method", |r| r.method.clone()),
        scalar("settings", |r| r.settings.clone()),
        scalar("frame", |r| r.frame.clone()),
    ]);
    Ok(arrays)
}

#[cfg(test)]
mod tests {
    use super::{write_npz, ArrayData, NamedArray};

    /// A small `.npz` stays plain zip (readers without Zip64 read it): no entry's local header
    /// asks for version 4.5 or carries the Zip64 extra field (id 0x0001).
    #[test]
    fn small_files_are_plain_zip() {
        let dir = std::env::temp_dir().join(format!("metamer-npz-plain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("small.npz");
        let arrays = [
            NamedArray::new("values", &[2, 3], ArrayData::F64(vec![0.5; 6])),
            NamedArray::new("status", &[2], ArrayData::Text(vec!["converged".into(); 2])),
        ];
        write_npz(&path, &arrays).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
        let mut headers = 0;
        for at in 0..bytes.len() - 30 {
            if bytes[at..at + 4] != [0x50, 0x4b, 0x03, 0x04] {
                continue;
            }
            headers += 1;
            assert!(u16_at(at + 4) < 45, "version needed {}", u16_at(at + 4));
            let (name, extra) = (u16_at(at + 26) as usize, u16_at(at + 28) as usize);
            let mut k = at + 30 + name;
            while k + 4 <= at + 30 + name + extra {
                assert_ne!(u16_at(k), 0x0001, "a Zip64 extra field");
                k += 4 + u16_at(k + 2) as usize;
            }
        }
        assert_eq!(headers, arrays.len());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The bound that sizes the writer's buffer and decides Zip64 (past 4 GiB) holds every kind of
    /// array: at least the `.npy` written, at most its 4 KiB header allowance more. (Only a file
    /// past 4 GiB would show a wrong bound otherwise.)
    #[test]
    fn the_size_bound_holds_each_kind_of_array() {
        let row = [0.5f64; 100];
        let words: Vec<String> = (0..1000)
            .map(|k| ["converged", "stalled", "ü"][k % 3].to_string())
            .collect();
        for array in [
            NamedArray::new("f", &[500, 2], ArrayData::F64(vec![1.0; 1000])),
            NamedArray::new("r", &[10, 100], ArrayData::F64Rows(vec![&row; 10])),
            NamedArray::new("i", &[1000], ArrayData::I64(vec![-3; 1000])),
            NamedArray::new("b", &[10_000], ArrayData::Bool(vec![true; 10_000])),
            NamedArray::new("t", &[1000], ArrayData::Text(words.clone())),
        ] {
            let mut bytes = Vec::new();
            array.write_npy(&mut bytes).unwrap();
            let (bound, written) = (array.size_bound(), bytes.len() as u64);
            assert!(
                bound >= written && bound <= written + 4096,
                "{}: bound {bound}, written {written}",
                array.name
            );
        }
    }
}
