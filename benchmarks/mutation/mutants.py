"""The curated mutants of run_mutation.py: plausible one-line bugs that change results.

Each is one textual change to one file of ``src/photoporo`` (``old`` must occur exactly once in
that file, and the mutated file must still compile: run_mutation.py checks both). Groups are the
subpackages the score is reported for; GROUP_TESTS gives the test paths run first for a group.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mutant:
    group: str  # the subpackage the score is reported for
    path: str  # relative to src/photoporo
    old: str
    new: str
    bug: str
    equivalent: str = ""  # why it cannot change an observable result ("" if it can)


GROUPS = ("model", "exact+constitutive", "experiment", "phase", "sweeps", "fit",
          "files+results", "cli")

# the tests most related to each group, run first (then the rest of tests/)
GROUP_TESTS = {
    "model": ["tests/model", "tests/verification"],
    "exact+constitutive": ["tests/verification", "tests/core/test_constitutive.py"],
    "experiment": ["tests/experiment"],
    "phase": ["tests/phase"],
    "sweeps": ["tests/sweeps"],
    "fit": ["tests/fit"],
    "files+results": ["tests/core/test_files.py", "tests/core/test_results.py",
                      "tests/core/test_results_cf.py", "tests/core/test_results_folder.py"],
    "cli": ["tests/cli", "tests/core/test_parameters.py", "tests/core/test_units.py"],
}

# where a file was before the layout steps of this round (for --tree on an earlier commit)
MOVED = {"exact/steady.py": "exact.py", "exact/transient.py": "exact_transient.py",
         "exact/buckley_leverett.py": "buckley_leverett.py", "phase/fits.py": "phase_diagram.py",
         "phase/traces.py": "phase_diagram.py", "phase/crossover.py": "phase_diagram.py",
         "sweeps/cases.py": "sweeps.py", "sweeps/store.py": "sweeps.py",
         "cli/__init__.py": "cli.py",
         "experiment/photoelastic/intensity.py": "experiment/photoelastic.py",
         "experiment/photoelastic/calibration.py": "experiment/photoelastic.py"}

KN = "model/kernel_numba.py"
FITS = "phase/fits.py"

MUTANTS = [
    # ---- model: the numba kernel (default engine), the numpy reference, finite strain ------
    Mutant("model", KN, "ser_hoop[k] = 2.0 * (lam + G) * eps0 + (1.0 - b) * Pn",
           "ser_hoop[k] = 2.0 * (lam + G) * eps0 + Pn",
           "kernel: port hoop stress with -P_inj instead of -(1 - b) P_inj"),
    Mutant("model", KN, "eps0 = eps[0] + b * (Pn - p[0]) / (lam + 2.0 * G)",
           "eps0 = eps[0] + (Pn - p[0]) / (lam + 2.0 * G)",
           "kernel: port strain extrapolation without b"),
    Mutant("model", KN, "up[k] = k - 1 if dp[k] >= 0.0 else k",
           "up[k] = k if dp[k] >= 0.0 else k - 1", "kernel: upwind direction flipped"),
    Mutant("model", KN, "S_wc, S_ro, a_w, a_o = c[C_SWC], c[C_SRO], c[C_AW], c[C_AO]",
           "S_wc, S_ro, a_w, a_o = c[C_SRO], c[C_SWC], c[C_AW], c[C_AO]",
           "kernel: S_wc and S_ro swapped in the Corey mobilities"),
    Mutant("model", "model/engine_numba.py",
           "c[kn.C_SWC], c[kn.C_SRO], c[kn.C_AW], c[kn.C_AO] = prm.S_wc, prm.S_ro, prm.a_w, "
           "prm.a_o",
           "c[kn.C_SWC], c[kn.C_SRO], c[kn.C_AW], c[kn.C_AO] = prm.S_wc, prm.S_ro, prm.a_o, "
           "prm.a_w",
           "kernel constants: Corey exponents a_w and a_o swapped"),
    Mutant("model", KN, "dz[i] = b * (eps[i] - eps_old[i]) + (p[i] - p_old[i]) / M",
           "dz[i] = -b * (eps[i] - eps_old[i]) + (p[i] - p_old[i]) / M",
           "kernel: sign of the Biot coupling b d(eps)/dt in the storage"),
    Mutant("model", "model/engine_numba.py", "c[kn.C_CHAT], c[kn.C_QHAT] = nw.c_hat, nw.Q_hat",
           "c[kn.C_CHAT], c[kn.C_QHAT] = 0.0, nw.Q_hat",
           "kernel: injection-system compressibility c_sys V_sys dropped"),
    Mutant("model", KN, "elif ic[BROKE] == 0 and nS[N - 1] > lc[L_S_WC]:",
           "elif ic[BROKE] == 0 and nS[N - 1] > lc[L_S_WC] + 0.05:",
           "kernel: breakthrough detected at S_wc + 0.05 instead of S_wc"),
    Mutant("model", KN, "sc[VWP] += dt * two_pi_h * Fw[N]", "sc[VWP] += dt * two_pi_h * F[N]",
           "kernel: all produced fluid counted as water"),
    Mutant("model", "model/coupled.py",
           "up[1:N] = np.where(dp[1:N] >= 0.0, np.arange(N - 1), np.arange(1, N))",
           "up[1:N] = np.where(dp[1:N] >= 0.0, np.arange(1, N), np.arange(N - 1))",
           "numpy engine: upwind direction flipped"),
    Mutant("model", "model/coupled.py",
           "dzeta = b * (eps - eps_old) + (p - p_old) / M",
           "dzeta = b * (eps - eps_old) - (p - p_old) / M",
           "numpy engine: sign of the storage p/M"),
    Mutant("model", "model/transport.py",
           "return (cw * relperm_water(S, p.S_wc, p.a_w), co * relperm_oil(S, p.S_ro, p.a_o),",
           "return (cw * relperm_water(S, p.S_ro, p.a_w), co * relperm_oil(S, p.S_wc, p.a_o),",
           "numpy engine: S_wc and S_ro swapped in the mobilities"),
    Mutant("model", "model/hyperelastic.py",
           "return (G * (lr * lr - 1.0) + lam * lnJ) / J, (G * (lt * lt - 1.0) + lam * lnJ) / J",
           "return (G * (lr * lr - 1.0) + lam * lnJ) / J, (G * (lt * lt - 1.0) + lam * lnJ)",
           "finite strain: Cauchy hoop stress not divided by J (Kirchhoff)"),
    Mutant("model", "model/porosity.py", "return phi0 + b * (J - 1.0) + p / M",
           "return phi0 + b * (J - 1.0)", "finite strain: fluid content without p/M"),
    # ---- exact solutions and constitutive laws ----------------------------------------------
    Mutant("exact+constitutive", "constitutive.py",
           "return 2.0 * (lam + G) * eps0 + (1.0 - b) * P_inj",
           "return 2.0 * (lam + G) * eps0 + P_inj",
           "hoop_stress_at_port with -P_inj instead of -(1 - b) P_inj"),
    Mutant("exact+constitutive", "constitutive.py",
           "s = np.clip(1.0 - np.asarray(S_w, dtype=float) / (1.0 - S_ro), 0.0, 1.0)",
           "s = np.clip((1.0 - np.asarray(S_w, dtype=float) - S_ro) / (1.0 - S_ro), 0.0, 1.0)",
           "Corey oil: the textbook normalisation instead of the paper's"),
    Mutant("exact+constitutive", "constitutive.py",
           "return np.where(np.abs(s_t) > np.abs(s_r), diff, -diff)",
           "return np.where(s_t > s_r, diff, -diff)",
           "delta sigma' sign by the signed instead of the absolute components"),
    Mutant("exact+constitutive", "exact/steady.py",
           "A = -P / (2.0 * (lam + G) + 2.0 * G * R**2 / r0**2)",
           "A = -P / (2.0 * (lam + G) + 2.0 * G * R / r0)",
           "drained cylinder: R/r0 instead of R^2/r0^2"),
    Mutant("exact+constitutive", "exact/steady.py",
           "return Q * math.log(R / r0) / (2.0 * math.pi * h * mobility)",
           "return Q * math.log(R / r0) / (math.pi * h * mobility)",
           "steady injection pressure without the factor 2 of 2 pi h"),
    Mutant("exact+constitutive", "exact/transient.py",
           "S = M_inv + b * b / H\n    s = np.asarray(s, dtype=complex)",
           "S = M_inv + b / H\n    s = np.asarray(s, dtype=complex)",
           "transient exact solution: storage b/H instead of b^2/H"),
    Mutant("exact+constitutive", "exact/buckley_leverett.py",
           "return np.sqrt(r0 * r0 + xi_f * Q * t / (math.pi * h * phi))",
           "return np.sqrt(r0 * r0 + xi_f * Q * t / (2.0 * math.pi * h * phi))",
           "Buckley-Leverett front radius: 2 pi h instead of pi h"),
    # ---- experiment --------------------------------------------------------------------------
    Mutant("experiment", "experiment/strain.py",
           "sampling_radius_m = 3.0 * float(particle_diameter_m)",
           "sampling_radius_m = 2.0 * float(particle_diameter_m)",
           "default sampling radius r_s = 2 d instead of 3 d"),
    Mutant("experiment", "experiment/strain.py",
           "err = exx * c**2 + 2 * exy * s * c + eyy * s**2",
           "err = exx * c**2 + exy * s * c + eyy * s**2",
           "eps_rr rotation without the factor 2 on eps_xy"),
    Mutant("experiment", "experiment/strain.py",
           "Binv[..., 0, 1] = -B[..., 0, 1] / det_safe",
           "Binv[..., 0, 1] = B[..., 0, 1] / det_safe",
           "strain fit: sign of an off-diagonal of the 2x2 inverse"),
    Mutant("experiment", "experiment/photoelastic/calibration.py",
           "tq = float(stats.t.ppf(0.5 * (1.0 + confidence), dof))",
           "tq = float(stats.norm.ppf(0.5 * (1.0 + confidence)))",
           "stress-optic F interval with z instead of Student t"),
    Mutant("experiment", "experiment/radial.py",
           "std = np.where(n > 1, np.sqrt(s2 / np.where(n > 1, n - 1, 1)), np.nan)",
           "std = np.where(n > 1, np.sqrt(s2 / np.where(n > 1, n, 1)), np.nan)",
           "azimuthal average: spread with ddof 0 instead of 1"),
    Mutant("experiment", "experiment/linking.py",
           "pred = np.tile(np.asarray(shift)[::-1] * scale, (len(xy0), 1))",
           "pred = np.tile(np.asarray(shift) * scale, (len(xy0), 1))",
           "linking: global shift (row, col) taken as (x, y)"),
    Mutant("experiment", "experiment/photoelastic/gradient_numba.py",
           "out[r, c] = 0.5 * s", "out[r, c] = 0.25 * s",
           "G^2 (compiled): mean over 4 directions without the central-difference factor 2"),
    Mutant("experiment", "experiment/photoelastic/intensity.py",
           "return 0.5 * (gx**2 + gy**2 + gd1**2 + gd2**2)",
           "return 0.25 * (gx**2 + gy**2 + gd1**2 + gd2**2)",
           "G^2 (numpy reference): factor 1/4 instead of 1/2"),
    Mutant("experiment", "experiment/sizeclass.py", "    return order[cls]",
           "    return cls", "size classes indexed in sorted, not the given, order"),
    # ---- phase diagrams and statistics -------------------------------------------------------
    Mutant("phase", FITS,
           "    t = _t_quantile(0.5 + confidence / 2, o.dof)\n    se = np.sqrt(np.diag(o.cov))"
           "\n    log_A, B",
           "    t = _normal_quantile(0.5 + confidence / 2)\n    se = np.sqrt(np.diag(o.cov))"
           "\n    log_A, B",
           "power-law A, B intervals with z instead of Student t"),
    Mutant("phase", FITS,
           "    t = _t_quantile(0.5 + confidence / 2, o.dof)\n    se = np.sqrt(np.diag(o.cov))"
           "\n    beta, alpha",
           "    t = _normal_quantile(0.5 + confidence / 2)\n    se = np.sqrt(np.diag(o.cov))"
           "\n    beta, alpha",
           "linear (strength) fit intervals with z instead of Student t"),
    Mutant("phase", FITS, "float(cov[1, 1] + cov[2, 2] - 2 * cov[1, 2])",
           "float(cov[1, 1] + cov[2, 2] + 2 * cov[1, 2])",
           "collapse test: sign of the covariance in se(b_Q - b_eta)"),
    Mutant("phase", FITS, "    dof = x.size - 2", "    dof = x.size - 1",
           "OLS residual variance with n - 1 instead of n - 2"),
    Mutant("phase", "phase/traces.py", "delta = 0.5 * (y0 - y2) / den",
           "delta = 0.5 * (y2 - y0) / den",
           "fracture onset: sign of the parabolic peak refinement"),
    Mutant("phase", "phase/crossover.py",
           "out = np.where(s > 0, (np.where(s > 0, s, 1.0) / A) ** (1.0 / B), np.nan)",
           "out = np.where(s > 0, (np.where(s > 0, s, 1.0) / A) ** B, np.nan)",
           "crossover q* = ((alpha C + beta)/A)^B instead of ^(1/B)"),
    Mutant("phase", "phase/crossover.py",
           "J_pow = np.stack([np.full_like(C, -1.0 / B), -L / B**2], axis=-1)",
           "J_pow = np.stack([np.full_like(C, -1.0 / B), L / B**2], axis=-1)",
           "crossover band: sign of d log q*/dB"),
    # ---- sweeps ------------------------------------------------------------------------------
    Mutant("sweeps", "sweeps/cases.py",
           "\"numerics\": {k: jsonable(v) for k, v in numerics.to_dict().items()},",
           "\"numerics\": {k: jsonable(v) for k, v in numerics.to_dict().items()"
           " if k != \"output_times\"},",
           "case identity ignores output_times"),
    Mutant("sweeps", "sweeps/store.py",
           "ok = (record[\"format\"] == CASE_FORMAT and cid == path.stem\n"
           "                  and inputs_id(record[\"inputs\"]) == cid)",
           "ok = (cid == path.stem\n"
           "                  and inputs_id(record[\"inputs\"], record[\"format\"]) == cid)",
           "resume accepts a self-consistent case file of another format version"),
    Mutant("sweeps", "sweeps/store.py",
           "extra = sorted({k for r in rows for k in r} - set(lead) - set(TRAILING_COLUMNS))",
           "extra = list({k for r in rows for k in r} - set(lead) - set(TRAILING_COLUMNS))",
           "results.csv extra columns in set (hash) order"),
    Mutant("sweeps", "sweeps/store.py",
           "row[\"sigma_tilde_t_max\"] = hoop / p.K if hoop is not None else math.nan",
           "row[\"sigma_tilde_t_max\"] = hoop / p.M if hoop is not None else math.nan",
           "sigma~'_t,max scaled by M instead of K"),
    Mutant("sweeps", "sweeps/store.py",
           "if require_dataset and record.get(\"status\") == \"ok\"",
           "if False and record.get(\"status\") == \"ok\"",
           "resume reuses a case whose dataset file is missing"),
    # ---- fit ---------------------------------------------------------------------------------
    Mutant("fit", "fit/least_squares.py",
           "t = float(stats.t.ppf(0.5 + confidence / 2, max(self.dof, 1)))",
           "t = float(stats.norm.ppf(0.5 + confidence / 2))",
           "parameter intervals with z instead of Student t"),
    Mutant("fit", "fit/least_squares.py", "        cov = cov * s2",
           "        cov = cov * math.sqrt(s2)", "covariance scaled by s instead of s^2"),
    Mutant("fit", "fit/least_squares.py",
           "free=prob.free, value=value, initial=prob.theta0.copy(), stderr=value * se,",
           "free=prob.free, value=value, initial=prob.theta0.copy(), stderr=se,",
           "stderr of theta given as that of ln theta"),
    Mutant("fit", "fit/problem.py",
           "return (P_model - self.pressure_Pa) * self.weights(scale)",
           "return (P_model - self.pressure_Pa) / self.weights(scale)",
           "residuals multiplied by sigma instead of divided"),
    Mutant("fit", "fit/profile.py",
           "slope = C[:, i] / C[i, i] if C[i, i] > 0 else np.eye(p)[i]",
           "slope = np.eye(p)[i]",
           "misfit profile along the axis instead of the conditional direction"),
    # ---- files and results folders -----------------------------------------------------------
    Mutant("files+results", "files.py",
           "    return write_text_atomic(path, strict_json(data, null_means))",
           "    Path(path).write_text(strict_json(data, null_means))\n    return Path(path)",
           "JSON written directly instead of atomically"),
    Mutant("files+results", "files.py", "    clean = _strict(data, found)",
           "    clean = data", "NaN written into JSON (no sanitising)"),
    Mutant("files+results", "files.py",
           "    if isinstance(value, float) and not math.isfinite(value):",
           "    if isinstance(value, float) and math.isnan(value):",
           "infinity not sanitised in JSON"),
    Mutant("files+results", "files.py", "os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)",
           "os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)", "files 0600 whatever the umask"),
    Mutant("files+results", "results_folder.py",
           "        if path.stat().st_size != entry[\"bytes\"] or file_digest(path) != "
           "entry[\"sha256\"]:",
           "        if path.stat().st_size != entry[\"bytes\"]:",
           "manifest check ignores the checksums"),
    Mutant("files+results", "results_folder.py",
           "            if old.is_dir() and _complete(new):",
           "            if False:", "recovery does not finish a half-done swap"),
    Mutant("files+results", "files.py", "        lock.acquire()",
           "        pass", "no lock: two runs write one folder (or one sweep folder)"),
    Mutant("files+results", "results_folder.py", "    if foreign:", "    if False:",
           "a folder of the user's files is replaced (deleted)"),
    Mutant("files+results", "results.py", "    if not bad:\n        return ds",
           "    if True:\n        return ds", "NaN / inf written into netCDF attributes"),
    Mutant("files+results", "results.py", "    if ds.sizes[\"t\"] == 0 or",
           "    if False or", "a run file without time steps accepted"),
    # ---- cli ---------------------------------------------------------------------------------
    Mutant("cli", "cli/__init__.py", "        return EXIT_USAGE, str(exc)",
           "        return EXIT_FAILURE, str(exc)", "bad input exits 1 instead of 2"),
    Mutant("cli", "cli/__init__.py", "        if ch == \"\\n\":", "        if False:",
           "newlines in messages printed raw"),
    Mutant("cli", "cli/__init__.py", "    s = str(text).strip()", "    s = str(text)",
           "trailing newlines of library messages kept"),
    Mutant("cli", "parameters.py", "        if self.t_end < self.dt_min:",
           "        if self.t_end < 0:",
           "an end time below the smallest step accepted"),
    Mutant("cli", "cli/__init__.py",
           "    if isinstance(exc, ConvergenceError | ModelValidityError):\n"
           "        return EXIT_FAILURE, str(exc)",
           "    if isinstance(exc, ConvergenceError | ModelValidityError):\n"
           "        return EXIT_USAGE, str(exc)",
           "a run that gives up exits 2 (bad input) instead of 1"),
    Mutant("cli", "parameters.py", "return text.strip().lower() in (\"1\", \"true\", \"yes\")",
           "return bool(text.strip())", "--set FLAG=false read as true",
           equivalent="no field of Parameters or Numerics is a bool: the branch is never taken"),
    Mutant("cli", "units.py", "si = q.to(target).magnitude", "si = q.magnitude",
           "--set with a unit not converted to SI"),
    # ---- added after the first run (numbers go on from 64) --------------------------------
    Mutant("model", "model/finite_strain.py",
           "phiL = prm.phi + prm.b * (J - 1.0) + p / prm.M\n        kf, _",
           "phiL = prm.phi + prm.b * (J - 1.0)\n        kf, _",
           "finite strain: storage p/M dropped from the residual's fluid content"),
]
