//! Spectral exports of an image: the whole cube (spectral OpenEXR or ENVI, through
//! [`crate::core::export::cube_file`]) and the spectra of a pick or a region as CSV.
//!
//! A cube is produced block of rows by block of rows: each block's distinct colours are solved
//! (in parallel, by the image engine) and its spectra written before the next block starts, so
//! memory holds one block of spectra (16 rows × width × bands floats), never the cube; how many
//! bands there are changes only that block. The price: a colour that appears in several blocks is
//! solved once per block rather than once per image (a global palette of every band would be the
//! cube again, compressed by the number of distinct colours: 2.1 M colours × 81 bands × 4 bytes
//! is 0.68 GB for the benchmark photo).
//!
//! Pixels that cannot be targets (NaN or ±∞ in a float file) are written as 0 in every band and in
//! the preview, and reported with their coordinates; they never reach another pixel.
//!
//! Every pixel's status code and relative residual go into the cube too (the EXR channels
//! `metamer.status` and `metamer.relative_residual`, the ENVI side file `X.status.hdr`), so
//! stalled or infeasible pixels can be found after export.

use crate::core::error::{Error, Result};
use crate::core::export::cube_file::{write_cube, CubeHeader, RowBlock, SpectrumKind};
use crate::core::image::distinct::View;
use crate::core::image::engine::{solve_view, Reading};
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::PixelRect;
use crate::core::image::pixel::StatusCounts;
use crate::core::partial_file::{write_error, PartialFile};
use crate::core::solve::control::Control;
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::space::Mode;
use std::path::Path;

/// What a cube export wrote and found.
#[derive(Debug, Clone, PartialEq)]
pub struct CubeExport {
    /// Pixels per status: converged, step cap, stalled, infeasible, invalid (written as 0).
    pub counts: StatusCounts,
    /// The first few invalid pixels (x, y).
    pub invalid_pixels: Vec<(usize, usize)>,
    /// Distinct colours solved, summed over blocks.
    pub colours_solved: usize,
}

/// The description stored in a cube: the source and the settings, as JSON.
fn description(setup: &Setup, image: &LinearImage) -> String {
    let space = &setup.space;
    let m = &space.mapping.from_xyz;
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect();
    // What the status channel's residuals are relative to (issue 36: a cube differed from
    // colour-science's linear sRGB of the same pixel by up to 2e-4 while stating 1e-6): the
    // target each pixel was mapped to, by the rule and the numbers stated here. (ASCII: an EXR
    // text attribute is read back byte by byte.)
    let adapt = match space.mode {
        crate::core::spectra::Mode::Reflectance { .. } => {
            ", adapted to the illuminant's white by XYZ scaling (X * X_white / X_D65 per component)"
        }
        crate::core::spectra::Mode::Emission => "",
    };
    serde_json::json!({
        "software": format!("metamer {}", env!("CARGO_PKG_VERSION")),
        "source": image.name,
        "settings": setup.settings,
        "target": format!(
            "each pixel's linear sRGB, to XYZ by the sRGB matrix{adapt}, then to the response \
             space by target = from_xyz * XYZ; the status channel's relative residual is \
             |target - achieved| / |target| against that target"
        ),
        "from_xyz": rows,
        "white_xyz": space.white.0,
        "fit_residual": space.mapping.fit_residual,
    })
    .to_string()
}

/// Writes the spectral cube of the whole `image` at `path` (`.exr` or `.hdr`). Progress is the
/// fraction of rows written; cancel is checked between blocks and inside each block's solve.
///
/// ```
/// use metamer::core::export::cube_export::export_cube;
/// use metamer::core::image::synthetic::photo_like;
/// use metamer::core::solve::{Control, Settings};
/// use std::sync::atomic::AtomicBool;
///
/// // A small photo-like image, as reflectances under D65 within [0, 1], to a spectral OpenEXR
/// // (a path ending in `.hdr` writes ENVI instead).
/// let image = photo_like(32, 16, 4, 7);
/// let setup = Settings {
///     mode: "reflectance:d65".into(),
///     constraints: vec!["box:0,1".into()],
///     ..Settings::default()
/// }
/// .prepare()?;
/// let path = std::env::temp_dir().join(format!("metamer-doc-{}.exr", std::process::id()));
/// let never = AtomicBool::new(false);
/// let export = export_cube(&setup, &image, &path, &Control { cancel: &never, progress: &|_| {} })?;
///
/// assert_eq!(export.counts.total(), 32 * 16); // every pixel with its status, in the file too
/// assert!(std::fs::metadata(&path)?.len() > 0);
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn export_cube(
    setup: &Setup,
    image: &LinearImage,
    path: &Path,
    control: &Control,
) -> Result<CubeExport> {
    let kind = match setup.space.mode {
        Mode::Emission => SpectrumKind::Emission,
        Mode::Reflectance { .. } => SpectrumKind::Reflectance,
    };
    let header = CubeHeader {
        width: image.width,
        height: image.height,
        wavelengths_nm: setup.settings.grid.wavelengths_nm(),
        kind,
        description: description(setup, image),
    };
    let reading = Reading::all_bands(&setup.settings.grid);
    let mut report = CubeExport {
        counts: StatusCounts::default(),
        invalid_pixels: Vec::new(),
        colours_solved: 0,
    };
    let block_control = control.silent();
    write_cube(path, &header, &mut |block: &mut RowBlock| {
        let view = View::rows(image, block.y0, block.rows);
        // Full outcomes: the status channel carries each pixel's relative residual.
        let solved = solve_view(setup, image, view, reading.clone(), true, &block_control)?;
        report.colours_solved += solved.colours();
        let bands = block.bands;
        for j in 0..view.len() {
            let (x, r) = (j % view.width, j / view.width);
            let spectrum = &mut block.spectra[j * bands..(j + 1) * bands];
            let outcome = solved.read_pixel(setup, image, j, spectrum);
            report.counts.add(&outcome);
            block.status[j] = outcome.code();
            block.relative_residual[j] = outcome.relative_residual;
            let preview = &mut block.preview[j * 3..(j + 1) * 3];
            if outcome.status.is_none() {
                if report.invalid_pixels.len() < 10 {
                    report.invalid_pixels.push((x, block.y0 + r));
                }
                preview.fill(0.0);
            } else {
                preview.copy_from_slice(&image.linear(view.image_index(image.width, j)));
            }
        }
        (control.progress)((block.y0 + block.rows) as f32 / image.height as f32);
        Ok(())
    })?;
    Ok(report)
}

/// Named spectra: a column name and its values, one per grid wavelength.
pub type NamedSpectra = Vec<(String, Vec<f64>)>;

/// The spectra of the pixels of `rect`, each column named `x<X>_y<Y>`, row by row, and how each
/// pixel ended (the same summary as a cube's); invalid pixels are left out and counted. A
/// rectangle that does not lie wholly inside the image is refused: clipping it silently would
/// write other pixels than asked for (or, the other way round, far more than meant).
pub fn region_spectra(
    setup: &Setup,
    image: &LinearImage,
    rect: PixelRect,
    control: &Control,
) -> Result<(NamedSpectra, StatusCounts)> {
    let whole = PixelRect::new(0, 0, image.width, image.height);
    if rect.area() == 0 || !whole.contains_rect(&rect) {
        return Err(Error::BadArgument(format!(
            "the region {}×{} at ({}, {}) does not lie inside the {}×{} image",
            rect.width, rect.height, rect.x, rect.y, image.width, image.height
        )));
    }
    let view = View::rect(rect.x, rect.y, rect.width, rect.height);
    let reading = Reading::all_bands(&setup.settings.grid);
    let solved = solve_view(setup, image, view, reading, false, control)?;
    let mut out = vec![0.0f32; setup.settings.grid.len()];
    let mut columns = Vec::with_capacity(view.len());
    let mut counts = StatusCounts::default();
    for j in 0..view.len() {
        let (x, y) = (rect.x + j % view.width, rect.y + j / view.width);
        let outcome = solved.read_pixel(setup, image, j, &mut out);
        counts.add(&outcome);
        if outcome.status.is_none() {
            continue;
        }
        columns.push((
            format!("x{x}_y{y}"),
            out.iter().map(|&v| v as f64).collect(),
        ));
    }
    Ok((columns, counts))
}

/// Writes `wavelength_nm`, then one column per spectrum, to `path`, whole or not at all.
pub fn write_spectra_csv(
    path: &Path,
    wavelengths_nm: &[f64],
    columns: &[(String, Vec<f64>)],
) -> Result<()> {
    if columns.is_empty() {
        return Err(Error::BadArgument(
            "no spectrum to write: every pixel of the selection is invalid".into(),
        ));
    }
    let (partial, file) = PartialFile::create(path)?;
    let mut w = csv::Writer::from_writer(file);
    let header: Vec<&str> = std::iter::once("wavelength_nm")
        .chain(columns.iter().map(|(n, _)| n.as_str()))
        .collect();
    w.write_record(&header).map_err(|e| write_error(path, e))?;
    for (i, nm) in wavelengths_nm.iter().enumerate() {
        let row: Vec<String> = std::iter::once(nm.to_string())
            // (The engine keeps spectra as f32: print them as such, not widened.)
            .chain(columns.iter().map(|(_, v)| (v[i] as f32).to_string()))
            .collect();
        w.write_record(&row).map_err(|e| write_error(path, e))?;
    }
    let file = w.into_inner().map_err(|e| write_error(path, e.error()))?;
    partial.place(file)
}
