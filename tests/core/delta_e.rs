//! CIEDE2000 against 128 reference pairs (colour-science 0.4.7; `tests/data/ciede2000_reference.csv`),
//! including neutral-axis and hue-wrap cases, to 1e-6.

use metamer::core::spectra::{delta_e_2000, Lab};

#[test]
fn matches_the_reference_pairs() {
    let text = include_str!("../data/ciede2000_reference.csv");
    let mut rows = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let de = delta_e_2000(Lab([v[0], v[1], v[2]]), Lab([v[3], v[4], v[5]]));
        assert!((de - v[6]).abs() < 1e-6, "{line}: got {de}");
        rows += 1;
    }
    assert_eq!(rows, 128);
}
