#!/usr/bin/env sh
# Lays out the seed corpora of the fuzz targets in fuzz/corpus/<target>/ from the project's own
# files: the shipped curve CSVs and test data (curves_csv), the files of colours in seeds/
# (rgb_file), the NumPy arrays of colours in seeds/rgb_npy/, written by numpy (rgb_npy), small images in every format the loader reads plus a spectral EXR from `metamer cube`
# (image; seeds/image/) and the EXRs the fuzzer found (tests/data/), and the shipped session files (session). corpus/ is not committed:
# libFuzzer adds what it finds there.
set -eu
cd "$(dirname "$0")"
for t in curves_csv rgb_file rgb_npy image session; do mkdir -p "corpus/$t"; done
cp ../assets/curves/*.csv ../assets/scene/*.csv ../tests/data/*.csv corpus/curves_csv/
cp seeds/rgb_file/* corpus/rgb_file/
cp seeds/rgb_npy/* corpus/rgb_npy/
cp seeds/image/* ../tests/data/*.exr corpus/image/
cp ../screenshots/sessions/*.json corpus/session/
