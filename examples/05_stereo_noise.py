"""Stereo noise: reproduce TR 259 §11's error figures with the Section 13 constants.

The report says: "a one-pixel error in x^ position causes a 20mm depth error at a two meter
distance, and a one degree error in azimuth produces a 20mm error in x location". This script
measures both with the real baseline (RIGHT_OFFSET - LEFT_OFFSET = 165.1 mm), by Monte Carlo
and by the first-order covariance, plots depth error against distance and saves a PNG.

Run: python examples/05_stereo_noise.py [out/stereo_noise.png]
"""

import sys

import numpy as np

from puma_head.stereo import noise_study
from puma_head.viz import plot_stereo_noise


def main(path: str = "out/stereo_noise.png") -> dict:
    study = noise_study(sigma=1.0, samples=4000)
    i = int(np.argmin(np.abs(study["distance"] - 2000.0)))
    print(f"baseline {study['baseline']:.1f} mm, f = 980.5 px, cameras verged on the point")
    print(f"{'at 2 m':<42}{'ours':>10}{'TR 259':>10}")
    print(f"{'depth error, 1 px in the left x^':<42}{study['depth_per_px'][i]:>8.1f}mm{20:>8}mm")
    print(f"{'x error, 1 deg of left azimuth':<42}{study['x_err_1deg'][i]:>8.1f}mm{20:>8}mm")
    print(
        f"{'depth error, 1 deg of left azimuth':<42}{study['depth_err_1deg'][i]:>8.1f}mm{'-':>10}"
    )
    print(
        f"{'depth std, 1 px noise on all four (MC)':<42}{study['depth_std_mc'][i]:>8.1f}mm{'-':>10}"
    )
    print(f"{'depth std, 1 px noise (covariance)':<42}{study['depth_std_cov'][i]:>8.1f}mm{'-':>10}")
    print("\ndistance [m]  depth/px [mm]  MC std [mm]  cov std [mm]  x err 1 deg [mm]")
    for k, d in enumerate(study["distance"]):
        print(
            f"{d / 1000:>12.1f}  {study['depth_per_px'][k]:>13.1f}  "
            f"{study['depth_std_mc'][k]:>11.1f}  {study['depth_std_cov'][k]:>12.1f}  "
            f"{study['x_err_1deg'][k]:>16.1f}"
        )
    print(f"\nwrote {plot_stereo_noise(study, path)}")
    return study


if __name__ == "__main__":
    main(*sys.argv[1:2])
