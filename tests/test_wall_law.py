"""The three-layer law of the wall and its inversion for u*."""
import numpy as np
import pytest

from sph import wall_law as wl


@pytest.mark.parametrize("y_join", [wl.Y_SUB, wl.Y_LOG])
def test_continuous_across_layers(y_join):
    eps = 1e-9
    assert wl.u_plus(y_join * (1 - eps)) == pytest.approx(wl.u_plus(y_join * (1 + eps)), abs=1e-7)


def test_layers_are_the_published_forms():
    assert wl.u_plus(2.0) == 2.0
    assert wl.u_plus(1000.0) == pytest.approx(np.log(1000.0) / 0.41 + 5.2)


@pytest.mark.parametrize("y_plus", np.logspace(-1, 4, 23))
def test_u_star_inverts_the_law(y_plus):
    nu, y, u_star = 1e-6, 0.003, None
    u_star = y_plus * nu / y
    U = wl.u_plus(y_plus) * u_star
    assert wl.u_star(U, y, nu) == pytest.approx(u_star, rel=1e-9)


def test_sublayer_gives_the_laminar_shear():
    U, y, nu = 0.01, 1e-4, 1e-6        # Re_y = 1: sublayer
    assert wl.u_star(U, y, nu) ** 2 == pytest.approx(nu * U / y)


def test_no_flow_no_stress():
    assert wl.u_star(0.0, 0.01, 1e-6) == 0.0
