"""Both chambers explicitly (cochlea.extensions.chambers): the exact checks against the
mirrored model and the closed forms, the long-wave two-duct model, the physiological drive
and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from models import PAPER, PAPER_MESH, SMALL
from scipy.optimize import linear_sum_assignment

from cochlea import Mesh, chambers, fe, segments, wfe
from cochlea.solvers.added_mass import added_mass

EPS = np.finfo(float).eps
#: A cross-section with structure (2 plate elements, 15 face nodes) whose full two-chamber
#: WFE (30 x 30 per segment) is cheap; Delta < B / ny_bm, so the plate does not warn.
MID = Mesh(nx=320, ny_bm=2, ny_rest=2, nz=2)
#: The paper's nx with a cheap cross-section, for the long-wave comparisons.
LONG = Mesh(nx=512, ny_bm=4, ny_rest=1, nz=1)
EQUAL = chambers.TwoChamberModel(PAPER)
ANTI = chambers.TwoChamberModel(PAPER, round_window_impedance=math.inf)


def _rel(a, b):
    return float(np.abs(np.asarray(a) - b).max() / np.abs(b).max())


# ---- 2(a): equal chambers, antisymmetric drive = the mirrored model ------------------------
@pytest.mark.parametrize("split", [None, False])
def test_antisymmetric_drive_is_the_mirrored_model(paper_result, split):
    """Stapes into the SV, an equal and opposite velocity into the ST (a rigid window), the
    join at x = L: the field is antisymmetric and sees D_SV + 2G, the mirrored matrix."""
    res = chambers.solve(ANTI, 1000.0, PAPER_MESH, window_velocity=-1.0, split=split)
    assert chambers.mirrored(ANTI) == paper_result.segments.model
    scale = np.abs(paper_result.pressure).max()
    # round-off of two eliminations of a system whose blocks span ~1e8 (observed < 1e-11)
    assert _rel(res.v_bm, paper_result.v_bm) < 1e-10
    assert np.abs(res.p_sv - paper_result.pressure).max() < 1e-10 * scale
    assert np.abs(res.p_st + paper_result.pressure).max() < 1e-10 * scale


@pytest.mark.parametrize("z", [0.0, 1.5e6 + 0.5e6j, 1e5 - 3e6j])
def test_split_and_full_elimination_agree_for_the_physiological_drive(z):
    """The symmetric field's pressure is set by the fluid's compressibility, (k0 Delta)^2
    of the segments' 1/Delta terms: its round-off is eps / (k0 Delta)^2 (times 10)."""
    tc = chambers.TwoChamberModel(PAPER, round_window_impedance=z)
    a = chambers.solve(tc, 1000.0, MID)
    b = chambers.solve(tc, 1000.0, MID, split=False)
    k0_delta = 2 * math.pi * 1000.0 / PAPER.sound_speed * MID.spacing(PAPER)
    assert _rel(a.pressure, b.pressure) < 10 * EPS / k0_delta ** 2
    for res in (a, b):
        p_in, p_out = chambers.power_balance(res)
        assert p_out == pytest.approx(p_in, rel=1e-11)     # round-off


# ---- 2(b): equal chambers' waves = mirrored + rigid duct -----------------------------------
@pytest.fixture(scope="module")
def mid_waves():
    seg = chambers.two_chamber_segments(EQUAL, 1000.0, MID)
    return chambers.analyse(seg, split=False), chambers.analyse(seg)


def test_waves_are_the_mirrored_and_the_rigid_duct_waves(mid_waves):
    """The full 2 n_face problem (not split) at every segment: its forward waves are, as a
    set, the mirrored model's and the rigid duct's closed-form ones (matched by assignment:
    some pairs are degenerate, a duct mode with no pressure on the BM being both)."""
    full, _ = mid_waves
    mirror = wfe.analyse(segments.segment_stiffness(chambers.mirrored(EQUAL), 1000.0, MID),
                         method="dense")                 # zgeev on every segment, as split's
    rigid = chambers.rigid_duct_wavenumbers(EQUAL, 1000.0, MID)
    worst = 0.0
    for n in range(0, MID.nx, 15):
        ref = np.concatenate([mirror.k[n], rigid])
        cost = np.abs(full.k[n][:, None] - ref[None, :]) / np.abs(ref)[None, :]
        rows, cols = linear_sum_assignment(cost)
        worst = max(worst, cost[rows, cols].max())
    # eigenvalue round-off: eps ||c^-1 s|| relative to the smallest |nu| (the fast wave's
    # (k0 Delta)^2), times a safety of 10
    nu = full.lam + 1 / full.lam - 2
    bound = 10 * EPS * np.abs(nu).max() / np.abs(nu).min()
    assert worst < bound, (worst, bound)


def test_slow_wave_is_antisymmetric_and_the_mirrored_slow_wave(mid_waves):
    full, split = mid_waves
    mirror = wfe.analyse(segments.segment_stiffness(chambers.mirrored(EQUAL), 1000.0, MID),
                         method="dense")                 # zgeev on every segment, as split's
    assert _rel(full.k[:, 0], mirror.k[:, 0]) < 1e-10          # round-off
    assert np.abs(split.k[:, 0] - mirror.k[:, 0]).max() == 0    # the same matrices
    assert np.abs(full.antisymmetry()[:, 0] - 1).max() < 1e-10
    assert np.abs(full.antisymmetry()[:, 1]).max() < 1e-10      # the fast wave: symmetric
    assert _rel(full.k[:, :2], split.k[:, :2]) < 1e-8            # round-off (the fast's k0)


@pytest.mark.parametrize("frequency", [300.0, 1000.0, 10e3])
def test_fast_wave_is_the_plane_wave_of_linear_elements(frequency):
    """cos k Delta = (1 - k0^2 Delta^2 / 3) / (1 + k0^2 Delta^2 / 6), k0 = w / c."""
    waves = chambers.analyse(EQUAL, frequency, MID)
    k0 = 2 * math.pi * frequency / PAPER.sound_speed
    delta = MID.spacing(PAPER)
    # the same closed form as 1 - cos k Delta = (k0^2 Delta^2 / 2) / (1 + k0^2 Delta^2 / 6),
    # through sin(k Delta / 2) (acos near 1 would lose half the digits)
    a = (k0 * delta) ** 2
    k_closed = 2 * math.asin(math.sqrt(a / 4 / (1 + a / 6))) / delta
    assert chambers.plane_wavenumber(EQUAL, frequency, MID) == pytest.approx(k_closed,
                                                                            rel=1e-13)
    nu = waves.lam + 1 / waves.lam - 2
    bound = 10 * EPS * np.abs(nu).max() / (k0 * delta) ** 2 / 2   # relative round-off in k
    assert _rel(waves.k[:, 1], k_closed) < bound
    # dispersion of the grid: k / k0 - 1 = -(k0 Delta)^2 / 24 to O((k0 Delta)^4)
    assert k_closed / k0 - 1 == pytest.approx(-a / 24, rel=a)
    assert np.abs(waves.bm_velocity()[:, 1]).max() == 0.0         # no BM velocity at all


# ---- 2(c): unequal chambers -----------------------------------------------------------------
@pytest.mark.parametrize("height_st", [0.5e-3, 2e-3])
def test_fast_wave_does_not_move_the_bm_whatever_the_heights(height_st):
    """Equal, uniform pressures on both sides load the BM with nothing: the fast wave is the
    plane wave of either duct, p_ST = p_SV, v_BM = 0, for any heights (round-off)."""
    tc = chambers.TwoChamberModel(PAPER, height_st=height_st)
    waves = chambers.analyse(tc, 1000.0, MID)
    k_plane = chambers.plane_wavenumber(tc, 1000.0, MID)
    nu = waves.lam + 1 / waves.lam - 2
    assert _rel(waves.k[:, 1], k_plane) < 10 * EPS * np.abs(nu).max() / np.abs(nu).min()
    assert np.abs(waves.side_ratio()[:, 1] - 1).max() < 1e-8
    v = waves.bm_velocity()
    assert np.abs(v[:, 1]).max() < 1e-12 * np.abs(v[:, 0]).max()


@pytest.mark.parametrize("frequency", [300.0, 1000.0])
def test_slow_wave_against_the_long_wave_two_duct_model(frequency):
    """Unequal chambers (H_ST = H_SV / 2): the WFE slow wave against the quadratic's slow
    root where the wave is long (|k| H_SV < 0.15). The quadratic moves the BM in its first
    radial mode alone; the FE's plate has all its radial modes, which under a uniform
    pressure displace more volume by segments.radial_volume_excess (1.35e-3 on 4 elements
    across the BM), and k^2 goes with that compliance where stiffness rules: the WFE's k is
    above the root by half of it (measured 6.8e-4 on 512 segments and 6.6e-4 on 1024), and
    the rest is below 3e-5 (measured 8e-6 and 2.3e-5; 1.2e-4 up to |k| H_SV = 0.3, the long
    waves' own approximation)."""
    tc = chambers.TwoChamberModel(PAPER, height_st=0.5e-3)
    for mesh in (LONG, Mesh(nx=1024, ny_bm=4, ny_rest=1, nz=1)):
        excess = segments.radial_volume_excess(segments.plate_modes(PAPER, mesh)[0])
        waves = chambers.analyse(tc, frequency, mesh)
        _, k_slow = chambers.long_wave_wavenumbers(tc, frequency, waves.x, mesh=mesh)
        long = np.abs(k_slow) * tc.height_sv < 0.15
        assert long.sum() > 40
        above = waves.k[long, 0] / k_slow[long] - 1
        assert np.abs(above).max() == pytest.approx(excess / 2, rel=0.05)
        rest = waves.k[long, 0] / (k_slow[long] * np.sqrt(1 + excess)) - 1
        assert np.abs(rest).max() < 3e-5


def test_slow_wave_pressures_on_the_two_sides():
    """Long-wave slow root: h_SV p_SV = -h_ST p_ST, so p_ST / p_SV = -H_SV / H_ST, to
    O((k H)^2) (at the base at 300 Hz, (kH)^2 ~ 1e-3)."""
    tc = chambers.TwoChamberModel(PAPER, height_st=0.5e-3)
    waves = chambers.analyse(tc, 300.0, LONG)
    _, k_slow = chambers.long_wave_wavenumbers(tc, 300.0, waves.x[:1], mesh=LONG)
    ratio = waves.side_ratio()[0, 0]
    assert abs(ratio / (-2.0) - 1) < 2 * (abs(k_slow[0]) * tc.height_sv) ** 2


def test_long_wave_quadratic_roots():
    """The fast root is k0 exactly; for equal chambers the slow root is Eq. (7) plus k0^2."""
    tc = chambers.TwoChamberModel(PAPER)
    x = np.linspace(0, 30e-3, 7)
    k_fast, k_slow = chambers.long_wave_wavenumbers(tc, 1000.0, x, mesh=LONG)
    omega = 2 * math.pi * 1000.0
    np.testing.assert_allclose(k_fast, omega / PAPER.sound_speed, rtol=1e-15)
    m_a = added_mass(chambers.mirrored(tc), LONG)       # both chambers' near field
    z = (1j * omega * (PAPER.bm_mass + m_a)
         + PAPER.stiffness(x) * (1 + 2j * PAPER.damping_ratio) / (1j * omega))
    k2 = (omega / PAPER.sound_speed) ** 2 - 2j * omega * PAPER.rho / (PAPER.effective_height * z)
    np.testing.assert_allclose(k_slow ** 2, k2, rtol=1e-12)
    assert np.all(k_slow.imag < 0)


# ---- ends, joins and the power balance ------------------------------------------------------
@pytest.mark.parametrize("tc", [
    chambers.TwoChamberModel(PAPER),
    chambers.TwoChamberModel(PAPER, round_window_impedance=1.5e6 + 3e6j),
    chambers.TwoChamberModel(PAPER, height_st=0.6e-3, round_window_impedance=4e6),
    chambers.TwoChamberModel(PAPER, helicotrema_length=2e-3),
], ids=["release", "membrane", "unequal", "opening"])
def test_power_balance_closes(tc):
    p_in, p_out = chambers.power_balance(chambers.solve(tc, 1000.0, MID))
    assert p_in > 0
    assert p_out == pytest.approx(p_in, rel=1e-9)      # round-off (lossless fluid)


def test_round_window_release_and_helicotrema_opening():
    tc = chambers.TwoChamberModel(PAPER, helicotrema_length=2e-3)
    res = chambers.solve(tc, 1000.0, MID)
    assert np.abs(res.p_st[0]).max() == 0                # pressure release
    n_open = round(2e-3 / MID.spacing(PAPER))
    part = np.arange(MID.ny + 1) * (MID.nz + 1)          # the partition's nodes
    np.testing.assert_array_equal(res.p_sv[-n_open:, part], res.p_st[-n_open:, part])
    np.testing.assert_array_equal(res.p_sv[-1], res.p_st[-1])      # the join at x = L
    assert np.abs(res.v_bm[-(n_open - 1):]).max() == 0               # no partition there


def test_physiological_drive_is_the_mirrored_model_less_the_compression():
    """Stapes + pressure-release round window: v_BM is the mirrored model's times the long-wave
    compression factor, at every x beyond the base's evanescent near field (x > 1 mm, some
    ten decay lengths W / pi of the first cross mode), to O((k0 L)^2) of the factor's
    departure from 1. Nearer the base the stapes and window excite antisymmetric evanescent
    waves the mirrored drive does not (the BM feels the ends there)."""
    ref = fe.solve(chambers.mirrored(EQUAL), 1000.0, MID)
    res = chambers.solve(EQUAL, 1000.0, MID)
    factor = chambers.compression_factor(EQUAL, ref)
    k0l = 2 * math.pi * 1000.0 / PAPER.sound_speed * PAPER.length
    ratio = res.v_bm / ref.v_bm
    far = res.x > 1e-3
    assert np.abs(ratio[far] - factor).max() < k0l ** 2 * abs(factor - 1)
    assert np.abs(ratio[~far] - factor).max() > 10 * k0l ** 2 * abs(factor - 1)
    sv, st = res.mean_pressure()
    assert abs(st[0]) == 0 and abs(sv[0] - 2 * factor * ref.pressure[0].mean()) < \
        0.05 * abs(sv[0])     # Delta p(0) = 2 Z_m V_d; the face mean vs the node mean


def test_decomposition_is_complete_and_the_fast_wave_carries_no_bm_velocity():
    res = chambers.solve(EQUAL, 1000.0, MID)
    dec = chambers.decompose(res)
    assert dec.residual() < 1e-10                        # complete (round-off)
    assert np.abs(dec.forward[:, 1]).max() == 0 and np.abs(dec.backward[:, 1]).max() == 0
    # the fast wave stands: equal forward and backward amplitudes (a closed duct at k0 L << 1)
    a_f, a_b = np.abs(dec.a_forward[:, 1]), np.abs(dec.a_backward[:, 1])
    assert np.abs(a_f / a_b - 1).max() < 1e-3


# ---- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(height_sv=0.0), r"height_sv must be > 0"),
    (dict(height_st=-1e-3), r"height_st must be > 0"),
    (dict(height_sv=math.nan), r"height_sv must be a finite"),
    (dict(helicotrema_length=35e-3), r"helicotrema_length must be < 0.035"),
    (dict(helicotrema_length=40e-3), r"helicotrema_length must be < 0.035"),
    (dict(helicotrema_length=-1e-3), r"helicotrema_length must be >= 0"),
    (dict(round_window_impedance=-1.0 + 2j), r"round_window_impedance must have a real part"),
    (dict(round_window_impedance=complex(math.nan, 0)), r"round_window_impedance must not"),
])
def test_bad_model_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        chambers.TwoChamberModel(PAPER, **kwargs)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(box=None), TypeError, r"box must be a BoxModel"),
    (dict(round_window_impedance="0"), TypeError, r"round_window_impedance must be a complex"),
    (dict(round_window_impedance=True), TypeError, r"round_window_impedance must be a complex"),
    (dict(height_st="1e-3"), TypeError, r"height_st must be a finite real"),
])
def test_bad_model_types(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        chambers.TwoChamberModel(**({"box": PAPER} | kwargs))


def test_bad_solver_input():
    with pytest.raises(ValueError, match=r"window_velocity must be 0 with a pressure-release"):
        chambers.solve(EQUAL, 1000.0, SMALL, window_velocity=1.0)
    with pytest.raises(ValueError, match=r"split=True needs equal chambers"):
        chambers.solve(chambers.TwoChamberModel(PAPER, height_st=0.5e-3), 1000.0, SMALL,
                       split=True)
    with pytest.raises(ValueError, match=r"helicotrema_length must leave at least one"):
        chambers.solve(chambers.TwoChamberModel(PAPER, helicotrema_length=34.9e-3), 1000.0,
                       Mesh(nx=8, ny_bm=1, ny_rest=1, nz=1))
    with pytest.raises(TypeError, match=r"model must be a TwoChamberModel"):
        chambers.solve(PAPER, 1000.0)
    with pytest.raises(TypeError, match=r"takes no frequency"):
        chambers.analyse(chambers.two_chamber_segments(EQUAL, 1000.0, SMALL), 1000.0)
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0"):
        chambers.two_chamber_segments(EQUAL, -1.0, SMALL)
    with pytest.raises(ValueError, match=r"split=True needs equal chambers"):
        chambers.analyse(chambers.TwoChamberModel(PAPER, height_st=0.5e-3), 1000.0, SMALL,
                         split=True)


def test_bad_analysis_input():
    waves = chambers.analyse(EQUAL, 1000.0, SMALL)
    with pytest.raises(ValueError, match=r"the wave sets must hold 12 waves in all, got 6"):
        chambers.wave_set_mismatch(waves, np.ones(6))
    with pytest.raises(ValueError, match=r"wavenumbers\[0\] must have shape \(256, m_i\)"):
        chambers.wave_set_mismatch(waves, np.ones((3, 12)))
    with pytest.raises(ValueError, match=r"which must be 'sv' or 'st', got 'both'"):
        chambers.rigid_duct_wavenumbers(EQUAL, 1000.0, SMALL, which="both")
    with pytest.raises(ValueError, match=r"which must be 'forward' or 'backward'"):
        waves.bm_velocity("sideways")
    with pytest.raises(ValueError, match=r"stiffness_ratios must be > 0"):
        chambers.round_window_sweep(EQUAL, 1000.0, [1.0, 0.0], SMALL)
    ref = fe.solve(chambers.mirrored(EQUAL), 1000.0, SMALL)
    with pytest.raises(ValueError, match=r"compression_factor needs equal chambers"):
        chambers.compression_factor(EQUAL.replace(height_st=0.5e-3), ref)
    with pytest.raises(ValueError, match=r"reference must be the response of mirrored"):
        chambers.compression_factor(EQUAL, fe.solve(PAPER.replace(height=2e-3), 1000.0, SMALL))
    with pytest.raises(ValueError, match=r"reference must be fe.solve\(mirrored\(model\)"):
        chambers.round_window_sweep(EQUAL, 2000.0, [1.0], SMALL, reference=ref)
    with pytest.raises(ValueError, match=r"the fields split only for equal chambers"):
        chambers.two_chamber_segments(EQUAL.replace(height_st=0.5e-3), 1000.0,
                                      SMALL).blocks_of_family(1)
    with pytest.raises(TypeError, match=r"split must be None, True or False"):
        chambers.analyse(EQUAL, 1000.0, SMALL, split="yes")
