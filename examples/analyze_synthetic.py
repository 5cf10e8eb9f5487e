"""Test your image-analysis settings on a synthetic experiment with a known answer.

Draws brightfield and darkfield frames of a disk packing like the paper's, moved by the drained
pressurised-cylinder solution with a rising pressure, writes them as PNG files, runs the same
analysis as ``photoporo analyze`` on them and compares the recovered displacement, volumetric
strain and effective-stress difference with the truth.

Run:  python examples/analyze_synthetic.py [OUT_DIR]      (about 20 s)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from photoporo.experiment import AnalysisSettings, analyze_experiment, synthetic, write_analysis
from photoporo.experiment.frames import write_frames

out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/synthetic")
px, d, F = 1.0e-4, 2.0e-3, 5.0e-3  # pixel size [m], particle diameter [m], F [counts/Pa]
field = synthetic.CylinderField(P_pa=10e3, r0_m=4e-3, R_m=0.053, K_pa=200e3, nu=0.4)
exp = synthetic.synthetic_experiment(field, amplitudes=np.linspace(0.0, 1.0, 5), pixel_size_m=px,
                                     particle_diameter_m=d, F_per_pa=F,
                                     rng=np.random.default_rng(1))
write_frames(out / "bright", exp.brightfield)
write_frames(out / "dark", exp.darkfield)

settings = AnalysisSettings(pixel_size_m=px, frame_rate_hz=exp.frame_rate_hz,
                            particle_diameter_m=d, centre_px=exp.centre_px, F_per_pa=F,
                            sign="auto", darkfield_background_frame=0, quiet=False)
res = analyze_experiment(out / "bright", settings, darkfield=out / "dark")
write_analysis(res, out / "analysis")

last = res.particles[res.particles.frame == res.particles.frame.max()]
truth = exp.truth[exp.truth.frame == exp.truth.frame.max()].set_index("particle")
# match tracked particles to the truth by their reference position
from scipy.spatial import cKDTree  # noqa: E402

tree = cKDTree(truth[["X_m", "Y_m"]].to_numpy())
_, idx = tree.query(last[["X_m", "Y_m"]].to_numpy())
t = truth.iloc[idx]
err_u = last["u_r_m"].to_numpy() - t["u_r_m"].to_numpy()
print(f"particles tracked: {last.particle.nunique()} of {len(truth)}")
print(f"u_r error: rms {np.sqrt(np.mean(err_u**2)) / px:.3f} px "
      f"(largest |u_r| {np.abs(t['u_r_m']).max() / px:.2f} px)")
# full neighbourhoods: the sampling disk (r_s = 3 d) lies inside the pack, off the port and wall
r_s = 3 * d
full = ((last["r_ref_m"] > 4e-3 + r_s) & (last["r_ref_m"] < 0.053 - r_s)).to_numpy()
err_e = (last["eps_kk"].to_numpy() - t["eps_kk"].to_numpy())[full]
print(f"eps_kk error (full neighbourhoods): rms {np.sqrt(np.mean(err_e**2)):.2e} "
      f"(true eps_kk {t['eps_kk'].mean():.2e})")
ds = last["delta_sigma_eff_pa"].to_numpy()[full]
ds_true = t["delta_sigma_eff_pa"].to_numpy()[full]
print(f"delta sigma' sign right on {np.mean(np.sign(ds) == np.sign(ds_true)):.0%} of particles")
# radial averages smooth out the force-chain texture of each disk (contrast 0.5 here)
rad = res.radial[res.radial.frame == res.radial.frame.max()]
inner = (rad.r_m > 4e-3 + r_s) & (rad.r_m < 0.053 - r_s)
from photoporo import pressurised_cylinder  # noqa: E402

exact = pressurised_cylinder(rad.r_m[inner].to_numpy(), P=10e3, r0=4e-3, R=0.053, K=200e3,
                             nu=0.4).delta_sigma_eff
rel = rad.delta_sigma_eff_pa_mean[inner].to_numpy() / exact - 1
print(f"radially averaged delta sigma': median |relative error| {np.median(np.abs(rel)):.1%}")
print(f"wrote frames and tables to {out}")
