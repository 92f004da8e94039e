"""The neighbour passes: velocity gradient (16), viscous operator (7), conservation.

Each test builds a scene, sets a velocity field and takes one step through
the public ``Simulation`` API, then reads the rates of that step: the
accelerations (``sim.ax``...), the Smagorinsky viscosity (``sim.nu_t``) and
the density change.
"""
import math

import numpy as np
import pytest

from sph import eos, kernel, scene, simulation, viscosity


def block(dim, n, r0=0.01, periodic=False, **physics):
    L = n * r0
    periodic = list(periodic) if isinstance(periodic, (list, tuple)) else [periodic] * dim
    raw = {
        "name": "block", "dimension": dim,
        "domain": {"lo": [0.0] * dim, "hi": [L] * dim, "periodic": periodic},
        "particles": {"spacing": r0, "h_over_spacing": 1.3},
        "phases": {"water": {"rho0": 1000.0, "mu": 1.0, "c0": 10.0}},
        "fluid": [{"phase": "water", "lo": [0.0] * dim, "hi": [L] * dim}],
        "gravity": {"magnitude": 0.0},
        "physics": physics,
        "time": {"end": 1.0, "output_interval": 1.0},
    }
    return simulation.Simulation(scene.resolve(raw))


def positions(sim):
    return np.stack([c for c in (sim.x, sim.y, sim.z) if c is not None], axis=1)


def velocities(sim):
    return [c for c in (sim.u, sim.v, sim.w) if c is not None]


def one_step(sim, field, margin_h=2.0):
    """Set v = field(r), take one step; returns (interior mask, rho before, by particle id).

    Interior: farther than margin_h * h + r0/2 from every non-periodic side."""
    for comp, values in zip(velocities(sim), field(positions(sim)).T):
        comp[:] = values
    rho0 = sim.rho.copy()
    status, _, steps = sim.advance(1.0, 1)
    assert steps == 1
    n = round(sim.grid.length[0] / sim.r0)
    margin = (margin_h * sim.h + 0.5 * sim.r0) / sim.r0
    pos = positions(sim) / sim.r0
    closed = ~sim.grid.periodic[: sim.dim]
    inside = np.all(((pos > margin) & (pos < n - margin)) | ~closed, axis=1)
    return inside, rho0[sim.pid]


def lattice_first_moment(dim, h_over_r0):
    """M = sum_b V_b (r_b - r_a) (x) grad_a W_ab on the unit lattice: I up to the lattice error."""
    rb = viscosity.lattice_offsets(dim, h_over_r0)
    F = viscosity.gradient_factors(dim, h_over_r0, np.linalg.norm(rb, axis=1), kernel.CUBIC_SPLINE)
    return np.einsum("bi,bj->ij", rb, -F[:, None] * rb)


def strain_norm(G):
    S = 0.5 * (G + G.T)
    return math.sqrt(2.0 * np.sum(S * S))


@pytest.mark.full
@pytest.mark.parametrize("dim", [2, 3])
def test_velocity_gradient_of_a_linear_field_is_exact_in_the_interior(dim):
    """(16) returns A M for v = A r, where M, the lattice's discrete first moment, is the
    identity up to 1.1 % (2D) / 0.7 % (3D) at h = 1.3 r0: exact up to that lattice error.
    Read through (15) with C_S = 1: nu_t = h^2 |S(A M)|."""
    M = lattice_first_moment(dim, 1.3)
    assert np.allclose(M, np.eye(dim) * M[0, 0]) and abs(M[0, 0] - 1) < 0.015
    rng = np.random.default_rng(1)
    for A in (rng.standard_normal((dim, dim)), np.triu(np.ones((dim, dim)), 1)):
        sim = block(dim, 14 if dim == 2 else 9, les={"model": "smagorinsky", "C_S": 1.0})
        inside, _ = one_step(sim, lambda r: r @ A.T)
        assert inside.sum() > 10
        expected = strain_norm(A @ M) * sim.h**2
        assert np.allclose(sim.nu_t[inside], expected, rtol=1e-9)


@pytest.mark.full
def test_rigid_rotation_has_no_strain():
    """The sign convention of (16): a rotation gives S = 0, so nu_t = 0."""
    sim = block(2, 14, les={"model": "smagorinsky", "C_S": 1.0})
    inside, _ = one_step(sim, lambda r: np.stack([r[:, 1], -r[:, 0]], axis=1))
    assert np.abs(sim.nu_t[inside]).max() < 1e-9 * sim.h**2


@pytest.mark.full
def test_continuity_of_a_linear_field():
    """(9): drho/dt = -rho tr(A M) for v = A r in the interior."""
    A = np.array([[0.3, 0.2], [-0.1, 0.5]])
    sim = block(2, 14)
    rho_before = sim.rho.copy()
    inside, rho0 = one_step(sim, lambda r: r @ A.T)
    M = lattice_first_moment(2, 1.3)
    rate = (sim.rho - rho0) / sim.dt_ref
    assert np.allclose(rate[inside], -1000.0 * np.trace(A @ M), rtol=1e-9)


def shear(r):
    v = np.zeros_like(r)
    v[:, 0] = r[:, 1] ** 2 * 100.0                 # u = 100 y^2: nu laplacian(v) = (200 nu, 0, 0)
    return v


@pytest.mark.full
@pytest.mark.parametrize("dim, raw_ratio", [(2, 0.962), (3, 0.954)])
def test_viscous_operator_on_a_quadratic_field(dim, raw_ratio):
    """With the continuum C_mu the lattice sums give ~96 % (2D) / 95 % (3D) of nu lap v at
    h = 1.3 r0 (method.md); with the lattice correction exactly nu lap v (to 1e-9)."""
    nu = 1.0 / 1000.0
    # periodic along x (and z); the closed y sides move the pressure of the rows
    # next to them, so the interior keeps 4h away from them
    periodic = [True, False, True][:dim]
    for correction, ratio, tol in (("none", raw_ratio, 1e-3), ("lattice", 1.0, 1e-9)):
        sim = block(dim, 16, periodic=periodic, lattice_correction=correction)
        inside, _ = one_step(sim, shear, margin_h=4.0)
        assert inside.sum() >= 16
        ax = sim.ax[inside]
        assert np.allclose(ax / (200.0 * nu), ratio, rtol=tol)
        assert np.abs(sim.ay[inside]).max() < 1e-9 * abs(ax).max()


def continuum_ratio(dim, kind=kernel.CUBIC_SPLINE, eps=viscosity.REGULARISER):
    """What the continuum operator delivers with the 0.01 h^2 regulariser of (7), kernel ``kind``
    (the integrals of w'(q) q^(d+1), by the trapezoid rule: independent of ``kernel.mean_q``)."""
    q = np.linspace(1e-6, 2.0, 200001)
    weight = kernel.shape_derivative_on(q, kind) * q ** (dim + 1)
    return np.trapezoid(weight * q / np.sqrt(q * q + eps), q) / np.trapezoid(weight, q)


KINDS = [pytest.param(k, id=name) for k, name in enumerate(kernel.KERNELS)]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dim", [2, 3])
def test_continuum_constant_is_the_limit_of_the_lattice_sums(dim, kind):
    """C_mu = 2d(d+2)/((d+1)<q>), <q> of each kernel: on a fine lattice (h = 5 r0) the discrete
    operator tends to the continuum one, which differs from nu lap v only by the regulariser
    (about 0.5 %).  The Laplacian of a quadratic field, for every kernel."""
    target = continuum_ratio(dim, kind)
    assert 0.99 < target < 1.0
    assert viscosity.lattice_ratio(dim, 5.0, kind) == pytest.approx(target, abs=1.5e-3)
    assert abs(viscosity.lattice_ratio(dim, 5.0, kind) - target) < abs(viscosity.lattice_ratio(dim, 1.3, kind) - target)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("h_over_r0", [1.3, 1.8, 2.5])
def test_the_lattice_correction_gives_nu_laplacian_on_the_lattice_for_every_kernel(dim, kind, h_over_r0):
    """C_mu = C / (lattice ratio): (7)'s sums on the lattice give exactly nu lap v = 2 nu for u = y^2,
    for each kernel across the h / r0 range the scene schema allows, and nothing across the shear."""
    a = viscosity.operator_on_lattice(dim, h_over_r0, viscosity.constant(dim, h_over_r0, "lattice", kind), kind,
                                      nu=0.7)
    assert a[0] == pytest.approx(1.4, rel=1e-12)
    assert np.abs(a[1:]).max() < 1e-12


def test_continuum_constants():
    assert viscosity.continuum_constant(2, kernel.CUBIC_SPLINE) == pytest.approx(112 / 15)
    assert viscosity.continuum_constant(3, kernel.CUBIC_SPLINE) == pytest.approx(525 / 62)


@pytest.mark.full
def test_total_momentum_is_conserved_without_walls_and_gravity():
    sim = block(2, 30, periodic=True, les={"model": "smagorinsky", "C_S": 0.02},
                artificial_viscosity={"alpha": 0.1})
    rng = np.random.default_rng(2)
    sim.u[:] = 0.3 * rng.standard_normal(sim.n)
    sim.v[:] = 0.3 * rng.standard_normal(sim.n)
    sim.rho[:] *= 1 + 0.005 * rng.standard_normal(sim.n)
    before = np.array([np.sum(sim.mass * sim.u), np.sum(sim.mass * sim.v)])
    scale = np.sum(sim.mass * np.hypot(sim.u, sim.v))
    status, _, steps = sim.advance(1.0, 50)
    assert steps == 50
    after = np.array([np.sum(sim.mass * sim.u), np.sum(sim.mass * sim.v)])
    assert np.abs(after - before).max() < 1e-12 * scale
    assert np.abs(sim.u).max() > 0.1  # the flow did move


@pytest.mark.parametrize("dim", [2, 3])
def test_sheared_lattice_ratio_is_the_average_over_row_slides(dim):
    """sheared_lattice_ratio integrates along x; a Monte Carlo over random slides of the rows
    (the particle's own row fixed) must agree with it."""
    h, rng, trials = 1.3, np.random.default_rng(7), 300
    C = viscosity.continuum_constant(dim, kernel.CUBIC_SPLINE)
    base = viscosity.lattice_offsets(dim, 3.0)        # a lattice wider than the support
    results = []
    for _ in range(trials):
        pts = base.copy()
        rows = {key: rng.uniform(0, 1) for key in map(tuple, np.unique(pts[:, 1:], axis=0))}
        own = tuple(np.zeros(dim - 1))
        pts[:, 0] += [0.0 if tuple(p[1:]) == own else rows[tuple(p[1:])] for p in pts]
        r = np.linalg.norm(pts, axis=1)
        pts, r = pts[(r < 2 * h) & (r > 0)], r[(r < 2 * h) & (r > 0)]
        F = viscosity.gradient_factors(dim, h, r, kernel.CUBIC_SPLINE)
        vdotr = pts[:, 1] ** 2 * pts[:, 0]
        Pi = -C * vdotr / (h * np.sqrt(r * r + viscosity.REGULARISER * h * h))
        results.append(np.sum(Pi * F * pts[:, 0]) / 2.0)
    mc, err = np.mean(results), np.std(results) / np.sqrt(trials)
    cubic = kernel.CUBIC_SPLINE
    assert viscosity.sheared_lattice_ratio(dim, h, cubic) == pytest.approx(mc, abs=4 * err + 1e-4)
    # the arrangements order as the notes say: lattice < sheared < continuum
    assert (viscosity.lattice_ratio(dim, h, cubic) < viscosity.sheared_lattice_ratio(dim, h, cubic)
            < continuum_ratio(dim))


def _pairs(sim):
    """(r_ab, V_b F_ab) for every pair by numpy (periodic box, minimum image; 0 beyond 2h and for a = b)."""
    pos = positions(sim)
    L = sim.grid.length[: sim.dim]
    d = pos[:, None, :] - pos[None, :, :]
    d -= L * np.round(d / L)
    r = np.linalg.norm(d, axis=2)
    kind = kernel.CUBIC_SPLINE
    F = kernel.sigma(sim.dim, kind) / sim.h ** (sim.dim + 2) * kernel.shape_derivative_over_q_on(r / sim.h, kind)
    np.fill_diagonal(F, 0.0)
    return d, F * (sim.mass / sim.rho)[None, :]


def _residue(sim):
    """sum_b V_b grad_a W_ab per particle: the zeroth-order error of the SPH gradient on the
    particles' arrangement."""
    d, VF = _pairs(sim)
    return np.einsum("ab,abk->ak", VF, d)


def _rkgc_residue(sim):
    """sum_b V_b (B_a + B_b) grad_a W_ab, B_a = (-sum_b V_b F_ab r_ab (x) r_ab)^-1: the RKGC form's
    zeroth-order error (``forces.momentum``), the uniform pressure's force over -p/rho."""
    d, VF = _pairs(sim)
    B = np.linalg.inv(-np.einsum("ab,abk,abl->akl", VF, d, d))
    return np.einsum("akl,al->ak", B, _residue(sim)) + np.einsum("ab,bkl,abl->ak", VF, B, d)


@pytest.mark.interpreted
@pytest.mark.parametrize("form", ["symmetric", "interface", "difference", "rkgc"])
def test_a_uniform_pressure_on_a_jittered_arrangement(form):
    """Issue 21 item 2, the instrument: 100 Pa everywhere, particles jittered by up to 0.15 r0, at
    rest. The difference form exerts no force to round-off; the two antisymmetric forms exert
    exactly -2 p/rho sum_b V_b grad_a W_ab (the arrangement's zeroth-order error, which only moving
    the particles can remove: for pair forces p g_ab with g_ab = -g_ba, sum_b g_ab = 0 for every a
    is a condition on the arrangement, not on the formula). With a non-uniform pressure the
    antisymmetric forms conserve momentum to round-off and the difference form does not. The RKGC
    form (Zhang, Adams & Hu 2024) exerts -p/rho sum_b V_b (B_a + B_b) grad_a W_ab: the correction
    matrices do not remove the residue on an arrangement not relaxed for them."""
    sim = block(2, 16, periodic=True, pressure_gradient=form)
    rng = np.random.default_rng(11)
    L = sim.grid.length[0]
    for c in (sim.x, sim.y):
        c[:] = np.mod(c + 0.15 * sim.r0 * rng.uniform(-1, 1, sim.n), L)
    p0 = 100.0
    sim.rho[:] = eos.tait_density(p0, sim.phase_rho0[0], sim.phase_B[0], sim.phase_gamma[0])
    sim.evaluate_rates()
    assert np.allclose(sim.p, p0, rtol=1e-12)
    a = np.stack([sim.ax, sim.ay], axis=1)
    scale = p0 / (sim.rho[0] * sim.r0)           # the force of a pressure difference p0 across r0
    residue = -2.0 * p0 / sim.rho[:, None] * _residue(sim)
    if form == "rkgc":
        plain = np.abs(residue).max()
        residue = -p0 / sim.rho[:, None] * _rkgc_residue(sim)
        assert np.abs(residue).max() > plain          # not smaller than (8)'s (measured: 1.12 times)
    if form == "difference":
        assert np.abs(a).max() < 1e-10 * scale
    else:
        assert np.abs(residue).max() > 0.05 * scale                   # the jitter's residue is real
        assert np.allclose(a, residue, rtol=1e-9, atol=1e-9 * scale)
    # a pressure that varies: which forms conserve momentum
    sim.rho[:] *= 1 + 1e-3 * rng.standard_normal(sim.n)
    sim.evaluate_rates()
    total = np.abs([np.sum(sim.mass * sim.ax), np.sum(sim.mass * sim.ay)]).max()
    gross = np.sum(sim.mass * np.hypot(sim.ax, sim.ay))
    if form == "difference":
        assert total > 1e-3 * gross
    else:
        assert total < 1e-12 * gross


@pytest.mark.interpreted
@pytest.mark.parametrize("dim", [2, 3])
def test_the_rkgc_form_is_exact_for_a_linear_pressure_on_a_lattice(dim):
    """Issue 21 item 2: on a lattice a linear pressure's SPH gradient is off by the lattice moment
    M - I (1 % at h = 1.3 r0) in the interface form; the RKGC form weighs it by M^-1 and is exact
    where the neighbourhood's matrices agree (particles 4h inside a block without walls)."""
    n = 16 if dim == 2 else 14
    grad = np.array([300.0, -200.0, 100.0][:dim])    # Pa/m
    result = {}
    for form in ("interface", "rkgc"):
        sim = block(dim, n, pressure_gradient=form)
        pos = positions(sim)
        p = 1000.0 + pos @ grad
        sim.rho[:] = eos.tait_density(p, sim.phase_rho0[0], sim.phase_B[0], sim.phase_gamma[0])
        sim.mass[:] = sim.rho * sim.r0 ** dim                 # equal volumes: V_b = r0^dim
        sim.evaluate_rates()                                  # sorts the particles: positions again
        pos = positions(sim)
        a = np.stack([c for c in (sim.ax, sim.ay, sim.az) if c is not None], axis=1)
        inside = np.all((pos > 4 * sim.h) & (pos < n * sim.r0 - 4 * sim.h), axis=1)
        assert inside.sum() >= 4 ** dim
        exact = -grad[None, :] / sim.rho[inside, None]
        result[form] = np.abs(a[inside] - exact).max() / np.abs(exact).max()
    assert result["rkgc"] < 1e-9
    assert result["interface"] > 5e-3                  # the lattice moment's error is real
