#!/usr/bin/env python3
"""Read a spectral OpenEXR with colour-science and dump its spectra as JSON.

Usage: read_exr_colour.py CUBE.exr OUT.json

An independent reader for the files of `metamer`'s core::cube_file (the layout of Fichet,
Pacanowski & Wilkie 2021, "An OpenEXR Layout for Spectral Images", JCGT 10(3)), so a test can
compare what another implementation sees with what was written. It uses
`colour.io.read_spectral_image_Fichet2021(path, bit_depth="float32", additional_data=False)`
(colour-science 0.4.7, which reads through OpenImageIO). That function returns a dict from
component to (wavelengths, values): "S0" for emission channels `S0.<λ>nm`, "T" for reflectance
channels `T.<λ>nm`; values is an H×W×N float32 array. The bands come in the file's channel
order, which EXR sorts by name (so `T.1000,000000nm` comes before `T.380,000000nm`): they are
sorted by wavelength here. The R, G, B preview channels are not part of any component.

The JSON written is, for a small image,

    {"component": "S0" | "T",
     "wavelengths_nm": [λ0, λ1, ...],          # increasing
     "width": W, "height": H,
     "values": [[[v(x, y, b) for b] for x] for y]}

Exit status 1, with a message on stderr, if the file has no spectral component or more than one
(a polarised or bi-spectral image, which metamer does not write).
"""

import json
import sys
import warnings


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    exr_path, json_path = argv[1], argv[2]

    # colour warns on import about optional packages (SciPy, Matplotlib) it does not need here.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour
    import numpy as np

    components = colour.io.read_spectral_image_Fichet2021(exr_path)
    spectral = {k: v for k, v in components.items() if k in ("S0", "T")}
    if len(spectral) != 1 or len(components) != 1:
        print(
            f"{exr_path}: expected one spectral component (S0 or T), found {sorted(map(str, components))}",
            file=sys.stderr,
        )
        return 1
    (component, (wavelengths, values)), = spectral.items()

    order = np.argsort(wavelengths)
    wavelengths = np.asarray(wavelengths, dtype=float)[order]
    values = np.asarray(values)[:, :, order]
    height, width, _ = values.shape

    out = {
        "component": component,
        "wavelengths_nm": [float(w) for w in wavelengths],
        "width": int(width),
        "height": int(height),
        "values": values.astype(float).tolist(),
    }
    with open(json_path, "w", encoding="utf-8") as f:
        json.dump(out, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
