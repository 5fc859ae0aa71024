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
//! renamed only when all of them are complete ([`crate::core::partial_file`]); on any error or
//! cancel the temporaries are removed.

use crate::core::error::{Error, Result};
use crate::core::image::distinct::{Palette, View};
use crate::core::image::engine::{scale_invariant, solve_palette, solve_view, Reading, Solved};
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::StatusCounts;
use crate::core::partial_file::{write_error, PartialFile};
use crate::core::solve::control::Control;
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::grid::WavelengthGrid;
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
    pub counts: StatusCounts,
    /// The first few invalid pixels (x, y), for the message.
    pub invalid_pixels: Vec<(usize, usize)>,
}

/// The file name of the slice at `nm`: `slice_550nm.png`, `slice_552.5nm.png`.
pub fn slice_file_name(nm: f64) -> String {
    format!("slice_{nm}nm.png")
}

/// Checks that every wavelength is finite and inside the grid.
pub fn check_wavelengths(setup: &Setup, wavelengths_nm: &[f64]) -> Result<()> {
    check_wavelengths_on(&setup.settings.grid, wavelengths_nm)
}

/// [`check_wavelengths`] on a grid (the explorer checks what is typed before anything is solved).
pub fn check_wavelengths_on(grid: &WavelengthGrid, wavelengths_nm: &[f64]) -> Result<()> {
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

/// What a user should know about how the wavelengths are read: one between two grid samples is
/// read by linear interpolation between them (the slice is not a sample of the solve), e.g.
/// "452 nm lies between the grid's samples 450 and 455 nm: read by linear interpolation".
pub fn wavelength_notes(grid: &WavelengthGrid, wavelengths_nm: &[f64]) -> Vec<String> {
    wavelengths_nm
        .iter()
        .filter_map(|&nm| {
            let at = (nm - grid.start_nm()) / grid.step_nm();
            let below = at.floor();
            // (Within 1e-9 of a sample is that sample: 552.5 on a 2.5 nm grid is exact.)
            if (at - at.round()).abs() <= 1e-9 || below < 0.0 || below + 1.0 >= grid.len() as f64 {
                return None;
            }
            let lo = grid.wavelength_nm(below as usize);
            let hi = grid.wavelength_nm(below as usize + 1);
            Some(format!(
                "{nm} nm lies between the grid's samples {lo} and {hi} nm: read by linear \
                 interpolation"
            ))
        })
        .collect()
}

/// Reads a comma-separated list of wavelengths, nm, as typed ("450, 550, 650"): every item a
/// number, at least one, each checked against the grid ([`check_wavelengths_on`]). The error
/// names the item ("`abc` is not a wavelength in nm").
pub fn parse_wavelengths(text: &str, grid: &WavelengthGrid) -> Result<Vec<f64>> {
    let items: Vec<&str> = text
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    let values = items
        .iter()
        .map(|p| {
            p.parse::<f64>()
                .map_err(|_| Error::BadArgument(format!("`{p}` is not a wavelength in nm")))
        })
        .collect::<Result<Vec<f64>>>()?;
    check_wavelengths_on(grid, &values)?;
    Ok(values)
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

/// What to write: the slices of one image at some wavelengths, into a folder.
#[derive(Clone, Copy)]
pub struct SliceRequest<'a> {
    /// The problem each pixel is solved under.
    pub setup: &'a Setup,
    /// The whole image.
    pub image: &'a LinearImage,
    /// One PNG per wavelength, nm, in this order.
    pub wavelengths_nm: &'a [f64],
    /// The folder (created if missing).
    pub dir: &'a Path,
    /// 8 or 16 bits per sample.
    pub depth: Depth,
    /// The value written as full scale; `None`: the 99th percentile of the slice values.
    pub white: Option<f32>,
    /// Bytes of kept palette values ([`palette_budget`]); 0 always solves by blocks of rows.
    pub budget: usize,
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
    let request = SliceRequest {
        setup,
        image,
        wavelengths_nm,
        dir,
        depth,
        white,
        budget: palette_budget(image),
    };
    write_slice_pngs_within(&request, control)
}

/// [`write_slice_pngs`] with the palette budget given in the request. In four steps: every file
/// opened (so an unwritable folder fails before any solving), the palette solved whole when it fits
/// the budget, the full scale chosen, then the rows solved (by blocks if not solved whole), encoded
/// and written; the files are placed only when all of them are complete.
pub fn write_slice_pngs_within(r: &SliceRequest, control: &Control) -> Result<SliceExport> {
    check_wavelengths(r.setup, r.wavelengths_nm)?;
    if let Some(w) = r.white {
        if !(w.is_finite() && w > 0.0) {
            return Err(Error::BadTolerance {
                name: "white",
                value: w as f64,
            });
        }
    }
    std::fs::create_dir_all(r.dir).map_err(|e| write_error(r.dir, e))?;
    let files: Vec<PathBuf> = r
        .wavelengths_nm
        .iter()
        .map(|&nm| r.dir.join(slice_file_name(nm)))
        .collect();
    let mut outputs = Outputs::open(&files)?;
    let reading = Reading::at_wavelengths(&r.setup.settings.grid, r.wavelengths_nm);
    let whole = solve_whole_within_budget(r, &reading, control)?;
    let white = match (r.white, &whole) {
        (Some(w), _) => w,
        (None, Some(solved)) => sampled_white(r.setup, r.image, solved),
        (None, None) => preview_white(r, &reading, control)?,
    };
    let mut writers = outputs.png_writers(r, white, &files)?;
    let written = write_rows(
        r,
        &reading,
        whole.as_ref(),
        white,
        &mut writers,
        &files,
        control,
    )?;
    for (i, writer) in writers.into_iter().enumerate() {
        writer.finish().map_err(|e| write_error(&files[i], e))?;
    }
    outputs.place(&files)?;
    Ok(SliceExport {
        files,
        white,
        colours: written.colours,
        by_blocks: whole.is_none(),
        counts: written.counts,
        invalid_pixels: written.invalid_pixels,
    })
}

/// The temporaries of an export, each with the first write error its encoder saw.
struct Outputs {
    partials: Vec<PartialFile>,
    sinks: Vec<Option<CheckedFile>>,
    errors: Vec<std::sync::Arc<std::sync::Mutex<Option<String>>>>,
}

/// A PNG stream writer over a checked temporary.
type SliceWriter = png::StreamWriter<'static, CheckedFile>;

impl Outputs {
    /// Opens every temporary: an unwritable folder or a folder target fails here, before any solving.
    fn open(files: &[PathBuf]) -> Result<Self> {
        let mut out = Outputs {
            partials: Vec::with_capacity(files.len()),
            sinks: Vec::with_capacity(files.len()),
            errors: Vec::with_capacity(files.len()),
        };
        for file in files {
            let (partial, f) = PartialFile::create(file)?;
            out.partials.push(partial);
            let error = std::sync::Arc::new(std::sync::Mutex::new(None));
            out.errors.push(error.clone());
            out.sinks.push(Some(CheckedFile {
                file: BufWriter::new(f),
                error,
            }));
        }
        Ok(out)
    }

    /// One greyscale PNG encoder per file, its header and text chunks written.
    fn png_writers(
        &mut self,
        r: &SliceRequest,
        white: f32,
        files: &[PathBuf],
    ) -> Result<Vec<SliceWriter>> {
        let mut writers = Vec::with_capacity(self.sinks.len());
        for (i, sink) in self.sinks.iter_mut().enumerate() {
            let mut enc = png::Encoder::new(
                sink.take().expect("each sink is taken once"),
                r.image.width as u32,
                r.image.height as u32,
            );
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(match r.depth {
                Depth::Eight => png::BitDepth::Eight,
                Depth::Sixteen => png::BitDepth::Sixteen,
            });
            enc.set_compression(png::Compression::Fast);
            enc.set_source_gamma(png::ScaledFloat::new(1.0));
            let err = |e: png::EncodingError| write_error(&files[i], e);
            enc.add_text_chunk("wavelength_nm".into(), r.wavelengths_nm[i].to_string())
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
        Ok(writers)
    }

    /// Every encoder and its file are dropped by now (flushed, IEND written, synced): any write
    /// error they saw fails the export, else every file is renamed into place.
    fn place(self, files: &[PathBuf]) -> Result<()> {
        for (i, error) in self.errors.iter().enumerate() {
            if let Some(why) = error.lock().ok().and_then(|e| e.clone()) {
                return Err(write_error(&files[i], why));
            }
        }
        for partial in self.partials {
            partial.place_closed()?;
        }
        Ok(())
    }
}

/// The whole image's palette solved once, if its values fit the request's budget (progress to 90 %).
fn solve_whole_within_budget(
    r: &SliceRequest,
    reading: &Reading,
    control: &Control,
) -> Result<Option<Solved>> {
    let palette = Palette::of(r.image, View::whole(r.image), scale_invariant(r.setup));
    if palette.len() * reading.len() * 4 > r.budget {
        return Ok(None);
    }
    let solve_control = Control {
        cancel: control.cancel,
        progress: &|p| (control.progress)(0.9 * p),
    };
    Ok(Some(solve_palette(
        r.setup,
        palette,
        reading.clone(),
        false,
        &solve_control,
    )?))
}

/// The full scale from a strided preview of about 100 000 pixels, for an image solved by blocks:
/// the percentile is known before any row is written.
fn preview_white(r: &SliceRequest, reading: &Reading, control: &Control) -> Result<f32> {
    let stride = ((r.image.len() as f64 / 1e5).sqrt().ceil() as usize).max(1);
    let preview = solve_view(
        r.setup,
        r.image,
        View::strided(r.image, stride),
        reading.clone(),
        false,
        &control.silent(),
    )?;
    Ok(sampled_white(r.setup, r.image, &preview))
}

/// What the rows of an export held.
struct Written {
    colours: usize,
    counts: StatusCounts,
    invalid_pixels: Vec<(usize, usize)>,
}

/// Solves (by blocks of 32 rows unless `whole` is given), encodes and writes every row.
fn write_rows(
    r: &SliceRequest,
    reading: &Reading,
    whole: Option<&Solved>,
    white: f32,
    writers: &mut [SliceWriter],
    files: &[PathBuf],
    control: &Control,
) -> Result<Written> {
    let (setup, image, depth) = (r.setup, r.image, r.depth);
    let (w, h, k) = (image.width, image.height, r.wavelengths_nm.len());
    let bytes_per = if depth == Depth::Eight { 1 } else { 2 };
    let full = depth.max();
    const ROWS: usize = 32;
    let mut block_colours = 0usize;
    let mut counts = StatusCounts::default();
    let mut invalid_pixels = Vec::new();
    for y0 in (0..h).step_by(ROWS) {
        if control.cancelled() {
            return Err(Error::Cancelled);
        }
        let rows = ROWS.min(h - y0);
        let block_solved;
        let solved = match whole {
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
                block_colours += block_solved.colours();
                &block_solved
            }
        };
        // View pixel of image pixel (x, y): the whole image's, or the block's.
        let first_row = solved.palette.view.y0;
        // Rows in parallel. Per row: its bytes per wavelength, its status counts, the x of its
        // first invalid pixels.
        type Row = (Vec<Vec<u8>>, StatusCounts, Vec<usize>);
        let block: Vec<Row> = (y0..y0 + rows)
            .into_par_iter()
            .map(|y| {
                let mut out = vec![Vec::with_capacity(w * bytes_per); k];
                let mut values = vec![0.0f32; k];
                let mut counts = StatusCounts::default();
                let mut invalid = Vec::new();
                for x in 0..w {
                    let o = solved.read_pixel(setup, image, (y - first_row) * w + x, &mut values);
                    counts.add(&o);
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
        for (row, (planes, c, invalid)) in block.into_iter().enumerate() {
            counts += c;
            for x in invalid {
                if invalid_pixels.len() < 10 {
                    invalid_pixels.push((x, y0 + row));
                }
            }
            for (i, (writer, bytes)) in writers.iter_mut().zip(planes).enumerate() {
                writer
                    .write_all(&bytes)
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
    Ok(Written {
        colours: whole.map_or(block_colours, Solved::colours),
        counts,
        invalid_pixels,
    })
}
