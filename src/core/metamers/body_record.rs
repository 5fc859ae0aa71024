//! What `metamer mismatch-body` prints: the body as the contract's JSON object, or as a PLY or
//! OBJ mesh for other 3-D tools.

use crate::core::metamers::body::{BodyStatus, MismatchBody};
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::Target;
use serde::Serialize;
use std::fmt::Write;

/// One vertex's spectrum and its number of transitions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VertexSpectrum {
    /// The spectrum on the grid.
    pub values: Vec<f64>,
    /// Changes between "at a bound" and "between" along the grid.
    pub transitions: usize,
}

/// The settings that define the body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodySettings {
    /// Viewing 1's response set.
    pub response: String,
    /// Viewing 1's mode.
    pub mode: String,
    /// The constraint chain.
    pub constraints: Vec<String>,
    /// The grid.
    pub grid: WavelengthGrid,
    /// The viewing the body is seen in.
    pub second_viewing: String,
    /// Further fixed viewings, by label.
    pub also: Vec<String>,
}

/// The contract's JSON object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyRecord {
    /// ok, infeasible or unbounded.
    pub status: BodyStatus,
    /// Why there is no body, when there is none.
    pub reason: Option<String>,
    /// The volume in the second viewing's space (0 for a flat or empty body).
    pub volume: f64,
    /// The affine dimension of the body (0–3; 0 also when empty).
    pub dimension: usize,
    /// Vertex colours under the second viewing.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles of vertex indices, counter-clockwise from outside.
    pub faces: Vec<[usize; 3]>,
    /// One spectrum per vertex.
    pub spectra: Vec<VertexSpectrum>,
    /// The grid of the spectra, nm.
    pub wavelengths_nm: Vec<f64>,
    /// Support programmes solved.
    pub directions: usize,
    /// The requested tolerance (relative to the body's size).
    pub tolerance: f64,
    /// Every facet was checked against the tolerance (false: the direction cap stopped it first).
    pub refined: bool,
    /// Facets left unchecked when the cap stopped the refinement.
    pub unverified_facets: usize,
    /// The largest gap found among the final facets, relative to the body's size.
    pub largest_gap: f64,
    /// The body's largest width along the axes.
    pub size: f64,
    /// The fixed colour under viewing 1.
    pub target: Vec<f64>,
    /// How far the fixed colour was moved to the nearest reachable one: 0, or a distance within
    /// the tolerance for a colour a hair outside what the constraint allows (which `reconstruct`
    /// reports converged); the body is then that colour's.
    pub target_moved_by: f64,
    /// For an infeasible colour whose distance to the reachable ones was proved: that distance.
    pub distance_to_reachable: Option<f64>,
    /// Wall-clock time, s.
    pub elapsed_s: f64,
    /// What defines the body.
    pub settings: BodySettings,
}

impl BodyRecord {
    /// The record of `body`, the body of `target` under `setup`, seen in the viewing `second`.
    pub fn of(
        body: &MismatchBody,
        target: &Target,
        setup: &Setup,
        tolerance: f64,
        second: String,
        also: Vec<String>,
    ) -> Self {
        BodyRecord {
            status: body.status,
            reason: reason(body, setup),
            volume: body.volume,
            dimension: body.dimension,
            vertices: body.vertices.clone(),
            faces: body.faces.clone(),
            spectra: body
                .spectra
                .iter()
                .zip(&body.transitions)
                .map(|(v, t)| VertexSpectrum {
                    values: v.clone(),
                    transitions: *t,
                })
                .collect(),
            wavelengths_nm: setup.settings.grid.wavelengths_nm(),
            directions: body.directions,
            tolerance,
            refined: body.refined(),
            unverified_facets: body.unverified_facets,
            largest_gap: body.largest_gap,
            size: body.size,
            target: target.0.clone(),
            target_moved_by: body.target_moved_by,
            distance_to_reachable: body.infeasible_distance.map(|d| d.1),
            elapsed_s: body.elapsed.as_secs_f64(),
            settings: BodySettings {
                response: setup.settings.response.clone(),
                mode: setup.settings.mode.clone(),
                constraints: setup.system.constraint.specs(),
                grid: setup.settings.grid,
                second_viewing: second,
                also,
            },
        }
    }
}

/// One line saying why a body is empty or unbounded; `None` for a body.
pub fn reason(body: &MismatchBody, setup: &Setup) -> Option<String> {
    let specs = setup.system.constraint.specs().join(" ");
    match body.status {
        BodyStatus::Ok => None,
        BodyStatus::Infeasible => Some(match (body.infeasible_distance, body.infeasible_residual) {
            (Some((bound, distance)), _) => format!(
                "infeasible: no spectrum under {specs} has this colour: it is {distance:.3e} from the nearest colour one has \
                 (proved ≥ {bound:.3e}, beyond the tolerance, as `reconstruct` proves it), so the body is empty"
            ),
            (None, residual) => format!(
                "infeasible: no spectrum under {specs} has this colour (the nearest has ‖t − A·S‖₁ = {:.3e}), so the body is empty",
                residual.unwrap_or(f64::NAN)
            ),
        }),
        BodyStatus::Unbounded => Some(format!(
            "unbounded: under {specs} some metamer's colour under the second viewing grows without limit \
             (it sees wavelengths the first viewing does not, and nothing bounds them); add an upper bound, e.g. box:0,1"
        )),
    }
}

/// The body as an ASCII PLY mesh: vertices with their colours' coordinates, triangular faces.
pub fn ply(body: &MismatchBody) -> String {
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = write!(
        s,
        "ply\nformat ascii 1.0\ncomment metamer mismatch body, volume {}\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        body.volume,
        body.vertices.len(),
        body.faces.len()
    );
    for v in &body.vertices {
        let _ = writeln!(s, "{} {} {}", v[0], v[1], v[2]);
    }
    for f in &body.faces {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    s
}

/// The body as a Wavefront OBJ mesh (1-based face indices).
pub fn obj(body: &MismatchBody) -> String {
    let mut s = format!("# metamer mismatch body, volume {}\n", body.volume);
    for v in &body.vertices {
        let _ = writeln!(s, "v {} {} {}", v[0], v[1], v[2]);
    }
    for f in &body.faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}
