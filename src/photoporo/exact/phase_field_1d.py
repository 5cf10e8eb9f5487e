"""A phase-field bar in tension, in closed form: Wu's PF-CZM, AT1 and AT2 (homogeneous, banded).

The reference of the two-dimensional model's damage law (issue 18, item 2.4). A bar of Young's
modulus E [Pa] under a uniform strain eps [-] with a uniform damage d [-] (no gradient) stores

.. math::
    \\psi(\\varepsilon, d) = g(d)\\,\\frac{E\\varepsilon^2}{2}
    + \\frac{G_f}{c_\\alpha \\ell}\\,\\alpha(d),\\qquad \\sigma = g(d)\\,E\\varepsilon,

per unit volume [J/m^3], with the fracture energy G_f [J/m^2] and the regularisation length
ell [m]. The models:

- ``pf-czm``: g = (1-d)^2 / ((1-d)^2 + a_1 d (1 - d/2)), alpha = 2d - d^2, c_alpha = pi;
- ``at1``: g = (1-d)^2, alpha = d, c_alpha = 8/3;
- ``at2``: g = (1-d)^2, alpha = d^2, c_alpha = 2;

with a_1 = 4 E G_f / (pi ell sigma_c^2) = 4 l_ch / (pi ell) (Wu, J. Mech. Phys. Solids 103,
2017, 72-99: linear softening, a_2 = -1/2, a_3 = 0; l_ch = E G_f / sigma_c^2 is Irwin's
length). On the damaged branch d > 0 the damage is stationary, dpsi/dd = 0, which gives the
strain as a closed function of d (:func:`homogeneous_response`). The peak stress is

.. math::
    \\sigma_{max}^{PF\\text{-}CZM} = \\sigma_c,\\qquad
    \\sigma_{max}^{AT1} = \\sqrt{\\frac{3 E G_f}{8 \\ell}},\\qquad
    \\sigma_{max}^{AT2} = \\frac{3\\sqrt 3}{16}\\sqrt{\\frac{E G_f}{\\ell}},

the first whatever ell is (Wu's design: the strength is an input), the others set by ell.
The homogeneous state past the peak is unstable in a long bar (the damage localises); it is the
response of one material point, the check of a cell-wise damage update and of the peak. The
localised PF-CZM band of a long bar is :func:`pfczm_band` (closed form: width pi ell, the
linear traction-separation law whatever ell), the check of the damage gradient term.
"""

from __future__ import annotations

import math

import numpy as np

MODELS = ("pf-czm", "at1", "at2")
_C_ALPHA = {"pf-czm": math.pi, "at1": 8.0 / 3.0, "at2": 2.0}
_A2 = -0.5  # Wu's linear softening


def _check(model: str, E: float, G_f: float, ell: float, sigma_c: float | None) -> None:
    if model not in MODELS:
        msg = f"model = {model!r} is not valid; choose one of {', '.join(MODELS)}"
        raise ValueError(msg)
    for name, value, unit in (("E", E, "Pa"), ("G_f", G_f, "J/m^2"), ("ell", ell, "m")):
        if not (math.isfinite(value) and value > 0.0):
            msg = f"{name} = {value!r} {unit} is not valid; it must be finite and > 0"
            raise ValueError(msg)
    if model == "pf-czm" and not (sigma_c is not None and math.isfinite(sigma_c)
                                  and sigma_c > 0.0):
        msg = f"sigma_c = {sigma_c!r} Pa is not valid; PF-CZM needs a finite strength > 0"
        raise ValueError(msg)


def pfczm_a1(*, E: float, G_f: float, ell: float, sigma_c: float) -> float:
    """Wu's a_1 = 4 E G_f / (pi ell sigma_c^2) [-].

    Args: E [Pa], G_f [J/m^2], ell [m], sigma_c [Pa].
    """
    _check("pf-czm", E, G_f, ell, sigma_c)
    return 4.0 * E * G_f / (math.pi * ell * sigma_c**2)


def degradation(d, *, model: str, a1: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The degradation g(d) [-] and its derivative g'(d) [-] of ``model`` (a1 [-]: PF-CZM only).

    For PF-CZM, with q = (1 - d)^2 and s = a_1 d (1 + a_2 d),

    .. math:: g = \\frac{q}{q + s},\\qquad g' = \\frac{q' s - q s'}{(q + s)^2}.
    """
    d = np.asarray(d, dtype=float)
    q, dq = (1.0 - d) ** 2, -2.0 * (1.0 - d)
    if model != "pf-czm":
        return q, dq
    s, ds = a1 * d * (1.0 + _A2 * d), a1 * (1.0 + 2.0 * _A2 * d)
    return q / (q + s), (dq * s - q * ds) / (q + s) ** 2


def _alpha(d, model: str) -> tuple[np.ndarray, np.ndarray]:
    d = np.asarray(d, dtype=float)
    if model == "pf-czm":
        return 2.0 * d - d**2, 2.0 - 2.0 * d
    if model == "at1":
        return d, np.ones_like(d)
    return d**2, 2.0 * d


def homogeneous_response(d, *, model: str, E: float, G_f: float, ell: float,
                         sigma_c: float | None = None) -> dict[str, np.ndarray]:
    """Strain [-], stress [Pa] and stored-plus-dissipated energy [J/m^3] on the damaged branch.

    Stationarity of psi in d at fixed strain gives, for 0 <= d < 1 (d = 0 is the onset),

    .. math::
        \\varepsilon(d)^2 = -\\frac{2 G_f\\,\\alpha'(d)}{c_\\alpha \\ell E\\,g'(d)},\\qquad
        \\sigma(d) = g(d) E \\varepsilon(d),\\qquad
        \\psi(d) = g(d)\\frac{E\\varepsilon(d)^2}{2} + \\frac{G_f}{c_\\alpha\\ell}\\alpha(d).

    Below the onset strain (:func:`onset_strain`) the bar is elastic, d = 0, sigma = E eps.
    For PF-CZM with linear softening the branch is exactly a straight line in the
    (eps, sigma) plane, from (sigma_c / E, sigma_c) to (:func:`ultimate_strain`, 0):

    .. math::
        \\sigma = \\sigma_c\\,\\frac{\\varepsilon_u - \\varepsilon}{\\varepsilon_u - \\sigma_c/E},
        \\qquad \\varepsilon_u = \\frac{2 G_f}{\\pi \\ell \\sigma_c},

    since with b = a_1 / 2 and u = 1 - d, g = u^2 / D with D = b + (1 - b) u^2, -g'(d) =
    2 b u / D^2, so eps = (sigma_c / E) D and sigma = sigma_c u^2 are both affine in u^2.
    The strain therefore grows with d only if b >= 1, i.e. a_1 >= 2 (ell <= 2 l_ch / pi); for
    a larger ell the homogeneous branch snaps back from the peak.

    Args:
        d: damage values [-] in [0, 1).
        model: ``"pf-czm"``, ``"at1"`` or ``"at2"``.
        E: Young's modulus [Pa]. G_f: fracture energy [J/m^2]. ell: regularisation length [m].
        sigma_c: tensile strength [Pa] (PF-CZM only).

    Returns:
        ``d``, ``strain`` [-], ``stress`` [Pa] and ``energy`` [J/m^3] (psi, equal to the work
        of the stress along the branch from eps = 0).
    """
    _check(model, E, G_f, ell, sigma_c)
    d = np.asarray(d, dtype=float)
    if np.any(~(d >= 0.0)) or np.any(d >= 1.0):
        msg = (f"d spans [{np.min(d)!r}, {np.max(d)!r}], which is not valid; the damage must "
               f"lie in [0, 1)")
        raise ValueError(msg)
    a1 = pfczm_a1(E=E, G_f=G_f, ell=ell, sigma_c=sigma_c) if model == "pf-czm" else 0.0
    g, dg = degradation(d, model=model, a1=a1)
    alpha, dalpha = _alpha(d, model)
    c = G_f / (_C_ALPHA[model] * ell)
    strain = np.sqrt(-2.0 * c * dalpha / (E * dg))
    return {"d": d, "strain": strain, "stress": g * E * strain,
            "energy": 0.5 * g * E * strain**2 + c * alpha}


def onset_strain(*, model: str, E: float, G_f: float, ell: float,
                 sigma_c: float | None = None) -> float:
    """Strain [-] at which damage starts: sigma_c / E (PF-CZM), sqrt(3 G_f / (8 ell E)) (AT1), 0
    (AT2, which damages from the first strain).

    Args: model; E [Pa]; G_f [J/m^2]; ell [m]; sigma_c [Pa] (PF-CZM only).
    """
    _check(model, E, G_f, ell, sigma_c)
    if model == "at2":
        return 0.0
    return float(homogeneous_response(0.0, model=model, E=E, G_f=G_f, ell=ell,
                                      sigma_c=sigma_c)["strain"])


def peak_stress(*, model: str, E: float, G_f: float, ell: float,
                sigma_c: float | None = None) -> float:
    """Peak [Pa] of the homogeneous stress-strain curve (the module's three closed forms).

    The peak of the stationary branch reached by continuation from d = 0 (a staggered solver
    with irreversibility). For PF-CZM with a_1 < 2 the broken state has less energy than the
    intact one already at sigma = sigma_c sqrt(a_1 / 2) = sqrt(2 E G_f / (pi ell)), where a
    global energy minimiser breaks instead.

    Args: model; E [Pa]; G_f [J/m^2]; ell [m]; sigma_c [Pa] (PF-CZM only).
    """
    _check(model, E, G_f, ell, sigma_c)
    if model == "pf-czm":
        return float(sigma_c)
    if model == "at1":
        return math.sqrt(3.0 * E * G_f / (8.0 * ell))
    return 3.0 * math.sqrt(3.0) / 16.0 * math.sqrt(E * G_f / ell)  # at d = 1/4


def ultimate_strain(*, E: float, G_f: float, ell: float, sigma_c: float) -> float:
    """PF-CZM strain [-] as d -> 1, where the stress vanishes: 2 G_f / (pi ell sigma_c).

    Near d = 1, g ~ (1-d)^2 / (a_1 (1 + a_2)) and alpha' = 2 (1 - d), so
    eps^2 -> 2 G_f a_1 (1 + a_2) / (pi ell E); then pi ell eps_u = 2 G_f / sigma_c is the
    final opening of the linear traction-separation law smeared over the width pi ell.

    Args: E [Pa], G_f [J/m^2], ell [m], sigma_c [Pa].
    """
    _check("pf-czm", E, G_f, ell, sigma_c)
    return 2.0 * G_f / (math.pi * ell * sigma_c)


def pfczm_band(x, *, sigma: float, E: float, G_f: float, ell: float,
               sigma_c: float) -> dict[str, np.ndarray | float]:
    """The localised PF-CZM crack band of a long bar at the softening stress sigma [Pa].

    In a bar the stress is uniform; with eps = sigma / (E g(d)) the damage equation
    c (alpha'(d) - 2 ell^2 d'') = (sigma^2 / 2E) (1/g)'(d), c = G_f / (pi ell), has the first
    integral ell^2 d'^2 = alpha(d) - (sigma^2 / 2Ec)(1/g(d) - 1) (d = d' = 0 far away), which
    for Wu's linear softening is ell^2 d'^2 = d (2 - d) [1 - s^2 / (1 - d)^2], s = sigma /
    sigma_c, and integrates in closed form:

    .. math::
        (1 - d(x))^2 = s^2 + (1 - s^2)\\sin^2\\frac{x}{\\ell}\\quad (|x| \\le \\pi\\ell/2),
        \\qquad d = 0 \\text{ outside},

        w = \\int \\frac{\\sigma}{E}\\left(\\frac{1}{g(d)} - 1\\right) dx
        = \\frac{2 G_f}{\\sigma_c}\\left(1 - \\frac{\\sigma}{\\sigma_c}\\right).

    The band keeps the width pi ell from onset to failure (no shrinking, so irreversibility
    does not alter it), its peak damage is 1 - s, and the stress-opening law is the linear
    traction-separation law, the same for every ell (Wu 2017): the cohesive reference that
    the regularised model must reproduce. The bar's end displacement over a length L is
    sigma L / E + w.

    Args:
        x: distance from the band's centre [m] (any shape).
        sigma: bar stress [Pa], 0 < sigma <= sigma_c.
        E: Young's modulus [Pa]. G_f: fracture energy [J/m^2]. ell: regularisation length [m].
        sigma_c: tensile strength [Pa].

    Returns:
        ``d`` [-] at x, ``opening`` w [m], ``half_width`` pi ell / 2 [m] and ``peak`` 1 - s [-].
    """
    _check("pf-czm", E, G_f, ell, sigma_c)
    if not (math.isfinite(sigma) and 0.0 < sigma <= sigma_c):
        msg = (f"sigma = {sigma!r} Pa is not valid; the softening stress must lie in "
               f"(0, sigma_c] = (0, {sigma_c!r}] Pa")
        raise ValueError(msg)
    s = sigma / sigma_c
    x = np.asarray(x, dtype=float)
    inside = np.abs(x) <= 0.5 * math.pi * ell
    u = np.sqrt(s * s + (1.0 - s * s) * np.sin(np.minimum(np.abs(x), 0.5 * math.pi * ell)
                                                / ell) ** 2)
    return {"d": np.where(inside, 1.0 - u, 0.0), "opening": 2.0 * G_f / sigma_c * (1.0 - s),
            "half_width": 0.5 * math.pi * ell, "peak": 1.0 - s}
