//! A spectral image as the truth of a benchmark: render every pixel's true spectrum to its colour,
//! recover a spectrum from that colour with the paper's method (under the user's settings) and
//! with reference methods, and score each pixel against its truth (`metamer evaluate`, the
//! explorer's error map, `metamer.evaluate`).
//!
//! For each pixel with truth s (on the working grid by [`CubeTruth`]'s rule) and each method:
//!
//! - the target is the truth's colour: t = A·s in the method's frame (the paper's: the user's
//!   response set and mode, the truth seen in that mode; a reference method's: reflectance under
//!   D65, linear sRGB, [`crate::core::methods::Frame`]);
//! - the recovered spectrum r is taken back to the cube's kind where the paper ran in the other
//!   mode ([`seen_in_mode`]), and scored over the scored grid samples ([`CubeTruth::scored`]):
//!   RMSE, MRAE and the spectral angle of [`crate::core::report::recovery_metrics`];
//! - ΔE₀₀ between s and r, CIE 1931 2°, under the first light (the illuminant of a reflectance
//!   mode, else D65) and under the second light (`second_light`, F11 by default). An emission cube
//!   has no light: its first ΔE₀₀ is taken against a D65 white of the brightest truth's Y, and its
//!   "second light" is a second observer, the CIE 1964 10° one (observer metamerism);
//! - the status: the paper's own ([`Status`], the recomputed residual against the target), or for
//!   a reference method `converged` when its recomputed residual ‖t − A·r‖ is within its accuracy
//!   (1e-6 relative, [`Accuracy::threshold`]) and `not-converged` otherwise; a pixel whose truth
//!   is not finite is `invalid` and has no metrics (NaN, counted in each statistic's `undefined`);
//! - the time of the recovery alone (target in, spectrum out), each pixel timed on its own thread
//!   while pixels run in parallel; `us_per_pixel` is their mean.
//!
//! Pixels are solved one by one (no two are merged even when their truths repeat), in parallel
//! chunks of rows, cancellable between chunks, with progress.

use crate::core::error::{Error, Result};
use crate::core::image::cube_truth::{seen_in_mode, CubeTruth};
use crate::core::image::spectral_cube::SpectrumKind;
use crate::core::methods::{Accuracy, Frame, Method, Preparation, Recover};
use crate::core::report::recovery_metrics::{mrae, rmse, sam_deg, Stats};
use crate::core::solve::control::Control;
use crate::core::solve::outcome::Status;
use crate::core::solve::reconstruct::{reconstruct, Setup};
use crate::core::spectra::builtin;
use crate::core::spectra::colorimetry::{delta_e_2000, Xyz};
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::{Mode, ResponseSpace};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The metrics, in the order of every table: (key, what it is, unit).
pub const METRICS: [(&str, &str, &str); 5] = [
    ("rmse", "spectral RMSE", ""),
    ("mrae", "MRAE", ""),
    ("sam_deg", "spectral angle", "°"),
    ("de2000", "ΔE00, first light", ""),
    ("de2000_second_light", "ΔE00, second light", ""),
];

/// The status of a pixel whose truth is not finite.
pub const INVALID: &str = "invalid";
/// A reference method's status when its recomputed residual misses its accuracy.
pub const NOT_CONVERGED: &str = "not-converged";

/// Which method recovers the pixels.
pub enum Recoverer<'a> {
    /// The paper's method under the user's settings.
    Paper(&'a Setup),
    /// A reference method, prepared, in its frame.
    Reference {
        /// Its name as `metamer curves` lists it.
        name: String,
        /// The method, prepared.
        method: Box<dyn Recover>,
        /// Its frame on the working grid (boxed: a frame is large beside a reference).
        frame: Box<Frame>,
    },
}

impl Recoverer<'_> {
    /// The name in the tables: `paper`, or the reference method's.
    pub fn name(&self) -> &str {
        match self {
            Recoverer::Paper(_) => "paper",
            Recoverer::Reference { name, .. } => name,
        }
    }
}

/// Prepares the reference method `method` in the frame on `grid`.
pub fn reference<'a>(
    method: &Method,
    grid: &WavelengthGrid,
    how: &Preparation,
) -> Result<Recoverer<'a>> {
    let frame = Frame::on_grid(grid)?;
    Ok(Recoverer::Reference {
        name: method.name().to_string(),
        method: method.prepare(&frame, how)?,
        frame: Box::new(frame),
    })
}

/// One method's per-pixel errors and their summary.
#[derive(Debug, Clone)]
pub struct MethodEvaluation {
    /// `paper` or the reference method's name.
    pub name: String,
    /// Per metric of [`METRICS`], one value per pixel in reading order (NaN: no value).
    pub maps: [Vec<f32>; 5],
    /// Per metric of [`METRICS`], the statistics over the pixels.
    pub stats: [Stats; 5],
    /// How many pixels ended in each status.
    pub statuses: BTreeMap<String, usize>,
    /// Mean time of one recovery, µs.
    pub us_per_pixel: f64,
}

/// The colorimetry of the ΔE₀₀ columns: XYZ rows (Δλ and any light folded in) and the white.
struct Viewing {
    space: ResponseSpace,
    white: Xyz,
}

impl Viewing {
    fn xyz(&self, s: &[f64]) -> Xyz {
        let v = self.space.target_of(s).0;
        Xyz([v[0], v[1], v[2]])
    }

    fn delta_e(&self, a: &[f64], b: &[f64]) -> f64 {
        delta_e_2000(
            self.xyz(a).to_lab(self.white),
            self.xyz(b).to_lab(self.white),
        )
    }
}

/// The two viewings of the ΔE₀₀ columns (module doc), and how the second is named.
fn viewings(
    truth: &CubeTruth,
    first_light: &str,
    second_light: &str,
) -> Result<([Viewing; 2], String)> {
    let grid = &truth.grid;
    match truth.cube.kind {
        SpectrumKind::Reflectance => {
            let light = |name: &str| -> Result<Viewing> {
                let space = ResponseSpace::new(
                    &builtin::cie1931_xyz(),
                    grid,
                    Mode::Reflectance {
                        illuminant: name.into(),
                    },
                )?;
                let white = Xyz(space.white.0);
                Ok(Viewing { space, white })
            };
            Ok((
                [light(first_light)?, light(second_light)?],
                format!("reflectance under {second_light}, CIE 1931 2°"),
            ))
        }
        SpectrumKind::Emission => {
            let observer = |curves| -> Result<Viewing> {
                let space = ResponseSpace::new(&curves, grid, Mode::Emission)?;
                // The white: D65's chromaticity at the brightest truth's Y (1 if all are dark).
                let mut s = vec![0.0; grid.len()];
                let mut y_max = 0.0f64;
                for i in 0..truth.pixels() {
                    if truth.is_finite(i) {
                        truth.spectrum_into(i, &mut s);
                        y_max = y_max.max(space.target_of(&s).0[1]);
                    }
                }
                let y_max = if y_max > 0.0 { y_max } else { 1.0 };
                let d65 = builtin::illuminant("d65")?.on_grid(grid).values.remove(0);
                let w = space.target_of(&d65).0;
                let white = Xyz([w[0] / w[1] * y_max, y_max, w[2] / w[1] * y_max]);
                Ok(Viewing { space, white })
            };
            Ok((
                [
                    observer(builtin::cie1931_xyz())?,
                    observer(builtin::response("cie1964-xyz")?)?,
                ],
                "emission seen by the CIE 1964 10° observer (an emission has no second light)"
                    .into(),
            ))
        }
    }
}

/// Refuses reference methods (named in `references`) on an emission cube: they recover
/// reflectances under D65. Callers check before preparing the methods (the Jakob table takes
/// seconds); [`evaluate`] checks again.
pub fn check_kind(kind: SpectrumKind, references: &[&str]) -> Result<()> {
    match (kind, references.first()) {
        (SpectrumKind::Emission, Some(name)) => Err(Error::BadArgument(format!(
            "{name}: the reference methods recover reflectances under D65, and this cube holds \
             emission spectra; evaluate it with the paper's method (in emission mode)"
        ))),
        _ => Ok(()),
    }
}

/// What [`evaluate`] returns: every method's errors, and how the second ΔE₀₀ was taken.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// One per method, in the order given.
    pub methods: Vec<MethodEvaluation>,
    /// The first light's name (the mode's illuminant, or `d65`).
    pub first_light: String,
    /// How `de2000_second_light` was taken (module doc).
    pub second_viewing: String,
}

/// Rows per chunk of work between cancel checks.
const CHUNK_ROWS: usize = 4;

/// Scores every method on every pixel of `truth` (module doc), reporting progress over all
/// methods together.
pub fn evaluate(
    truth: &CubeTruth,
    recoverers: &[Recoverer],
    second_light: &str,
    control: &Control,
) -> Result<Evaluation> {
    let first_light = recoverers
        .iter()
        .find_map(|r| match r {
            Recoverer::Paper(setup) => match Mode::parse(&setup.settings.mode).ok()? {
                Mode::Reflectance { illuminant } => Some(illuminant),
                Mode::Emission => None,
            },
            _ => None,
        })
        .unwrap_or_else(|| "d65".into());
    let references: Vec<&str> = recoverers
        .iter()
        .filter(|r| matches!(r, Recoverer::Reference { .. }))
        .map(|r| r.name())
        .collect();
    check_kind(truth.cube.kind, &references)?;
    let (views, second_viewing) = viewings(truth, &first_light, second_light)?;
    let total = truth.pixels() * recoverers.len().max(1);
    let done = AtomicUsize::new(0);
    let mut methods = Vec::with_capacity(recoverers.len());
    for r in recoverers {
        methods.push(evaluate_one(truth, r, &views, control, &done, total)?);
    }
    Ok(Evaluation {
        methods,
        first_light,
        second_viewing,
    })
}

/// One pixel's outcome: the five metrics, its status and the recovery's time in µs.
type PixelScore = ([f32; 5], &'static str, f64);

fn evaluate_one(
    truth: &CubeTruth,
    r: &Recoverer,
    views: &[Viewing; 2],
    control: &Control,
    done: &AtomicUsize,
    total: usize,
) -> Result<MethodEvaluation> {
    let (w, l) = (truth.cube.width, truth.grid.len());
    let scored: Vec<usize> = (0..l).filter(|&i| truth.scored[i]).collect();
    let pick = |v: &[f64]| -> Vec<f64> { scored.iter().map(|&i| v[i]).collect() };
    let paper_mode = match r {
        Recoverer::Paper(setup) => Some(Mode::parse(&setup.settings.mode)?),
        _ => None,
    };
    let kind = truth.cube.kind;
    let mode_kind = |m: &Mode| match m {
        Mode::Emission => SpectrumKind::Emission,
        Mode::Reflectance { .. } => SpectrumKind::Reflectance,
    };
    // The cube's own kind as a mode, to take a result of the other mode back to it.
    let native_mode = match kind {
        SpectrumKind::Emission => Mode::Emission,
        SpectrumKind::Reflectance => Mode::Reflectance {
            illuminant: "d65".into(),
        },
    };
    let accuracy = Accuracy::new(1e-6, 1).expect("a valid accuracy");
    let score = |i: usize, s: &mut Vec<f64>| -> Result<PixelScore> {
        if !truth.is_finite(i) {
            return Ok(([f32::NAN; 5], INVALID, f64::NAN));
        }
        truth.spectrum_into(i, s);
        let (recovered, status, us) = match r {
            Recoverer::Paper(setup) => {
                let mode = paper_mode.as_ref().expect("the paper's mode");
                let seen = seen_in_mode(kind, s.clone(), mode, &truth.grid)?;
                let target = setup.space.target_of(&seen);
                let started = Instant::now();
                let solution = reconstruct(&target, setup)?;
                let us = started.elapsed().as_secs_f64() * 1e6;
                let back = if mode_kind(mode) == kind {
                    solution.values
                } else {
                    seen_in_mode(mode_kind(mode), solution.values, &native_mode, &truth.grid)?
                };
                (back, solution.status.name(), us)
            }
            Recoverer::Reference { method, frame, .. } => {
                let target = frame.target_of(s);
                let started = Instant::now();
                let recovery = method.recover(&target)?;
                let us = started.elapsed().as_secs_f64() * 1e6;
                let residual = target.distance(&frame.achieved_by(&recovery.values));
                let status = if residual <= accuracy.threshold(&target) {
                    Status::Converged.name()
                } else {
                    NOT_CONVERGED
                };
                (recovery.values, status, us)
            }
        };
        let (t, q) = (pick(s), pick(&recovered));
        let metrics = [
            rmse(&t, &q),
            mrae(&t, &q),
            sam_deg(&t, &q),
            views[0].delta_e(s, &recovered),
            views[1].delta_e(s, &recovered),
        ];
        Ok((metrics.map(|m| m as f32), status, us))
    };
    let rows: Vec<usize> = (0..truth.cube.height).collect();
    let chunks: Vec<Vec<PixelScore>> = rows
        .par_chunks(CHUNK_ROWS)
        .map(|ys| -> Result<Vec<PixelScore>> {
            if control.cancelled() {
                return Err(Error::Cancelled);
            }
            let mut s = vec![0.0; l];
            let mut out = Vec::with_capacity(ys.len() * w);
            for &y in ys {
                for x in 0..w {
                    out.push(score(y * w + x, &mut s)?);
                }
            }
            let n = done.fetch_add(out.len(), Ordering::Relaxed) + out.len();
            (control.progress)(n as f32 / total as f32);
            Ok(out)
        })
        .collect::<Result<_>>()?;
    let mut maps: [Vec<f32>; 5] = std::array::from_fn(|_| Vec::with_capacity(truth.pixels()));
    let mut statuses = BTreeMap::new();
    let (mut time, mut timed) = (0.0, 0usize);
    for (metrics, status, us) in chunks.into_iter().flatten() {
        for (m, v) in maps.iter_mut().zip(metrics) {
            m.push(v);
        }
        *statuses.entry(status.to_string()).or_insert(0) += 1;
        if us.is_finite() {
            time += us;
            timed += 1;
        }
    }
    let stats = std::array::from_fn(|k| {
        Stats::of(&maps[k].iter().map(|&v| f64::from(v)).collect::<Vec<_>>())
    });
    Ok(MethodEvaluation {
        name: r.name().to_string(),
        maps,
        stats,
        statuses,
        us_per_pixel: if timed > 0 {
            time / timed as f64
        } else {
            f64::NAN
        },
    })
}
