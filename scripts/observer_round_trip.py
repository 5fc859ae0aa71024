#!/usr/bin/env python3
"""ColorChecker N Ohta round trip through Metamer in colour-science's frame, per CIE observer and light:
targets by colour.sd_to_XYZ (ASTM E308) / 100, reflectances under box:0,1, the answers' XYZ by
colour-science again, the largest ΔE00 (CIELAB against that observer's white). Needs the package
and colour-science 0.4.7.

    python3 scripts/observer_round_trip.py
"""
import warnings, numpy as np, metamer
warnings.simplefilter("ignore")
import colour
rows=[]
for obs in ["CIE 1931 2 Degree Standard Observer","CIE 1964 10 Degree Standard Observer","CIE 2015 2 Degree Standard Observer","CIE 2015 10 Degree Standard Observer"]:
    cmfs=colour.MSDS_CMFS[obs]; out=[]
    for ln in ["D65","A","FL11","D50","LED-B3"]:
        light=colour.SDS_ILLUMINANTS[ln]
        ch=list(colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"].values())
        t=np.array([colour.sd_to_XYZ(sd,cmfs,light)/100 for sd in ch])
        r=metamer.reconstruct(t,response=cmfs,illuminant=light,mode="reflectance",constraints=("box:0,1",))
        b=np.array([colour.sd_to_XYZ(sd,cmfs,light)/100 for sd in r.to_sds()])
        w=colour.sd_to_XYZ(colour.sd_ones(),cmfs,light)/100
        xy=colour.XYZ_to_xy(w)
        de=colour.delta_E(colour.XYZ_to_Lab(t,xy),colour.XYZ_to_Lab(b,xy),method="CIE 2000")
        out.append(f"{ln}: {de.max():.4f} ({sum(map(lambda s: str(s)=='converged', r.status))}/24 conv)")
    print(obs, " | ".join(out))
