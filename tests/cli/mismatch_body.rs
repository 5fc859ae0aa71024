//! `metamer mismatch-body`: the contract's JSON, the meshes, empty bodies and refusals.

use super::common::*;
use serde_json::Value;

const BODY: [&str; 9] = [
    "mismatch-body",
    "--rgb",
    "0.3,0.2,0.1",
    "--mode",
    "reflectance:d65",
    "--constraint",
    "box:0,1",
    "--second-illuminant",
    "f11",
];

/// The body of [`BODY`] with `extra` flags.
fn with(extra: &[&str]) -> std::process::Output {
    let args: Vec<&str> = BODY.iter().chain(extra).copied().collect();
    metamer(&args)
}

#[test]
fn the_json_record_is_a_closed_body_of_real_metamers() {
    let o = with(&["--tolerance", "1e-4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "ok");
    assert_eq!(v["dimension"], 3);
    assert_eq!(v["refined"], true);
    assert_eq!(v["tolerance"], 1e-4);
    let vertices = v["vertices"].as_array().unwrap();
    let faces = v["faces"].as_array().unwrap();
    let spectra = v["spectra"].as_array().unwrap();
    assert_eq!(spectra.len(), vertices.len());
    // A closed triangulated sphere: F = 2V − 4.
    assert_eq!(faces.len(), 2 * vertices.len() - 4);
    assert!(v["volume"].as_f64().unwrap() > 0.0);
    assert!(v["directions"].as_u64().unwrap() >= 26);
    assert!(v["elapsed_s"].as_f64().unwrap() >= 0.0);
    assert_eq!(v["settings"]["second_viewing"], "srgb under f11");
    // Each spectrum is a reflectance; bang-bang ones change state a few times.
    for s in spectra {
        let values = s["values"].as_array().unwrap();
        assert_eq!(values.len(), 81);
        assert!(values
            .iter()
            .all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap())));
        assert!(s["transitions"].as_u64().unwrap() >= 1);
    }
}

#[test]
fn ply_and_obj_carry_the_same_mesh() {
    let json: Value = serde_json::from_str(&stdout(&with(&["--tolerance", "1e-3"]))).unwrap();
    let n = json["vertices"].as_array().unwrap().len();
    let f = json["faces"].as_array().unwrap().len();
    let ply = stdout(&with(&["--tolerance", "1e-3", "--format", "ply"]));
    assert!(ply.starts_with("ply\nformat ascii 1.0\n"));
    assert!(ply.contains(&format!("element vertex {n}\n")));
    assert!(ply.contains(&format!("element face {f}\n")));
    let obj = stdout(&with(&["--tolerance", "1e-3", "--format", "obj"]));
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), n);
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), f);
    // OBJ counts from 1.
    assert!(obj
        .lines()
        .filter(|l| l.starts_with("f "))
        .all(|l| !l.split(' ').any(|t| t == "0")));
}

#[test]
fn an_unreachable_colour_has_an_empty_body_and_says_why() {
    let o = metamer(&[
        "mismatch-body",
        "--rgb",
        "1.5,1.5,1.5",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--second-illuminant",
        "a",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["vertices"].as_array().unwrap().is_empty());
    assert!(v["reason"]
        .as_str()
        .unwrap()
        .starts_with("infeasible: no spectrum under box:0,1"));
    assert!(stderr(&o).contains("infeasible"));
    // As a mesh there is nothing to write: an error.
    let m = metamer(&[
        "mismatch-body",
        "--rgb",
        "1.5,1.5,1.5",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--second-illuminant",
        "a",
        "--format",
        "ply",
    ]);
    assert_one_line_error(&m, "no mesh to write: infeasible");
}

#[test]
fn a_further_fixed_viewing_narrows_the_body() {
    // A colour under A that the D65 colour's metamers can take (the centre of that body), fixed
    // as well: the body seen under F11 is smaller, and the record names the further viewing.
    // BODY up to its "--second-illuminant", then A instead of F11.
    let args: Vec<&str> = BODY[..8]
        .iter()
        .copied()
        .chain(["a", "--tolerance", "1e-3"])
        .collect();
    let under_a = metamer(&args);
    let a: Value = serde_json::from_str(&stdout(&under_a)).unwrap();
    let vertices = a["vertices"].as_array().unwrap();
    let centre: Vec<String> = (0..3)
        .map(|k| {
            let sum: f64 = vertices.iter().map(|v| v[k].as_f64().unwrap()).sum();
            format!("{}", sum / vertices.len() as f64)
        })
        .collect();
    let centre = centre.join(",");
    let tolerance = ["--tolerance", "1e-4"];
    let alone: Value = serde_json::from_str(&stdout(&with(&tolerance))).unwrap();
    let both = with(&[
        "--tolerance",
        "1e-4",
        "--also-illuminant",
        "a",
        "--also-rgb",
        &centre,
    ]);
    assert!(both.status.success(), "{}", stderr(&both));
    let both: Value = serde_json::from_str(&stdout(&both)).unwrap();
    assert_eq!(both["status"], "ok");
    assert_eq!(both["settings"]["also"][0], "srgb under a");
    let (v1, v2) = (
        alone["volume"].as_f64().unwrap(),
        both["volume"].as_f64().unwrap(),
    );
    assert!(v2 > 0.0 && v2 < v1, "{v2} vs {v1}");
    // A colour under A far outside that body: no spectrum has both, the body is empty.
    let far = with(&["--also-illuminant", "a", "--also-rgb", "0.9,0.05,0.9"]);
    let far: Value = serde_json::from_str(&stdout(&far)).unwrap();
    assert_eq!(far["status"], "infeasible");
}

#[test]
fn bad_requests_are_one_line_errors() {
    let no_second = metamer(&BODY[..7]);
    assert_one_line_error(&no_second, "needs a second viewing");
    let emission = metamer(&[
        "mismatch-body",
        "--rgb",
        "0.3,0.2,0.1",
        "--second-illuminant",
        "a",
    ]);
    assert_one_line_error(&emission, "emission mode");
    let tolerance = with(&["--tolerance", "0"]);
    assert_one_line_error(&tolerance, "--tolerance 0");
    let smooth = with(&["--constraint", "smooth:10"]);
    assert_one_line_error(&smooth, "is an operator");
    let no_viewing = with(&["--also-rgb", "0.3,0.2,0.1"]);
    assert_one_line_error(&no_viewing, "--also-rgb needs its viewing");
    let counts = with(&[
        "--also-illuminant",
        "a",
        "--also-illuminant",
        "f2",
        "--also-rgb",
        "0.3,0.2,0.1",
    ]);
    assert_one_line_error(
        &counts,
        "--also-illuminant was given 2 times for 1 --also-rgb",
    );
    let bad = with(&["--also-illuminant", "a", "--also-rgb", "0.3,x,0.1"]);
    assert_one_line_error(&bad, "--also-rgb 0.3,x,0.1");
    let unknown = with(&["--second-response", "nosuch"]);
    assert_one_line_error(&unknown, "nosuch");
}

#[test]
fn reconstruct_hits_a_colour_under_each_of_two_viewings() {
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.2,0.1",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--second-illuminant",
        "f11",
        "--second-rgb",
        "0.3,0.2,0.1",
        "--max-steps",
        "2000000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "converged");
    assert_eq!(v["target"].as_array().unwrap().len(), 6);
    assert_eq!(v["second"]["viewing"], "srgb under f11");
    assert!(v["residual"].as_f64().unwrap() <= v["threshold"].as_f64().unwrap());
    assert!(v.get("distance_to_reachable").is_none());
    let outside = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.2,0.1",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--second-illuminant",
        "f11",
        "--second-rgb",
        "0.9,0.6,0.3",
    ]);
    let v: Value = serde_json::from_str(&stdout(&outside)).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["distance_to_reachable"].as_f64().unwrap() > 0.1);
    let lonely = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.2,0.1",
        "--second-rgb",
        "0.3,0.2,0.1",
    ]);
    assert_one_line_error(&lonely, "needs a second viewing");
}

#[test]
fn the_solid_of_the_second_viewing_holds_the_body_and_takes_no_further_colour() {
    let body: Value = serde_json::from_str(&stdout(&with(&["--tolerance", "1e-2"]))).unwrap();
    let o = with(&["--solid", "--tolerance", "1e-2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let solid: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(solid["status"], "ok");
    // Every colour under F11 of a metamer of the colour is a colour of the solid, and the solid
    // holds every other colour's body too (here about 7 times the volume).
    let (vb, vs) = (
        body["volume"].as_f64().unwrap(),
        solid["volume"].as_f64().unwrap(),
    );
    assert!(vs > 3.0 * vb && vb > 0.0, "solid {vs}, body {vb}");
    let o = with(&[
        "--solid",
        "--also-rgb",
        "0.2,0.2,0.2",
        "--also-illuminant",
        "a",
    ]);
    assert_one_line_error(&o, "--solid fixes no colour");
}
