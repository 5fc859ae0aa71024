//! The image engine's own rules, each against its definition: where a wavelength falls on the
//! grid, the interpolated reading, what a status-only solve keeps, a scaled pixel's residual,
//! progress and which constraints let colours on one ray share a solution.

use super::image_export::{control, setup_with};
use metamer::core::image::distinct::View;
use metamer::core::image::engine::{position, scale_invariant, solve_view, Reading, Solved};
use metamer::core::image::linear::LinearImage;
use metamer::core::image::pixel::PixelOutcome;
use metamer::core::image::pixel_target;
use metamer::core::solve::{reconstruct, Control, Setup, Status, Tolerance};
use metamer::core::spectra::WavelengthGrid;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The whole image solved, keeping `reading`, with full outcomes or the status only.
fn solve_whole(setup: &Setup, image: &LinearImage, reading: Reading, full: bool) -> Solved {
    solve_view(setup, image, View::whole(image), reading, full, &control()).unwrap()
}

/// (i, t) with λ = λᵢ + t·Δλ, t ∈ [0, 1], i ≤ n − 2; outside the grid, the nearest end.
#[test]
fn a_wavelength_falls_between_a_sample_and_the_next() {
    let g = WavelengthGrid::default();
    let close =
        |got: (usize, f64), want: (usize, f64)| got.0 == want.0 && (got.1 - want.1).abs() < 1e-12;
    for (nm, want) in [
        (380.0, (0, 0.0)),
        (382.5, (0, 0.5)),
        (551.0, (34, 0.2)),
        (775.0, (79, 0.0)),
        (780.0, (79, 1.0)),
        (900.0, (79, 1.0)),
        (300.0, (0, 0.0)),
    ] {
        assert!(
            close(position(&g, nm), want),
            "{nm} nm: {:?}",
            position(&g, nm)
        );
    }
    let g = WavelengthGrid::new(400.0, 10.0, 31).unwrap();
    assert!(
        close(position(&g, 455.0), (5, 0.5)),
        "{:?}",
        position(&g, 455.0)
    );
    assert!(
        close(position(&g, 700.0), (29, 1.0)),
        "{:?}",
        position(&g, 700.0)
    );
}

/// A reading at any wavelength is (1 − t)·S[i] + t·S[i + 1] of the pixel's own spectrum, ends
/// held; every band of the grid is the spectrum itself.
#[test]
fn a_reading_interpolates_the_pixels_own_spectrum() {
    let px = [
        [0.2f32, 0.4, 0.1],
        [0.05, 0.02, 0.3],
        [0.6, 0.6, 0.55],
        [0.2, 0.4, 0.1],
    ];
    let image = LinearImage::from_linear("reading", 2, 2, &px);
    let setup = setup_with(&["box:0,1"], None);
    let grid = setup.settings.grid;
    let wl = [376.0, 380.0, 382.5, 551.0, 779.0, 780.0, 801.0];
    let at = |s: &[f64], nm: f64| {
        let x = ((nm - 380.0) / 5.0).clamp(0.0, 80.0);
        let i = (x.floor() as usize).min(79);
        let t = x - i as f64;
        (1.0 - t) * s[i] + t * s[i + 1]
    };
    let some = solve_whole(&setup, &image, Reading::at_wavelengths(&grid, &wl), true);
    let all = solve_whole(&setup, &image, Reading::all_bands(&grid), true);
    assert_eq!(some.colours(), 3, "the repeated pixel is one colour");
    assert_eq!(some.reading.wavelengths_nm, wl.to_vec());
    assert_eq!(all.reading.wavelengths_nm, grid.wavelengths_nm());
    assert_eq!((some.reading.len(), all.reading.len()), (7, 81));
    assert!(!some.reading.is_empty() && !all.reading.is_empty());
    // A reading of no wavelength keeps nothing (a solve for the outcomes alone).
    assert!(Reading::at_wavelengths(&grid, &[]).is_empty());
    for (i, p) in px.iter().enumerate() {
        let s = reconstruct(&pixel_target(&setup.space, *p), &setup)
            .unwrap()
            .values;
        let mut out = [0.0f32; 7];
        some.read_pixel(&setup, &image, i, &mut out);
        for (k, &nm) in wl.iter().enumerate() {
            let want = at(&s, nm);
            assert!(
                (out[k] as f64 - want).abs() <= 1e-6 * want.abs() + 1e-12,
                "pixel {i} at {nm} nm: {} vs {want}",
                out[k]
            );
        }
        let mut bands = vec![0.0f32; grid.len()];
        all.read_pixel(&setup, &image, i, &mut bands);
        assert_eq!(
            bands,
            s.iter().map(|&v| v as f32).collect::<Vec<_>>(),
            "pixel {i}"
        );
    }
}

/// Full outcomes are the pixel's own solve's; a status-only solve keeps the status and finish and
/// says it has no steps or residual (0 and NaN), not made-up ones.
#[test]
fn status_only_keeps_the_status_and_claims_nothing_else() {
    let px = [
        [0.2f32, 0.4, 0.1],
        [0.3, -0.2, 0.1],
        [0.3, 0.3, 0.3],
        [0.01, 0.5, 0.02],
    ];
    let image = LinearImage::from_linear("outcomes", 4, 1, &px);
    let setup = setup_with(&["box:0,1"], None);
    let reading = || Reading::at_wavelengths(&setup.settings.grid, &[550.0]);
    let full = solve_whole(&setup, &image, reading(), true);
    let bare = solve_whole(&setup, &image, reading(), false);
    let mut statuses = Vec::new();
    for (i, p) in px.iter().enumerate() {
        let alone =
            PixelOutcome::of(&reconstruct(&pixel_target(&setup.space, *p), &setup).unwrap());
        let mut v = [0.0f32];
        let f = full.read_pixel(&setup, &image, i, &mut v);
        assert_eq!(f, alone, "pixel {i}");
        let b = bare.read_pixel(&setup, &image, i, &mut v);
        assert_eq!(
            (b.status, b.finish, b.steps),
            (alone.status, alone.finish, 0),
            "pixel {i}"
        );
        assert!(b.relative_residual.is_nan());
        statuses.push(alone.status);
    }
    assert!(
        statuses.contains(&Some(Status::Converged)) && statuses.contains(&Some(Status::Infeasible)),
        "{statuses:?}"
    );
}

/// Under S ≥ 0 a pixel k times another shares its entry: it reads k times the entry's values and
/// reports its own residual ‖t − k·achieved‖ / ‖t‖, recomputed from the entry's solve.
#[test]
fn a_scaled_pixel_reports_its_own_residual() {
    let px = [
        [0.2f32, 0.4, 0.1],
        [0.1, 0.2, 0.05],
        [0.05, 0.1, 0.025],
        [0.3, 0.1, 0.6],
    ];
    let image = LinearImage::from_linear("ray", 4, 1, &px);
    let setup = setup_with(&["nonneg"], None);
    let grid = setup.settings.grid;
    let solved = solve_whole(&setup, &image, Reading::all_bands(&grid), true);
    assert_eq!(solved.colours(), 2);
    let mut scaled = 0;
    for (j, p) in px.iter().enumerate() {
        let lookup = solved.palette.lookup(&image, j);
        let mut rep = Vec::new();
        solved
            .palette
            .colours_from(lookup.entry as usize, 1, &mut rep);
        let entry = reconstruct(&pixel_target(&setup.space, rep[0]), &setup).unwrap();
        let mut out = vec![0.0f32; grid.len()];
        let o = solved.read_pixel(&setup, &image, j, &mut out);
        assert_eq!(o.status, Some(Status::Converged), "pixel {j}");
        if lookup.same {
            continue;
        }
        scaled += 1;
        let k = lookup.scale;
        // Pixels 0, 1, 2 are 1, ½ and ¼ times one colour; k is the pixel's over the entry's.
        let ratio = [1.0, 0.5, 0.25];
        let r = px.iter().position(|q| *q == rep[0]).unwrap();
        assert!(
            (k - ratio[j] / ratio[r]).abs() < 1e-6,
            "pixel {j}: k = {k}, entry pixel {r}"
        );
        let target = pixel_target(&setup.space, *p);
        let residual = target
            .0
            .iter()
            .zip(&entry.achieved.0)
            .map(|(t, a)| (t - k * a).powi(2))
            .sum::<f64>()
            .sqrt();
        assert_eq!(
            o.relative_residual,
            (residual / target.norm()) as f32,
            "pixel {j}"
        );
        for (o, v) in out.iter().zip(&entry.values) {
            assert_eq!(*o, (k * (*v as f32) as f64) as f32, "pixel {j}");
        }
    }
    assert_eq!(
        scaled, 2,
        "two of the three pixels on the ray are scaled copies"
    );
}

/// With an absolute ε, a ray's brightest colour can stop at the step cap (residual r > ε) while a
/// pixel k times it is matched by the scaled spectrum (k·r ≤ ε). That pixel reads k times the
/// entry's values with the entry's steps and its own residual, and is converged; solved on its own
/// it would have stopped earlier, at another spectrum. The ray is not the first entry, so its
/// achieved colour is found among the others'.
#[test]
fn a_dim_pixel_of_a_ray_cut_short_reads_the_scaled_entry() {
    let k = 0.125;
    let bright = [0.2f32, 0.4, 0.1];
    let dim = bright.map(|v| v * k as f32);
    let px = [bright, dim, [0.1, 0.25, 0.6], [0.5, 0.3, 0.2]];
    let image = LinearImage::from_linear("ray cut short", 4, 1, &px);
    let mut setup = setup_with(&["nonneg"], Some(1e-12));
    setup.solver.fallback = false;
    let target = pixel_target(&setup.space, bright);
    let capped_at = |setup: &Setup, cap: usize| {
        let mut capped = setup.clone();
        capped.solver.max_steps = cap;
        reconstruct(&target, &capped).unwrap()
    };
    let cap = 5;
    let (before, at) = (
        capped_at(&setup, cap - 1).residual,
        capped_at(&setup, cap).residual,
    );
    assert!(
        k * before < at && at < before,
        "steps {}: {before}, {cap}: {at}",
        cap - 1
    );
    // ε between k·r(cap − 1) and r(cap): the entry stops at the cap, the dim pixel alone sooner.
    setup.solver.tolerance = Tolerance::new(Some((k * before * at).sqrt()), None).unwrap();
    setup.solver.max_steps = cap;
    let entry = reconstruct(&target, &setup).unwrap();
    assert_ne!(entry.status, Status::Converged);
    assert_eq!(entry.steps, cap);
    let own = reconstruct(&pixel_target(&setup.space, dim), &setup).unwrap();
    assert_eq!(own.status, Status::Converged);
    assert!(
        own.steps < cap,
        "alone, the dim pixel stops at step {}",
        own.steps
    );

    let grid = setup.settings.grid;
    let solved = solve_whole(&setup, &image, Reading::all_bands(&grid), true);
    let lookup = solved.palette.lookup(&image, 1);
    assert!(!lookup.same && lookup.entry > 0, "{lookup:?}");
    assert_eq!(lookup.entry, solved.palette.lookup(&image, 0).entry);
    let mut out = vec![0.0f32; grid.len()];
    let o = solved.read_pixel(&setup, &image, 1, &mut out);
    assert_eq!(o.status, Some(Status::Converged));
    assert_eq!(
        o.steps as usize, cap,
        "the entry's steps, not a solve of its own"
    );
    let t = pixel_target(&setup.space, dim);
    let residual =
        t.0.iter()
            .zip(&entry.achieved.0)
            .map(|(t, a)| (t - lookup.scale * a).powi(2))
            .sum::<f64>()
            .sqrt();
    assert_eq!(o.relative_residual, (residual / t.norm()) as f32);
    for (o, v) in out.iter().zip(&entry.values) {
        assert_eq!(*o, (lookup.scale * (*v as f32) as f64) as f32);
    }
    // Keeping the status alone, the entry reports no residual (NaN), but the dim pixel still
    // reports its own, which its check computed.
    let status_only = solve_whole(&setup, &image, Reading::all_bands(&grid), false);
    let o = status_only.read_pixel(&setup, &image, 1, &mut out);
    assert_eq!(o.status, Some(Status::Converged));
    assert_eq!(o.relative_residual, (residual / t.norm()) as f32);
    assert!(status_only
        .read_pixel(&setup, &image, 0, &mut out)
        .relative_residual
        .is_nan());
    let mut bright_out = vec![0.0f32; grid.len()];
    let b = solved.read_pixel(&setup, &image, 0, &mut bright_out);
    assert_eq!(
        b.status,
        Some(entry.status),
        "the entry keeps its own status"
    );
}

/// Progress is a fraction of the colours done, reaching exactly 1; a cancel before the start
/// gives `Cancelled`, not a partial result.
#[test]
fn progress_reaches_one_and_cancel_gives_nothing() {
    let px: Vec<[f32; 3]> = (0..600)
        .map(|i| {
            [
                0.1 + (i % 30) as f32 * 0.02,
                0.2 + (i / 30) as f32 * 0.03,
                0.3,
            ]
        })
        .collect();
    let image = LinearImage::from_linear("progress", 30, 20, &px);
    let setup = setup_with(&["nonneg"], None);
    let seen = Mutex::new(Vec::new());
    let progress = |f: f32| seen.lock().unwrap().push(f);
    let cancel = AtomicBool::new(false);
    let ctl = Control {
        cancel: &cancel,
        progress: &progress,
    };
    let reading = || Reading::at_wavelengths(&setup.settings.grid, &[550.0]);
    let solved = solve_view(&setup, &image, View::whole(&image), reading(), false, &ctl).unwrap();
    assert_eq!(solved.colours(), 600);
    let seen = seen.into_inner().unwrap();
    assert_eq!(
        seen.len(),
        3,
        "one report per chunk of 256 colours: {seen:?}"
    );
    assert_eq!(seen.iter().cloned().fold(0.0f32, f32::max), 1.0, "{seen:?}");
    assert!(seen.iter().all(|f| *f > 0.0 && *f <= 1.0), "{seen:?}");
    let mut sorted = seen.clone();
    sorted.sort_by(f32::total_cmp);
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        3,
        "the running count grows with each chunk: {seen:?}"
    );
    // A cancel that comes as the last chunk reports its progress still cancels.
    let late = AtomicBool::new(false);
    let ctl = Control {
        cancel: &late,
        progress: &|f| {
            if f == 1.0 {
                late.store(true, Ordering::Relaxed);
            }
        },
    };
    assert!(solve_view(&setup, &image, View::whole(&image), reading(), false, &ctl).is_err());
    let cancelled = AtomicBool::new(true);
    let ctl = Control {
        cancel: &cancelled,
        progress: &|_| {},
    };
    assert!(solve_view(&setup, &image, View::whole(&image), reading(), false, &ctl).is_err());
}

/// Only a chain of `none` and `nonneg` is homogeneous (C(k·S) = k·C(S) for k > 0).
#[test]
fn only_homogeneous_chains_group_colours_by_ray() {
    for (chain, homogeneous) in [
        (&["none"][..], true),
        (&["nonneg"][..], true),
        (&["box:0,1"][..], false),
        (&["nonneg", "slope:0.3"][..], false),
        (&["band:410,680"][..], false),
    ] {
        assert_eq!(
            scale_invariant(&setup_with(chain, None)),
            homogeneous,
            "{chain:?}"
        );
    }
}
