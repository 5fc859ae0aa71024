//! Otsu, Yamamoto & Hachisuka 2018: measured reflectances clustered by chromaticity, with a mean
//! and three principal components per cluster. A colour picks its cluster by its CIE xy (a kd-tree),
//! and the weights of the three components are solved so that the colour is exact:
//!
//!   w = M⁻¹ · (XYZ − XYZ(mean)),   ρ = mean + Σₖ wₖ · basisₖ,   optionally clipped to [0, 1],
//!
//! M the 3×3 matrix of the components' XYZ under D65 (module [`super::linear`]; solving in the
//! frame's linear-sRGB space gives the same w, the two being one linear map apart).
//!
//! Y. Otsu, M. Yamamoto and T. Hachisuka, "Reproducing Spectral Reflectances From Tristimulus
//! Colours", Computer Graphics Forum 37(6):370–381, 2018. doi:10.1111/cgf.13332
//!
//! Assumes: D65 and the CIE 1931 observer; the authors' dataset, tabulated at 380–730 nm in 10 nm
//! steps, resampled linearly onto the frame's grid with the end values held beyond 730 nm (the same
//! rule as the ColorChecker data). The published method clips to [0, 1] (`clip = true`): then the
//! colour is no longer exact where the clip acts, which is its failure mode for saturated colours.

use super::linear::{check_target, LinearCombination};
use super::{Frame, Recover, Recovery};
use crate::core::error::{Error, Result};
use crate::core::spectra::builtin;
use crate::core::spectra::space::Target;

/// One node of the kd-tree over xy: compare xy[axis] with the threshold, go left (≤) or right.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    threshold: f64,
    axis: usize,
    left: i64,
    right: i64,
}

/// The dataset on the frame's grid: one exact linear combination per cluster, and the selector.
#[derive(Debug, Clone)]
pub struct Otsu2018 {
    clusters: Vec<LinearCombination>,
    tree: Vec<Node>,
    frame: Frame,
    clip: bool,
}

/// Reads the selector table: `threshold,axis,left,right`; a child −i is row i, a child ≥ 0 a cluster.
fn parse_selector(text: &str, clusters: usize) -> Result<Vec<Node>> {
    let bad = |why: String| Error::BadArgument(format!("otsu2018_selector.csv: {why}"));
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let mut nodes = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let row = row.map_err(|e| bad(e.to_string()))?;
        let cell = |k: usize| -> Result<f64> {
            row.get(k)
                .and_then(|c| c.trim().parse::<f64>().ok())
                .ok_or_else(|| bad(format!("row {}: column {k} is not a number", i + 2)))
        };
        let (threshold, axis, left, right) = (cell(0)?, cell(1)?, cell(2)?, cell(3)?);
        if axis != 0.0 && axis != 1.0 {
            return Err(bad(format!(
                "row {}: the axis must be 0 (x) or 1 (y), got {axis}",
                i + 2
            )));
        }
        nodes.push(Node {
            threshold,
            axis: axis as usize,
            left: left as i64,
            right: right as i64,
        });
    }
    // Every child must be a row or a cluster that exists.
    for n in &nodes {
        for child in [n.left, n.right] {
            let ok = if child < 0 {
                ((-child) as usize) < nodes.len()
            } else {
                (child as usize) < clusters
            };
            if !ok {
                return Err(bad(format!("a node points at {child} (axis {})", n.axis)));
            }
        }
    }
    Ok(nodes)
}

impl Otsu2018 {
    /// The dataset in `frame`; `clip` clips results to [0, 1] as the authors do.
    pub fn new(frame: &Frame, clip: bool) -> Result<Self> {
        let data = builtin::otsu2018_basis().on_grid_holding_ends(frame.grid());
        let column = |name: String| -> Result<Vec<f64>> {
            data.labels
                .iter()
                .position(|l| *l == name)
                .map(|i| data.values[i].clone())
                .ok_or_else(|| {
                    Error::BadArgument(format!("otsu2018_basis.csv has no column `{name}`"))
                })
        };
        let count = data.labels.len() / 4;
        let clusters = (0..count)
            .map(|k| {
                let basis = [
                    column(format!("cluster{k}_basis0"))?,
                    column(format!("cluster{k}_basis1"))?,
                    column(format!("cluster{k}_basis2"))?,
                ];
                LinearCombination::new(frame, column(format!("cluster{k}_mean"))?, basis)
            })
            .collect::<Result<Vec<_>>>()?;
        let tree = parse_selector(builtin::OTSU2018_SELECTOR_CSV, clusters.len())?;
        Ok(Self {
            clusters,
            tree,
            frame: frame.clone(),
            clip,
        })
    }

    /// The cluster for chromaticity xy: start at row 0, follow the tree to a leaf.
    pub fn cluster_of(&self, xy: [f64; 2]) -> usize {
        let mut row = 0usize;
        // A well-formed tree reaches a leaf in at most as many steps as it has rows.
        for _ in 0..=self.tree.len() {
            let n = self.tree[row];
            let child = if xy[n.axis] <= n.threshold {
                n.left
            } else {
                n.right
            };
            if child >= 0 {
                return child as usize;
            }
            row = (-child) as usize;
        }
        0
    }

    /// The number of clusters.
    pub fn clusters(&self) -> usize {
        self.clusters.len()
    }
}

impl Recover for Otsu2018 {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let xyz = self.frame.xyz_of_target(target).0;
        let sum = xyz[0] + xyz[1] + xyz[2];
        // Black has no chromaticity: take the white's, like any neutral.
        let xy = if sum.abs() > 1e-12 {
            [xyz[0] / sum, xyz[1] / sum]
        } else {
            let w = self.frame.space.white.to_xyy().0;
            [w[0], w[1]]
        };
        let cluster = &self.clusters[self.cluster_of(xy)];
        let mut values = cluster.spectrum(cluster.weights(target));
        if self.clip {
            values.iter_mut().for_each(|v| *v = v.clamp(0.0, 1.0));
        }
        Ok(Recovery::direct(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::methods::rmse;

    #[test]
    fn the_tree_reaches_every_cluster_and_each_cluster_mean_round_trips() {
        let f = Frame::new().unwrap();
        let o = Otsu2018::new(&f, false).unwrap();
        assert_eq!(o.clusters(), 8);
        let mut seen = vec![false; o.clusters()];
        for i in 0..60 {
            for j in 0..60 {
                seen[o.cluster_of([0.1 + i as f64 * 0.01, 0.1 + j as f64 * 0.01])] = true;
            }
        }
        assert!(seen.iter().all(|s| *s), "{seen:?}");
        // The colour of a cluster's own mean gives w = 0: the mean itself.
        for c in &o.clusters {
            let w = c.weights(&f.target_of(&c.mean));
            assert!(w.iter().all(|x| x.abs() < 1e-9), "{w:?}");
        }
    }

    #[test]
    fn unclipped_is_exact_and_the_colorchecker_is_close_to_the_measured_spectra() {
        let f = Frame::new().unwrap();
        let exact = Otsu2018::new(&f, false).unwrap();
        let clipped = Otsu2018::new(&f, true).unwrap();
        let mut total = 0.0;
        for rho in f.colorchecker() {
            let t = f.target_of(&rho);
            let r = exact.recover(&t).unwrap().values;
            let got = f.achieved_by(&r);
            assert!(t.distance(&got) < 1e-12);
            let c = clipped.recover(&t).unwrap().values;
            assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
            total += rmse(&c, &rho);
        }
        // Data-driven: measured mean RMSE ≈ 0.03 on these patches (the published context is 0.034).
        let mean = total / 24.0;
        assert!(mean < 0.05, "mean RMSE {mean}");
    }

    #[test]
    fn saturated_colours_are_clipped_and_lose_their_exact_colour() {
        let f = Frame::new().unwrap();
        let o = Otsu2018::new(&f, true).unwrap();
        // A one-sample reflectance at 520 nm: far outside what the clusters' components span.
        let mut rho = vec![0.0; f.samples()];
        rho[28] = 1.0;
        let t = f.target_of(&rho);
        let r = o.recover(&t).unwrap().values;
        assert!(r.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(f.delta_e(&t, &r) > 1.0);
    }

    #[test]
    fn a_broken_selector_is_refused() {
        assert!(parse_selector("threshold,axis,left,right\n0.3,1,-5,2\n", 8).is_err());
        assert!(parse_selector("threshold,axis,left,right\n0.3,1,x,2\n", 8).is_err());
        assert!(parse_selector("threshold,axis,left,right\n0.3,1,0,9\n", 8).is_err());
        assert!(parse_selector("threshold,axis,left,right\n0.3,-1,0,1\n", 8).is_err());
    }
}
