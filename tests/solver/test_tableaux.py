"""Butcher tableaux: consistency and the order conditions of both pair members."""

import numpy as np
import pytest

from hipstudy.solver.tableaux import DOPRI54, RKF45, TABLEAUX

# Exact rational conditions evaluated in float64: rounding only (~1e-15).
TOL = 1e-13


def conditions(a, b, c):
    """Order conditions (value, required) of the rooted trees up to order 5, by order."""
    ac = a @ c
    return {
        1: [(b.sum(), 1.0)],
        2: [(b @ c, 1 / 2)],
        3: [(b @ c**2, 1 / 3), (b @ ac, 1 / 6)],
        4: [(b @ c**3, 1 / 4), (b @ (c * ac), 1 / 8), (b @ (a @ c**2), 1 / 12),
            (b @ (a @ ac), 1 / 24)],
        5: [(b @ c**4, 1 / 5), (b @ (c**2 * ac), 1 / 10), (b @ (c * (a @ c**2)), 1 / 15),
            (b @ (c * (a @ ac)), 1 / 30), (b @ ac**2, 1 / 20), (b @ (a @ c**3), 1 / 20),
            (b @ (a @ (c * ac)), 1 / 40), (b @ (a @ (a @ c**2)), 1 / 60),
            (b @ (a @ (a @ ac)), 1 / 120)],
    }


@pytest.mark.parametrize("tableau", [RKF45, DOPRI54], ids=lambda t: t.name)
def test_explicit_and_consistent(tableau):
    n = tableau.stages
    assert tableau.a.shape == (n, n) and tableau.b.shape == tableau.b_embedded.shape == (n,)
    assert np.all(np.triu(tableau.a) == 0.0)  # explicit
    # Row sums are the nodes: the kernel evaluates stage s at t + c_s h.
    np.testing.assert_allclose(tableau.a.sum(axis=1), tableau.c, rtol=0, atol=TOL)
    assert TABLEAUX[tableau.name] is tableau


@pytest.mark.parametrize("tableau", [RKF45, DOPRI54], ids=lambda t: t.name)
def test_propagated_weights_are_fifth_order(tableau):
    # Local extrapolation: the solution advances with the 5th-order member.
    assert tableau.order == 5
    for order, pairs in conditions(tableau.a, tableau.b, tableau.c).items():
        for value, required in pairs:
            assert value == pytest.approx(required, abs=TOL), (order, value, required)


@pytest.mark.parametrize("tableau", [RKF45, DOPRI54], ids=lambda t: t.name)
def test_embedded_weights_are_fourth_order_not_fifth(tableau):
    table = conditions(tableau.a, tableau.b_embedded, tableau.c)
    for order in (1, 2, 3, 4):
        for value, required in table[order]:
            assert value == pytest.approx(required, abs=TOL), (order, value, required)
    # The error estimate b - b_embedded must not vanish at 5th order.
    assert max(abs(value - required) for value, required in table[5]) > 1e-4


@pytest.mark.parametrize("tableau", [RKF45, DOPRI54], ids=lambda t: t.name)
def test_error_exponent_is_that_of_the_fourth_order_estimate(tableau):
    # The estimate is the 4th-order member's local error, O(h^5): h_new ∝ err^(-1/5),
    # the exponent the kernel had as a literal -0.2 before it was derived (issue #14).
    assert tableau.error_exponent == -0.2
    assert kernel_parameters_exponent(tableau) == -0.2
    # The spatial kernel reads it from its parameter vector too (it was a named -0.2).
    from hipstudy.config.spatial_case import spatial_case
    from hipstudy.solver import spatial_kernel as sk
    from hipstudy.solver.spatial_integrate import kernel_parameters

    p = kernel_parameters(spatial_case(duration_s=0.01), tableau)
    assert p[sk.P_ERROR_EXPONENT] == tableau.error_exponent


def kernel_parameters_exponent(tableau) -> float:
    from hipstudy.config import build_case, compose
    from hipstudy.solver import kernel as k
    from hipstudy.solver.integrate import kernel_parameters

    return float(kernel_parameters(build_case(compose([])), tableau)[k.P_ERROR_EXPONENT])
