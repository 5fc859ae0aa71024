//! Helpers more than one subject's tests use.

use metamer::core::solve::Setup;
use metamer::core::spectra::builtin::reflectances;
use metamer::core::spectra::Target;

/// The 24 ColorChecker patches' colours under `setup`.
pub fn colorchecker(setup: &Setup) -> Vec<Target> {
    let patches = reflectances("colorchecker")
        .unwrap()
        .on_grid(&setup.settings.grid);
    patches
        .values
        .iter()
        .map(|r| setup.space.target_of(r))
        .collect()
}
