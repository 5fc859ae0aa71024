//! Monochromatic slices of a whole image written as greyscale PNGs, one per wavelength, streamed
//! row by row: no plane of the image is ever held, only the solved palette (a few values per
//! distinct colour) and one block of rows.
//!
//! **Two ways to solve**, chosen by what the palette would cost. With few wavelengths the whole
//! image's palette is solved once and kept, one value per colour and wavelength. When that would
//! exceed [`palette_budget`] (1.5 × the decoded image, at least 16 MiB; e.g. all 81 slices of a
//! 2.1 M-colour photo would keep 0.68 GB), the slices are solved block of rows by block of rows
//! instead, like a cube, so memory does not grow with the number of wavelengths; a colour seen in
//! several blocks is then solved once per block.
//!
//! A sample is the slice value divided by a common `white`, clipped to [0, 1] and quantised to 8
//! or 16 bits: code = round(min(max(S(λ) / white, 0), 1) · (2ᵇ − 1)). The scale is linear (the PNG
//! carries gAMA = 1.0, so a viewer that honours it shows the light as it is) and the same for every
//! wavelength, so slices compare with each other; by default `white` is the 99th percentile of the
//! slice values, so that a few saturated lights do not darken everything else. Each PNG also carries
//! `wavelength_nm` and `white` in tEXt chunks, which make the codes values again.
//!
//! Nothing is half-written: every file goes to a hidden temporary name beside its target and is
//! renamed only when all of them are complete ([`crate::core::export::partial_file`]); on any error or
//! cancel the temporaries are removed.

use crate::core::error::{Error, Result};
use crate::core::export::partial_file::{write_error, PartialFile};
use crate::core::image::distinct::{Palette, View};
use crate::core::image::engine::{scale_invariant, solve_palette, solve_view, Reading, Solved};
use crate::core::image::linear::LinearImage;
use crate::core::solve::control::Control;
use crate::core::solve::reconstruct::Setup;
use rayon::prelude::*;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// 8- or 16-bit samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// 0–255.
    Eight,
    /// 0–65535.
    Sixteen,
}

impl Depth {
    /// Reads `8` or `16`.
    pub fn parse(bits: u32) -> Result<Self> {
        match bits {
            8 => Ok(Self::Eight),
            16 => Ok(Self::Sixteen),
            _ => Err(Error::BadArgument(format!(
                "--bits must be 8 or 16, got {bits}"
            ))),
        }
    }

    fn max(self) -> f32 {
        match self {
            Self::Eight => 255.0,
            Self::Sixteen => 65535.0,
        }
    }
}

/// What an export wrote and found.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceExport {
    /// The files, one per wavelength, in the order asked.
    pub files: Vec<PathBuf>,
    /// The value written as full scale.
    pub white: f32,
    /// Distinct colours solved (summed over blocks when solved by blocks).
    pub colours: usize,
    /// True when the palette would have exceeded [`palette_budget`] and rows were solved by blocks.
    pub by_blocks: bool,
    /// Pixels per status: converged, step cap, stalled, infeasible, invalid (written as 0).
    pub counts: [usize; 5],
    /// The first few invalid pixels (x, y), for the message.
    pub invalid_pixels: Vec<(usize, usize)>,
}

/// The file name of the slice at `nm`: `slice_550nm.png`, `slice_552.5nm.png`.
pub fn slice_file_name(nm: f64) -> String {
    format!("slice_{nm}nm.png")
}

/// Checks that every wavelength is finite and inside the grid.
pub fn check_wavelengths(setup: &Setup, wavelengths_nm: &[f64]) -> Result<()> {
    let grid = &setup.settings.grid;
    if wavelengths_nm.is_empty() {
        return Err(Error::BadArgument("no wavelength given".into()));
    }
    for (i, &nm) in wavelengths_nm.iter().enumerate() {
        if wavelengths_nm[..i]
            .iter()
            .any(|&o| slice_file_name(o) == slice_file_name(nm))
        {
            return Err(Error::BadArgument(format!(
                "wavelength {nm} nm is given twice"
            )));
        }
        if !(nm.is_finite() && nm >= grid.start_nm() && nm <= grid.end_nm()) {
            return Err(Error::BadArgument(format!(
                "wavelength {nm} nm is outside the grid {}–{} nm",
                grid.start_nm(),
                grid.end_nm()
            )));
        }
    }
    Ok(())
}

/// A file sink that remembers its first I/O error and syncs the file when dropped. The PNG encoder
/// writes its last chunk and IEND from its own `Drop`, where errors are dropped; this keeps them,
/// so a full disk cannot pass a truncated PNG for a complete one.
struct CheckedFile {
    file: BufWriter<File>,
    error: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl CheckedFile {
    fn record<T>(&self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r {
            if let Ok(mut slot) = self.error.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }
        r
    }
}

impl Write for CheckedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.file.write(buf);
        self.record(r)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.file.flush();
        self.record(r)
    }
}

impl Drop for CheckedFile {
    fn drop(&mut self) {
        let r = self
            .file
            .flush()
            .and_then(|()| self.file.get_ref().sync_all());
        let _ = self.record(r);
    }
}

/// The most bytes of kept values for which the whole image's palette is solved at once.
pub fn palette_budget(image: &LinearImage) -> usize {
    (image.data.bytes() * 3 / 2).max(16 << 20)
}

/// The 99th percentile of the slice values over at most ~100 000 evenly spaced pixels.
fn sampled_white(setup: &Setup, image: &LinearImage, solved: &Solved) -> f32 {
    let n = solved.palette.view.len();
    let every = (n / 100_000).max(1);
    let mut out = vec![0.0f32; solved.reading.len()];
    let mut v = Vec::new();
    for j in (0..n).step_by(every) {
        if solved
            .read_pixel(setup, image, j, &mut out)
            .status
            .is_some()
        {
            v.extend(out.iter().copied().filter(|x| x.is_finite()));
        }
    }
    // (1 when nothing is positive: an all-black image writes as black.)
    crate::core::image::slices::quantile(v, 0.99)
        .filter(|&x| x > 0.0)
        .unwrap_or(1.0)
}

/// Writes one PNG per wavelength of the whole `image` into `dir`; `white` fixes the full scale
/// (else the 99th percentile). Progress: solving to 90 %, writing the rest.
pub fn write_slice_pngs(
    setup: &Setup,
    image: &LinearImage,
    wavelengths_nm: &[f64],
    dir: &Path,
    depth: Depth,
    white: Option<f32>,
    control: &Control,
) -> Result<SliceExport> {
    let budget = palette_budget(image);
    write_slice_pngs_within(
        setup,
        image,
        wavelengths_nm,
        dir,
        depth,
        white,
        budget,
        control,
    )
}

/// [`write_slice_pngs`] with the palette budget given (bytes of kept values; 0 always solves by
/// blocks of rows).
#[allow(clippy::too_many_arguments)]
pub fn write_slice_pngs_within(
    setup: &Setup,
    image: &LinearImage,
    wavelengths_nm: &[f64],
    dir: &Path,
    depth: Depth,
    white: Option<f32>,
    budget: usize,
    control: &Control,
) -> Result<SliceExport> {
    check_wavelengths(setup, wavelengths_nm)?;
    if let Some(w) = white {
        if !(w.is_finite() && w > 0.0) {
            return Err(Error::BadTolerance {
                name: "white",
                value: w as f64,
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))?;
    let files: Vec<PathBuf> = wavelengths_nm
        .iter()
        .map(|&nm| dir.join(slice_file_name(nm)))
        .collect();
    // Open every temporary first: an unwritable folder or a folder target fails before any
    // solving.
    let mut partials = Vec::with_capacity(files.len());
    let mut sinks = Vec::with_capacity(files.len());
    let mut errors = Vec::with_capacity(files.len());
    for file in &files {
        let (partial, f) = PartialFile::create(file)?;
        partials.push(partial);
        let error = std::sync::Arc::new(std::sync::Mutex::new(None));
        errors.push(error.clone());
        sinks.push(Some(CheckedFile {
            file: BufWriter::new(f),
            error,
        }));
    }
    let solve_control = Control {
        cancel: control.cancel,
        progress: &|p| (control.progress)(0.9 * p),
    };
    let reading = Reading::at_wavelengths(&setup.settings.grid, wavelengths_nm);
    let palette = Palette::of(image, View::whole(image), scale_invariant(setup));
    let whole = if palette.len() * reading.len() * 4 <= budget {
        Some(solve_palette(
            setup,
            palette,
            reading.clone(),
            false,
            &solve_control,
        )?)
    } else {
        drop(palette);
        None
    };
    let white = match (white, &whole) {
        (Some(w), _) => w,
        (None, Some(solved)) => sampled_white(setup, image, solved),
        (None, None) => {
            // A strided preview of about 100 000 pixels gives the percentile before any row is written.
            let stride = ((image.len() as f64 / 1e5).sqrt().ceil() as usize).max(1);
            let preview = solve_view(
                setup,
                image,
                View::strided(image, stride),
                reading.clone(),
                false,
                &control.silent(),
            )?;
            sampled_white(setup, image, &preview)
        }
    };

    let mut writers = Vec::with_capacity(files.len());
    for (i, sink) in sinks.iter_mut().enumerate() {
        let mut enc = png::Encoder::new(
            sink.take().unwrap(),
            image.width as u32,
            image.height as u32,
        );
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(match depth {
            Depth::Eight => png::BitDepth::Eight,
            Depth::Sixteen => png::BitDepth::Sixteen,
        });
        enc.set_compression(png::Compression::Fast);
        enc.set_source_gamma(png::ScaledFloat::new(1.0));
        let err = |e: png::EncodingError| write_error(&files[i], e);
        enc.add_text_chunk("wavelength_nm".into(), wavelengths_nm[i].to_string())
            .map_err(err)?;
        enc.add_text_chunk("white".into(), white.to_string())
            .map_err(err)?;
        enc.add_text_chunk(
            "Software".into(),
            format!(
                "metamer {}: S(lambda) / white, linear",
                env!("CARGO_PKG_VERSION")
            ),
        )
        .map_err(err)?;
        let w = enc.write_header().map_err(err)?;
        writers.push(w.into_stream_writer().map_err(err)?);
    }

    let (w, h, k) = (image.width, image.height, wavelengths_nm.len());
    let bytes_per = if depth == Depth::Eight { 1 } else { 2 };
    let full = depth.max();
    const ROWS: usize = 32;
    let whole_colours = whole.as_ref().map(Solved::colours);
    let mut block_colours = 0usize;
    let mut counts = [0usize; 5];
    let mut invalid_pixels = Vec::new();
    for y0 in (0..h).step_by(ROWS) {
        if control.cancelled() {
            return Err(Error::Cancelled);
        }
        let rows = ROWS.min(h - y0);
        let block_solved;
        let solved = match &whole {
            Some(s) => s,
            None => {
                block_solved = solve_view(
                    setup,
                    image,
                    View::rows(image, y0, rows),
                    reading.clone(),
                    false,
                    &control.silent(),
                )?;
                &block_solved
            }
        };
        if whole.is_none() {
            block_colours += solved.colours();
        }
        // View pixel of image pixel (x, y): the whole image's, or the block's.
        let first_row = solved.palette.view.y0;
        // Rows in parallel: each gives its bytes per wavelength and its status counts.
        // Per row: its bytes per wavelength, its status counts, the x of its first invalid pixels.
        type Row = (Vec<Vec<u8>>, [usize; 5], Vec<usize>);
        let block: Vec<Row> = (y0..y0 + rows)
            .into_par_iter()
            .map(|y| {
                let mut out = vec![Vec::with_capacity(w * bytes_per); k];
                let mut values = vec![0.0f32; k];
                let mut counts = [0usize; 5];
                let mut invalid = Vec::new();
                for x in 0..w {
                    let o = solved.read_pixel(setup, image, (y - first_row) * w + x, &mut values);
                    counts[crate::core::image::engine::status_slot(o.status)] += 1;
                    if o.status.is_none() && invalid.len() < 10 {
                        invalid.push(x);
                    }
                    for (plane, v) in out.iter_mut().zip(&values) {
                        let code = ((v / white).clamp(0.0, 1.0) * full).round();
                        let code = if code.is_finite() { code } else { 0.0 };
                        if depth == Depth::Eight {
                            plane.push(code as u8);
                        } else {
                            plane.extend((code as u16).to_be_bytes());
                        }
                    }
                }
                (out, counts, invalid)
            })
            .collect();
        for (r, (planes, c, invalid)) in block.into_iter().enumerate() {
            for (s, n) in counts.iter_mut().zip(c) {
                *s += n;
            }
            for x in invalid {
                if invalid_pixels.len() < 10 {
                    invalid_pixels.push((x, y0 + r));
                }
            }
            for (i, (writer, row)) in writers.iter_mut().zip(planes).enumerate() {
                writer
                    .write_all(&row)
                    .map_err(|e| write_error(&files[i], e))?;
            }
        }
        let done = (y0 + rows) as f32 / h as f32;
        (control.progress)(if whole.is_some() {
            0.9 + 0.1 * done
        } else {
            done
        });
    }
    for (i, writer) in writers.into_iter().enumerate() {
        writer.finish().map_err(|e| write_error(&files[i], e))?;
    }
    // (Every encoder and its file are dropped by now: flushed, IEND written, synced.)
    for (i, error) in errors.iter().enumerate() {
        if let Some(why) = error.lock().ok().and_then(|e| e.clone()) {
            return Err(write_error(&files[i], why));
        }
    }
    for partial in partials {
        partial.place_closed()?;
    }
    Ok(SliceExport {
        files,
        white,
        colours: whole_colours.unwrap_or(block_colours),
        by_blocks: whole_colours.is_none(),
        counts,
        invalid_pixels,
    })
}
