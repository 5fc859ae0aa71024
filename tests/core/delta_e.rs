//! CIEDE2000 against colour-science 0.4.7: 128 reference pairs of near colours
//! (`tests/data/ciede2000_reference.csv`), and 56 pairs chosen to take every branch of the formula
//! (`tests/data/ciede2000_branches.csv`, written by `scripts/export_ciede2000_branches.py`):
//! hue differences beyond ±180° both ways, hue means with sums below and above 360°, differences
//! of exactly 180°, achromatic colours, hues of exactly 0° and 180°, large differences.

use metamer::core::spectra::{delta_e_2000, Lab};

/// Compares every row of a reference file to `tolerance`; returns the number of rows.
fn check(text: &str, tolerance: f64) -> usize {
    let mut rows = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let de = delta_e_2000(Lab([v[0], v[1], v[2]]), Lab([v[3], v[4], v[5]]));
        assert!((de - v[6]).abs() < tolerance, "{line}: got {de}");
        rows += 1;
    }
    rows
}

#[test]
fn matches_the_reference_pairs() {
    assert_eq!(
        check(include_str!("../data/ciede2000_reference.csv"), 1e-6),
        128
    );
}

/// Both implementations follow the same equations in double precision, so they agree to
/// rounding; 1e-9 leaves room for a different order of operations and nothing else.
#[test]
fn matches_on_every_branch() {
    assert_eq!(
        check(include_str!("../data/ciede2000_branches.csv"), 1e-9),
        56
    );
}
