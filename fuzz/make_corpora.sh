#!/usr/bin/env sh
# Lays out the seed corpora of the fuzz targets in fuzz/corpus/<target>/ from the project's own
# files: the shipped curve CSVs and test data (curves_csv), the files of colours in seeds/
# (rgb_file), the NumPy arrays of colours in seeds/rgb_npy/, written by numpy (rgb_npy), small images in every format the loader reads plus a spectral EXR from `metamer cube`
# (image; seeds/image/) and the EXRs the fuzzer found (tests/data/), and the shipped session files (session). corpus/ is not committed:
# libFuzzer adds what it finds there.
set -eu
cd "$(dirname "$0")"
for t in curves_csv rgb_file rgb_npy image session spectral_envi spectral_exr band_folder; do mkdir -p "corpus/$t"; done
cp ../assets/curves/*.csv ../assets/scene/*.csv ../tests/data/*.csv corpus/curves_csv/
cp seeds/rgb_file/* corpus/rgb_file/
cp seeds/rgb_npy/* corpus/rgb_npy/
cp seeds/image/* ../tests/data/*.exr corpus/image/
cp ../screenshots/sessions/*.json corpus/session/
# spectral_envi: a header, a NUL, the data (seeds/spectral_envi/, small cubes in each layout).
cp seeds/spectral_envi/* corpus/spectral_envi/
# spectral_exr: the shipped Ohta 1997 EXR, `metamer cube`'s spectral EXR and the EXRs above.
cp ../assets/cubes/ohta1997_colorchecker.exr seeds/image/spectral.exr ../tests/data/*.exr corpus/spectral_exr/
# band_folder: a name, a NUL, a band image, a NUL, another (the 8- and 16-bit PNGs of seeds/image/).
printf 'x_550nm.png\000' > corpus/band_folder/pngs
cat seeds/image/rgb16.png >> corpus/band_folder/pngs
printf '\000' >> corpus/band_folder/pngs
cat seeds/image/rgb8.png >> corpus/band_folder/pngs
