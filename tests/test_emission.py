"""The irregular BM and its stapes emission by three routes (FE, waves, Born)."""

from __future__ import annotations

import numpy as np
import pytest
from models import FE_READING, PAPER_MESH, SMALL

from cochlea import Mesh, emission, emission_spectrum, fe, roughness, section, segments, wfe

F = 4000.0          # Hz: the bump at 10 mm lies at this frequency's peak (10.9 mm)


def stapes_mean(res):
    area = section.cross_section(res.segments.model, res.segments.mesh).face_area
    return complex(area @ res.pressure[0] / area.sum())


def rough(eps, g=None, model=FE_READING):
    return roughness.irregular(model, roughness.bump(model, 10e-3) if g is None else g, eps=eps)


def test_eps_zero_is_the_smooth_model_to_the_bit():
    smooth = fe.solve(FE_READING, F, SMALL)
    zero = fe.solve(rough(0.0), F, SMALL)
    assert np.array_equal(zero.pressure, smooth.pressure)
    w0, w1 = wfe.analyse(FE_READING, F, SMALL), wfe.analyse(rough(0.0), F, SMALL)
    assert np.array_equal(w0.k, w1.k)
    e = emission.fe_emission(rough(0.0), F, SMALL)
    assert e.delta_z == 0 and e.reflection == 0
    assert np.array_equal(FE_READING.bm_impedance(F, [0.01]), rough(0.0).bm_impedance(F, [0.01]))


def test_samples_equal_the_callable_on_the_centres():
    g = roughness.bump(FE_READING, 10e-3)
    samples = g(SMALL.x_centres(FE_READING))
    a = segments.segment_stiffness(rough(1e-3, g), F, SMALL)
    b = segments.segment_stiffness(rough(1e-3, samples), F, SMALL)
    assert np.array_equal(a.bm, b.bm)


def test_the_stapes_pressure_by_elimination_from_the_helicotrema_is_fe_solve_s():
    res = fe.solve(rough(1e-3), F, PAPER_MESH)
    z = emission.stapes_pressure(rough(1e-3), F, PAPER_MESH)
    assert abs(z / stapes_mean(res) - 1) < 1e-10
    e = emission.fe_emission(rough(1e-3), F, PAPER_MESH)
    direct = stapes_mean(res) - stapes_mean(fe.solve(FE_READING, F, PAPER_MESH))
    assert abs(e.delta_z / direct - 1) < 1e-8


def test_the_irregular_model_s_power_balance_closes():
    p_in, p_diss = fe.power_balance(fe.solve(rough(1e-2), F, PAPER_MESH))
    assert abs(p_in / p_diss - 1) < 1e-10


@pytest.fixture(scope="module")
def routes():
    out = {}
    for eps in (1e-3, 2e-3):
        m = rough(eps)
        out[eps] = {"fe": emission.fe_emission(m, F, PAPER_MESH),
                    "waves": emission.wave_emission(m, F, PAPER_MESH),
                    "born": emission.born_emission(m, F, PAPER_MESH, incident="fe"),
                    "born waves": emission.born_emission(m, F, PAPER_MESH),
                    "slow wave": emission.born_emission(m, F, PAPER_MESH,
                                                        incident="slow wave")}
    return out


@pytest.mark.parametrize("route", ["waves", "born", "born waves"])
def test_the_routes_agree_at_eps_1e_3(routes, route):
    a, b = routes[1e-3]["fe"], routes[1e-3][route]
    assert abs(abs(b.delta_z) / abs(a.delta_z) - 1) < 0.05
    assert abs(np.angle(b.delta_z / a.delta_z)) / (2 * np.pi) < 0.02
    assert abs(b.reflection / a.reflection - 1) < 0.05


def test_fe_and_born_differ_by_eps_squared(routes):
    d = [abs(routes[e]["born"].delta_z - routes[e]["fe"].delta_z) for e in (1e-3, 2e-3)]
    assert d[1] / d[0] == pytest.approx(4.0, rel=0.1)


def test_the_galerkin_wave_pairs_born_differs_from_fe_by_eps_squared(routes):
    """Born from two Galerkin wave pairs (the default) misses the FE route by its second-order
    part alone: the difference falls as eps^2 (measured ratio 4.05) and is the exact first
    order's (1.15e-3 against 1.18e-3 of Delta Z): the reduced model's stapes impedance is
    stationary, so the error of its first-order change is quadratic in the field's."""
    fe_route = {e: routes[e]["fe"].delta_z for e in (1e-3, 2e-3)}
    d = [abs(routes[e]["born waves"].delta_z - fe_route[e]) for e in (1e-3, 2e-3)]
    assert d[1] / d[0] == pytest.approx(4.0, rel=0.05)
    exact = abs(routes[1e-3]["born"].delta_z - fe_route[1e-3])
    assert d[0] == pytest.approx(exact, rel=0.05)


def test_the_transfer_wave_pairs_born_differs_from_fe_by_its_truncation():
    """Carried across the faces by the left eigenvectors, two pairs lose what falls outside
    them at every face: a first-order part of Delta Z (the difference doubles with eps;
    measured 1.2e-2 of it) that the Galerkin projection of the same pairs does not have."""
    kernel = emission.born_kernel(FE_READING, F, PAPER_MESH, method="transfer")
    fe_route = {e: emission.fe_emission(rough(e), F, PAPER_MESH).delta_z for e in (1e-3, 2e-3)}
    d = [abs(kernel.emission(rough(e)).delta_z - fe_route[e]) for e in (1e-3, 2e-3)]
    assert d[1] / d[0] == pytest.approx(2.0, rel=0.05)
    assert 5e-3 < d[0] / abs(fe_route[1e-3]) < 5e-2


def test_the_wave_route_is_the_fe_route_once_the_load_holds_the_evanescent_waves(routes):
    """Route 2's load is the smooth base region's: between the stapes and the bump both
    models are the smooth one, so the rough field there less the smooth one is the load's
    incoming slow wave with everything the stapes and the taper of the box send back, to
    all orders in eps. The routes agree to round-off at both eps (measured 6.9e-13 and
    8.7e-13 of Delta Z). The first segment's waves alone (a uniform guide) leave out the
    backward evanescent waves on the stapes face: a first-order part of Delta Z (it doubles
    with eps), 3.8e-6 of it here."""
    uniform = emission.stapes_load(FE_READING, F, PAPER_MESH, region=0)
    load = emission.stapes_load(FE_READING, F, PAPER_MESH)
    d = []
    for e in (1e-3, 2e-3):
        a, b = routes[e]["fe"], routes[e]["waves"]
        assert abs(b.delta_z - a.delta_z) < 1e-10 * abs(a.delta_z)
        r_s, r_r = load.reflection(a.z0), load.reflection(a.z0 + a.delta_z)
        assert r_r - r_s == pytest.approx(b.reflection, rel=1e-10)
        d.append(abs(uniform.impedance(r_r) - uniform.impedance(r_s) - a.delta_z))
    assert d[1] / d[0] == pytest.approx(2.0, rel=0.05)
    assert 1e-7 < d[0] / abs(routes[1e-3]["fe"].delta_z) < 1e-4


def test_roughness_at_the_stapes_sends_evanescent_waves_that_r_does_not_hold():
    """Random roughness covers the base region too: its backward evanescent waves reach the
    stapes face directly, and the wave route (the slow wave's R alone) misses them, a
    first-order part of Delta Z (measured 1.7e-4 of it for seed 0)."""
    d = []
    for eps in (1e-3, 2e-3):
        m = rough(eps, roughness.random_roughness(FE_READING, seed=0))
        a, b = emission.fe_emission(m, F, PAPER_MESH), emission.wave_emission(m, F, PAPER_MESH)
        d.append(abs(b.delta_z - a.delta_z) / abs(a.delta_z))
    assert d[1] == pytest.approx(d[0], rel=0.05)          # relative: first order in eps
    assert 1e-6 < d[0] < 1e-3


def test_born_is_linear_in_eps_and_its_density_sums_to_r(routes):
    for incident in ("born", "born waves", "slow wave"):
        b1, b2 = routes[1e-3][incident], routes[2e-3][incident]
        assert b2.reflection == pytest.approx(2 * b1.reflection, rel=1e-12)
        assert b1.density.sum() == pytest.approx(b1.reflection, rel=1e-12)
        # the reflection comes from where the bump is: within 1 mm of it
        near = np.abs(b1.x - 10e-3) < 1e-3
        assert np.abs(b1.density[near]).sum() > 0.9 * np.abs(b1.density).sum()


def test_the_slow_wave_alone_is_the_exact_first_order_in_a_uniform_guide():
    """Where the smooth field is one forward slow wave (a uniform, damped guide; the bump
    far from the stapes and the wave dead before the helicotrema), scattering it alone is
    the exact first order: the two kernels agree (in the tapered box they do not)."""
    uniform = FE_READING.replace(length_scale=1e6, omega_base=2 * np.pi * 1300,
                                 stiffness_mass=None, damping_ratio=0.3)
    m = rough(1e-3, model=uniform)
    a = emission.born_emission(m, 1000.0, PAPER_MESH, incident="slow wave")
    b = emission.born_emission(m, 1000.0, PAPER_MESH, incident="fe")
    assert a.reflection == pytest.approx(b.reflection, rel=1e-6)


def test_the_slow_wave_alone_misses_what_the_wave_pairs_hold(routes):
    """In the tapered box the slow wave alone misses the FE by about a third in |Delta Z|
    and a tenth of a cycle; its reflection by the taper (one pair, carried along x) holds
    the phase, the next (evanescent) pair's near field at the bump the amplitude."""
    fe_route = routes[1e-3]["fe"].delta_z
    alone = routes[1e-3]["slow wave"].delta_z / fe_route
    assert abs(abs(alone) - 1) > 0.2 and abs(np.angle(alone)) / (2 * np.pi) > 0.05
    m = rough(1e-3)
    one = emission.born_emission(m, F, PAPER_MESH, pairs=1, method="transfer").delta_z
    assert abs(np.angle(one / fe_route)) / (2 * np.pi) < 0.02 < abs(abs(one / fe_route) - 1)
    two = routes[1e-3]["born waves"].delta_z / fe_route     # measured: 0.087 %, 1.2e-4 cycles
    assert abs(abs(two) - 1) < 0.002 and abs(np.angle(two)) / (2 * np.pi) < 0.001


def test_the_born_kernel_s_derivative_is_the_segments_finite_difference():
    """``delta D~ = eps g (rho w^2 / c) alpha R^T K R``: the segments' own change, for a
    wave's face pressures, against the irregular segments to O(eps^2)."""
    eps = 1e-6
    seg0 = segments.segment_stiffness(FE_READING, F, SMALL)
    seg1 = segments.segment_stiffness(rough(eps, lambda x: np.ones_like(x)), F, SMALL)
    waves = wfe.analyse(seg0, n_waves=1)
    phi, lam = waves.phi[:, :, 0], waves.lam[:, 0]
    nodes = SMALL.bm_face_nodes
    psi = np.concatenate([phi[:, nodes], lam[:, None] * phi[:, nodes]], axis=1)
    fd = np.einsum("ni,nij,nj->n", psi, seg1.bm - seg0.bm, psi) / eps
    w = seg0.bm_displacement(phi[:, :, None], (lam[:, None] * phi)[:, :, None])[:, :, 0]
    analytic = emission._bending(seg0, w)
    assert np.allclose(analytic, fd, rtol=1e-4, atol=1e-4 * np.abs(fd).max())


def test_the_stapes_load_inverts_and_reads_the_smooth_reflection():
    """The load is complete: from the smooth input impedance alone it reads the smooth FE
    state's own slow-wave a-/a+ on the stapes face (its decomposition in all the first
    segment's waves) to round-off; the first segment's waves alone miss it by 7e-6."""
    load = emission.stapes_load(FE_READING, F, SMALL)
    r = 0.1 + 0.05j
    assert load.reflection(load.impedance(r)) == pytest.approx(r, rel=1e-12)
    res = fe.solve(FE_READING, F, SMALL)
    waves = emission._base_waves(FE_READING, F, SMALL)
    own = emission._ratio(waves, res.pressure[0], segments.stapes_flux(FE_READING, F, SMALL))
    assert load.reflection(stapes_mean(res)) == pytest.approx(own, rel=1e-10)
    uniform = emission.stapes_load(FE_READING, F, SMALL, region=0)
    assert abs(uniform.reflection(stapes_mean(res)) / own - 1) > 1e-6
    # the base region is long enough: a shorter one (two thirds) changes the load by < 1e-9
    m = round(load.region / SMALL.spacing(FE_READING))
    shorter = emission.stapes_load(FE_READING, F, SMALL, region=2 * m // 3)
    assert shorter.c == pytest.approx(load.c, rel=1e-9)
    assert shorter.z_matched == pytest.approx(load.z_matched, rel=1e-9)


def test_the_bump_s_reflection_converges_with_nx():
    """R changes by 0.15 % from 512 to 1024 segments, by 0.029 % to 2048 and by 0.002 % to
    4096 (observed orders 2.4, then 3.8): within 1 % from 512 segments on, and less at each
    doubling. Most of it (0.13 %) is R's phase, the round trip of the smooth slow wave from the
    stapes to the bump, whose wavenumber at 1 mm is converged to 1.4e-5 on 512 segments,
    because the plate slice is calibrated on its compliance under a uniform pressure
    (segments.radial_stiffness). (Calibrated on its x-uniform radial eigenvalue instead,
    that wavenumber was 9e-4 too large on 512 segments and R changed by 1.04 % to 1024.)"""
    nxs = (512, 1024, 2048)
    r = [emission.fe_emission(rough(1e-3), F, Mesh(nx=n)).reflection for n in nxs]
    first, second = abs(r[1] - r[0]) / abs(r[1]), abs(r[2] - r[1]) / abs(r[2])
    assert first < 0.01 and second < first / 4
    k_1mm = [np.interp(1e-3, w.x, w.k[:, 0].real)
             for w in (wfe.analyse(FE_READING, F, Mesh(nx=n), n_waves=1) for n in nxs[:2])]
    assert abs(k_1mm[0] / k_1mm[1] - 1) < 3e-5


def test_the_sweep_route_equals_the_single_frequency_route(tmp_path):
    m = rough(1e-3)
    ds = emission_spectrum.emission_sweep(m, [F], SMALL, store=tmp_path / "s.zarr")
    e = emission.fe_emission(m, F, SMALL)
    assert complex(ds.delta_z.values[0]) == pytest.approx(e.delta_z, rel=1e-9)
    assert complex(ds.reflection.values[0]) == pytest.approx(e.reflection, rel=1e-9)
    b = emission.born_emission(m, F, SMALL)
    assert complex(ds.reflection_born.values[0]) == pytest.approx(b.reflection, rel=1e-12)


def test_phase_delay_of_a_pure_delay():
    f = np.linspace(500.0, 4000.0, 64)
    assert np.allclose(emission_spectrum.phase_delay(f, np.exp(-2j * np.pi * f * 3e-3)), 3e-3)


def test_random_roughness_is_seeded_and_stated():
    a, b = (roughness.random_roughness(FE_READING, seed=7) for _ in range(2))
    x = np.linspace(0, 35e-3, 4001)
    assert np.array_equal(a(x), b(x)) and a.seed == 7
    assert not np.array_equal(a(x), roughness.random_roughness(FE_READING, seed=8)(x))
    # the ensemble's correlation at one correlation length: exp(-1/2)
    ell = a.correlation_length
    c = np.mean([np.mean(g(x) * g(x + ell)) for g in
                 (roughness.RandomRoughness(seed=s) for s in range(64))])
    assert c == pytest.approx(np.exp(-0.5), abs=0.05)


@pytest.mark.parametrize("bad, name", [
    (lambda: roughness.irregular(FE_READING, roughness.bump(FE_READING, 1e-2), eps=np.nan),
     "eps"),
    (lambda: roughness.irregular(FE_READING, [0.0, np.inf, 1.0], eps=1e-3), "g"),
    (lambda: emission.fe_emission(rough(1e-3, np.zeros(100)), F, SMALL), "g"),
    (lambda: fe.solve(rough(1e-3, lambda x: x * np.nan), F, SMALL), "g"),
    (lambda: roughness.bump(FE_READING, -1e-3), "centre"),
    (lambda: roughness.bump(FE_READING, 36e-3), "centre"),
    (lambda: roughness.random_roughness(FE_READING, seed=1.5), "seed"),
    (lambda: roughness.random_roughness(FE_READING, seed="1"), "seed"),
    (lambda: emission.stapes_load(FE_READING, F, SMALL, region=256), "region"),
    (lambda: emission.stapes_load(FE_READING, F, SMALL, region=-1), "region"),
])
def test_bad_input_names_the_argument(bad, name):
    with pytest.raises(ValueError, match=name):
        bad()


def test_the_emission_command_writes_netcdf(tmp_path, capsys):
    import xarray as xr

    from cochlea.cli import main

    out = tmp_path / "echo.nc"
    assert main(["emission", str(out), "--seed", "3", "--from", "3000", "--to", "3300",
                 "--n", "2", "--mesh", "256,1,1,1", "-q"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.delta_z.shape == (2,) and "seed=3" in ds.attrs["g"]
    with pytest.raises(SystemExit):
        main(["emission", str(out), "--seed", "1.5", "--from", "3000", "--to", "3300",
              "--n", "2"])


@pytest.mark.parametrize("bad, error, name", [
    (lambda: __import__("cochlea").plotting.echo_origin([0.0, 1.0], [1, 1], [0.0], [[1, 1]],
                                                        ["a"]), ValueError, "change"),
    (lambda: __import__("cochlea").plotting.emission_routes([2.0, 1.0], [[1, 1]], ["a"]),
     ValueError, "frequencies"),
    (lambda: __import__("cochlea").plotting.emission_ensemble([1.0, 2.0], np.ones((3, 2)),
                                                              [1.0]), ValueError, "reflections"),
    (lambda: __import__("cochlea").plotting.wave_pairs_response([0.0, 1.0], [1, 1], [[1, 1, 1]],
                                                                ["a"]), ValueError, "responses"),
    (lambda: __import__("cochlea").plotting.wave_pairs_response([0.0, 1.0], [1, 1], [],
                                                                []), TypeError, "responses"),
])
def test_the_figures_reject_bad_input(bad, error, name):
    with pytest.raises(error, match=name):
        bad()


@pytest.mark.parametrize("frequency", [1000.0, 4000.0])
def test_the_wave_pairs_reproduce_the_fe_response(frequency):
    """Two wave pairs (no FE), projected (Galerkin): the stapes impedance to 1e-6 and the BM
    velocity to 2e-4 of its peak (measured 1.3e-7 and 5.4e-5); carried across the faces
    (transfer): to 1e-4 and 2 % (the truncation accumulates along x). One pair carried
    holds the taper's reflection r0 of the slow wave."""
    from cochlea.solvers.wave_field import wave_field

    res = fe.solve(FE_READING, frequency, PAPER_MESH)
    z_fe = emission.stapes_pressure(FE_READING, frequency, PAPER_MESH)
    peak = np.abs(res.v_bm).max()
    for method, z_tol, v_tol in (("galerkin", 1e-6, 2e-4), ("transfer", 1e-4, 0.02)):
        two = wave_field(FE_READING, frequency, PAPER_MESH, method=method)
        assert two.method == method
        assert abs(two.impedance / z_fe - 1) < z_tol
        assert np.abs(two.v_bm - res.v_bm).max() < v_tol * peak
    load = emission.stapes_load(FE_READING, frequency, PAPER_MESH)
    one = wave_field(FE_READING, frequency, PAPER_MESH, pairs=1, method="transfer")
    r0 = load.reflection(z_fe)
    assert abs(load.reflection(one.impedance) - r0) < 0.05 * abs(r0)


def test_galerkin_pairs_spanning_the_face_are_the_fe():
    """With as many shapes as the face has nodes the projection is no reduction: the FE's
    response to round-off."""
    from cochlea.solvers.wave_field import wave_field

    res = fe.solve(FE_READING, 1000.0, SMALL)
    field = wave_field(FE_READING, 1000.0, SMALL, pairs=(SMALL.n_face - 1) // 2 + 1)
    assert np.abs(field.v_bm - res.v_bm).max() < 1e-10 * np.abs(res.v_bm).max()
    assert field.impedance == pytest.approx(emission.stapes_pressure(FE_READING, 1000.0, SMALL),
                                            rel=1e-10)


@pytest.mark.parametrize("pairs", [1, 2])
def test_galerkin_pairs_are_exact_in_a_uniform_guide(pairs):
    """In a uniform guide the field is the stapes' launched waves, each face's in the kept
    shapes and the launched near field: the projection is the FE's response to round-off
    (measured 6e-12 and 2e-12 of the peak velocity), however few pairs are kept. Without the
    near field it missed by 5 % and 2 % (the stapes' evanescent waves)."""
    from cochlea.solvers.wave_field import wave_field

    uniform = FE_READING.replace(length_scale=1e6, omega_base=2 * np.pi * 1300,
                                 stiffness_mass=None, damping_ratio=0.3)
    res = fe.solve(uniform, 1000.0, PAPER_MESH)
    field = wave_field(uniform, 1000.0, PAPER_MESH, pairs=pairs)
    assert np.abs(field.v_bm - res.v_bm).max() < 1e-9 * np.abs(res.v_bm).max()
    z = emission.stapes_pressure(uniform, 1000.0, PAPER_MESH)
    assert abs(field.impedance / z - 1) < 1e-10


def test_the_wave_pairs_amplitudes_are_the_fe_state_read_in_the_waves():
    """The FE's state ``[p; D~_LL p_L + D~_LR p_R]`` on each segment's left face, read in the
    two kept waves (Eq. 36), against each model's amplitudes, relative to each amplitude's
    largest: Galerkin to 1e-4 (measured 3e-6 to 4e-5), transfer to 5e-2 (4e-4 to 1.7e-2)."""
    from cochlea.solvers.wave_field import wave_field

    res = fe.solve(FE_READING, F, PAPER_MESH)
    _, lr, ll = wfe.segment_blocks(res.segments)
    p = res.pressure
    q = np.einsum("nij,nj->ni", ll, p[:-1]) + np.einsum("nij,nj->ni", lr, p[1:])
    for method, tol in (("galerkin", 1e-4), ("transfer", 5e-2)):
        field = wave_field(res.segments, method=method)
        a = wfe.analyse(res.segments, n_waves=2).amplitudes(p[:-1], q)
        for mine, fe_read in zip((field.forward, field.backward), a, strict=True):
            err = np.abs(mine - fe_read).max(axis=0) / np.abs(fe_read).max(axis=0)
            assert err.max() < tol, (method, err)


def test_the_wave_pairs_name_bad_input():
    from cochlea.solvers.wave_field import wave_field

    for bad in (0, 2.5, PAPER_MESH.n_face - 1, PAPER_MESH.n_face + 1):
        with pytest.raises((ValueError, TypeError), match="pairs"):
            wave_field(FE_READING, 1000.0, PAPER_MESH if bad == PAPER_MESH.n_face - 1 else SMALL,
                       pairs=bad)
    with pytest.raises(ValueError, match="method"):
        wave_field(FE_READING, 1000.0, SMALL, method="riccati")
    seg = segments.segment_stiffness(FE_READING, 1000.0, SMALL)
    other = wfe.analyse(segments.segment_stiffness(FE_READING, 1000.0, SMALL,
                                                   centres=seg.x[1:2]), method="dense")
    with pytest.raises(ValueError, match="first"):
        wave_field(seg, first=other)                 # the second segment's, not the first's
    with pytest.raises(TypeError, match="first"):
        wave_field(seg, first=seg)
    first = wfe.analyse(segments.segment_stiffness(FE_READING, 1000.0, SMALL,
                                                   centres=seg.x[:1]), method="dense")
    assert wave_field(seg, first=first).impedance == wave_field(seg).impedance


def test_routes_that_agree_in_phase_are_drawn_on_one_phase_curve():
    """Where the frequency grid turns the phase by more than half a cycle a step, unwrapping
    each route on its own could draw two routes that agree on different branches."""
    from cochlea import plotting

    f = np.geomspace(1e3, 4e3, 6)
    a = 1e-3 * np.exp(-2j * np.pi * f * 2e-3)               # steps of 1 to 2 cycles
    fig = plotting.emission_routes(f, [a, a * np.exp(0.01j)], ["a", "b"])
    first, second = (line.get_ydata() for line in fig.axes[1].get_lines()[:2])
    assert np.allclose(second - first, 0.01 / (2 * np.pi))


def test_the_galerkin_band_solve_is_the_block_elimination():
    """The reduced system solved as one band matrix equals the block elimination's solution
    (random, diagonally dominant blocks)."""
    from cochlea.solvers.fe import block_tridiagonal_solve
    from cochlea.solvers.wave_field import _band_solve

    rng = np.random.default_rng(3)
    n, r = 40, 5
    diag = rng.normal(size=(n, r, r)) + 1j * rng.normal(size=(n, r, r)) + 8 * np.eye(r)
    upper = rng.normal(size=(n - 1, r, r)) + 1j * rng.normal(size=(n - 1, r, r))
    rhs = rng.normal(size=(n, r)) + 1j * rng.normal(size=(n, r))
    a, b = _band_solve(diag, upper, rhs), block_tridiagonal_solve(diag, upper, rhs)
    assert np.abs(a - b).max() < 1e-12 * np.abs(b).max()
