"""The inflection point of f_w (the Newton safeguard of the transport step) by brute force.

RelativePermeability finds the argmax of f_w' on the lattice S = k / 200,000 in two passes;
the reference evaluates f_w' at every one of the 200,001 lattice points (the former code) and
an independent closed form: for a_w = a_o = 2 and S_wc = S_ro = 0 the maximum of f_w' solves a
cubic, checked against numpy's polynomial roots.
"""

import numpy as np
import pytest

from photoporo import Parameters
from photoporo.model.transport import INFLECTION_LATTICE, RelativePermeability


def brute_force(kr: RelativePermeability) -> float:
    S = np.linspace(0.0, 1.0, INFLECTION_LATTICE + 1)
    _, df = kr.fractional_flow_and_derivative(S)
    return float(S[np.argmax(df)])


@pytest.mark.parametrize("a_w, a_o", [(2.0, 2.0), (1.0, 1.0), (3.0, 1.5), (1.0, 4.0),
                                      (6.0, 6.0), (4.0, 1.0)])
@pytest.mark.parametrize("S_wc, S_ro", [(0.0, 0.0), (0.1, 0.3), (0.25, 0.05)])
@pytest.mark.parametrize("eta_o", [0.001, 29.13, 291.3])
def test_two_pass_search_equals_the_full_lattice(a_w, a_o, S_wc, S_ro, eta_o):
    p = Parameters.paper().replace(a_w=a_w, a_o=a_o, S_wc=S_wc, S_ro=S_ro, eta_o=eta_o)
    kr = RelativePermeability(p)
    assert kr.S_inflection == brute_force(kr)


def test_quadratic_corey_closed_form():
    # f = S^2 / (S^2 + (1 - S)^2 / M): f' is largest where f'' = 0. With g = S^2, h = (1-S)^2/M,
    # f' = 2 S (1 - S) / M / (S^2 + (1-S)^2/M)^2; d/dS of log f' = 0 gives
    # (1 - 2 S) / (S (1 - S)) = 2 (2 S - 2 (1 - S) / M) / (S^2 + (1 - S)^2 / M)  (a quartic).
    p = Parameters.paper().replace(a_w=2.0, a_o=2.0, S_wc=0.0, S_ro=0.0)
    M = (p.k0 / p.eta_w) / (p.k0 / p.eta_o)  # mobility ratio lambda_w / lambda_o at end points
    kr = RelativePermeability(p)
    # (1 - 2S)(S^2 + (1-S)^2/M) - 4 S (1-S)(S - (1-S)/M) = 0, expanded with numpy.polynomial
    P = np.polynomial.Polynomial
    S = P([0.0, 1.0])
    poly = (1 - 2 * S) * (S**2 + (1 - S) ** 2 / M) - 4 * S * (1 - S) * (S - (1 - S) / M)
    roots = [r.real for r in poly.roots() if abs(r.imag) < 1e-12 and 0 < r.real < 1]
    _, df = kr.fractional_flow_and_derivative(np.array(roots))
    S_star = roots[int(np.argmax(df))]
    assert kr.S_inflection == pytest.approx(S_star, abs=1.0 / INFLECTION_LATTICE)
