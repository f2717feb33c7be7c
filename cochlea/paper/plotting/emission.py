"""The emission chapter's figures: the smooth response from a few wave pairs, where a bump's
echo comes from, the three routes across frequency, and an ensemble of random roughness (its
level and its delay against the BM's).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from ...base.validation import check_array
from .style import MM, PALETTE, _curve, _db, _labels, _positions

__all__ = ["wave_pairs_response", "echo_origin", "emission_routes", "emission_ensemble"]

#: Line styles of the routes, in the order they are given (told apart without colour).
_STYLES = ["-", "--", ":", "-."]
_MARKERS = [None, "o", None, "s"]


def wave_pairs_response(x, reference, responses, labels, *, reference_label="full FE"
                        ) -> Figure:
    """A response from a few wave pairs against the FE's: the BM velocity (dB re the FE's
    maximum, top) and the difference relative to that maximum (bottom), against position.

    ``x`` (m, increasing); ``reference``: the FE's BM velocity at ``x`` (complex);
    ``responses``: one complex array per reduced response
    (:func:`cochlea.solvers.wave_field.wave_field`), ``labels`` one string each.

    Examples
    --------
    >>> x = np.linspace(0, 0.035, 50)
    >>> v = np.exp((-1 + 20j) * x / 0.01)
    >>> len(wave_pairs_response(x, v, [1.01 * v], ["two pairs"]).axes)
    2
    """
    x = _positions("x", x)
    n = len(x)
    reference = _curve("reference", reference, n)
    if not isinstance(responses, list | tuple) or not responses:
        raise TypeError("responses must be a non-empty list of arrays")
    responses = [_curve(f"responses[{i}]", r, n) for i, r in enumerate(responses)]
    labels = _labels("labels", labels, len(responses))
    scale = float(np.nanmax(np.abs(reference)))
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    xm = np.asarray(x) / MM
    top.plot(xm, _db(np.asarray(reference) / scale), color=PALETTE[0], label=reference_label)
    for i, (r, label) in enumerate(zip(responses, labels, strict=True)):
        style = dict(color=PALETTE[(i + 4) % len(PALETTE)], ls=_STYLES[(i + 1) % 4])
        top.plot(xm, _db(np.asarray(r) / scale), label=label, **style)
        bottom.semilogy(xm, np.abs(np.asarray(r) - reference) / scale, label=label, **style)
    top.set_ylabel("BM velocity (dB re max)")
    top.set_ylim(-60, 5)
    bottom.set_ylabel("|difference| / max")
    bottom.set_ylim(1e-7, 1)
    bottom.set_xlabel("position from the stapes (mm)")
    for ax, where in ((top, "lower left"), (bottom, "upper right")):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8, loc=where)
    return fig


def echo_origin(x, velocity, change, densities, labels, *, peak=None) -> Figure:
    """Where along x the echo comes from: the wave and the roughness (top), each
    segment's reflection ``|r_n|`` (bottom), against position (mm).

    ``x`` (m, increasing); ``velocity``: the smooth model's BM velocity at ``x`` (complex,
    drawn in dB re its maximum); ``change``: the relative stiffness change ``eps g(x)``;
    ``densities``: one complex ``r_n`` array per route, ``labels`` one string each;
    ``peak``: the BM's peak place (m), marked on both panels.

    Examples
    --------
    >>> x = np.linspace(0, 0.035, 50)
    >>> len(echo_origin(x, np.exp(-x / 0.01), 0 * x, [x + 0j], ["Born"]).axes)
    3
    """
    x = _positions("x", x)
    n = len(x)
    velocity = _curve("velocity", velocity, n)
    change = check_array("change", change, (n,))
    if not isinstance(densities, list | tuple) or not densities:
        raise TypeError("densities must be a non-empty list of arrays")
    densities = [_curve(f"densities[{i}]", d, n) for i, d in enumerate(densities)]
    labels = _labels("labels", labels, len(densities))
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    xm = np.asarray(x) / MM
    level = _db(velocity)
    top.plot(xm, level - np.nanmax(level), color=PALETTE[0], label="smooth BM velocity")
    top.set_ylabel("BM velocity (dB re max)")
    top.set_ylim(-60, 5)
    right = top.twinx()
    right.plot(xm, np.asarray(change) * 1e3, color=PALETTE[1], ls="--",
               label="stiffness change")
    right.set_ylabel(r"$\varepsilon g(x)$ ($10^{-3}$)", color=PALETTE[1])
    right.tick_params(axis="y", colors=PALETTE[1])
    for i, (d, label) in enumerate(zip(densities, labels, strict=True)):
        bottom.semilogy(xm, np.abs(d), color=PALETTE[(i + 4) % len(PALETTE)],
                        ls=_STYLES[i % 4], label=label)
    bottom.set_ylabel(r"$|r_n|$ per segment")
    bottom.set_xlabel("position from the stapes (mm)")
    top_r = max(float(np.nanmax(np.abs(d))) for d in densities)
    bottom.set_ylim(top_r * 1e-4, top_r * 3)
    if peak is not None:
        for ax in (top, bottom):
            ax.axvline(float(peak) / MM, color=PALETTE[5], lw=0.8, ls=":")
    h1, l1 = top.get_legend_handles_labels()
    h2, l2 = right.get_legend_handles_labels()
    top.legend(h1 + h2, l1 + l2, fontsize=8, loc="lower left")
    bottom.legend(fontsize=8)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    return fig


def _log_frequency_axis(ax, f_khz) -> None:
    ticks = [t for t in (0.5, 1, 2, 3, 4, 5, 6, 8) if f_khz.min() <= t <= f_khz.max()]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.xaxis.set_minor_formatter(NullFormatter())


def emission_routes(frequencies, relative, labels) -> Figure:
    """Level (dB) and phase (cycles) of ``Delta Z / Z0`` against frequency, one curve per
    route.

    ``frequencies`` (Hz, > 0, increasing); ``relative``: one complex array per route, each
    ``len(frequencies)`` long; ``labels``: one string each. The first route's phase is
    unwrapped from the lowest frequency, and every other route's is drawn as the first's plus
    their difference (wrapped to half a cycle), so that two routes that agree in phase are
    drawn on one curve even where a step of the frequency grid turns the phase by more than
    half a cycle (which unwrapping each on its own could put on different branches).

    Examples
    --------
    >>> f = np.geomspace(1e3, 4e3, 20)
    >>> len(emission_routes(f, [1e-3 * np.exp(-2j * np.pi * f * 1e-3)], ["FE"]).axes)
    2
    """
    frequencies = _positions("frequencies", frequencies)
    if np.any(frequencies <= 0) or np.any(np.diff(frequencies) <= 0):
        raise ValueError("frequencies must be > 0 Hz and increasing (a log axis)")
    if not isinstance(relative, list | tuple) or not relative:
        raise TypeError("relative must be a non-empty list of arrays")
    relative = [_curve(f"relative[{i}]", r, len(frequencies)) for i, r in enumerate(relative)]
    labels = _labels("labels", labels, len(relative))
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    f = np.asarray(frequencies) / 1e3
    first = np.unwrap(np.angle(relative[0]))
    for i, (r, label) in enumerate(zip(relative, labels, strict=True)):
        style = dict(color=PALETTE[(i + 4) % len(PALETTE)], ls=_STYLES[i % 4],
                     marker=_MARKERS[i % 4], ms=4, markevery=3, label=label)
        top.semilogx(f, _db(r), **style)
        bottom.semilogx(f, (first + np.angle(r * np.conj(relative[0]))) / (2 * np.pi), **style)
    top.set_ylabel(r"$|\Delta Z / Z_0|$ (dB)")
    bottom.set_ylabel("phase (cycles)")
    bottom.set_xlabel("frequency (kHz)")
    _log_frequency_axis(bottom, f)
    for ax in (top, bottom):
        ax.grid(alpha=0.3, which="both")
    top.legend(fontsize=8)
    return fig


def emission_ensemble(frequencies, reflections, ratios, *, theory=2.0) -> Figure:
    """An ensemble of random roughness: ``|R|^2`` against frequency (each member faint, the
    ensemble's mean bold) and the distribution of the delay ratio ``tau_R / tau_BM``.

    ``frequencies`` (Hz, increasing); ``reflections``: ``(n_frequencies, n_members)``
    complex; ``ratios``: the delay ratios (any shape, finite values drawn); ``theory``: the
    coherent-reflection prediction, marked.

    Examples
    --------
    >>> f = np.geomspace(500, 4e3, 10)
    >>> r = np.ones((10, 3)) * 1e-4
    >>> len(emission_ensemble(f, r, np.ones(30)).axes)
    2
    """
    frequencies = _positions("frequencies", frequencies)
    reflections = check_array("reflections", reflections, ndim=2, dtype=complex)
    if reflections.shape[0] != len(frequencies):
        raise ValueError(f"reflections must have one row per frequency ({len(frequencies)}), "
                         f"got shape {reflections.shape}")
    ratios = np.asarray(check_array("ratios", ratios, finite=False), dtype=float).ravel()
    ratios = ratios[np.isfinite(ratios)]
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
    f = np.asarray(frequencies) / 1e3
    power = np.abs(reflections) ** 2
    for j in range(power.shape[1]):
        left.semilogx(f, 10 * np.log10(power[:, j]), color=PALETTE[2], lw=0.5, alpha=0.4)
    left.semilogx(f, 10 * np.log10(power.mean(axis=1)), color=PALETTE[0], lw=2,
                  label=f"mean of {power.shape[1]} seeds")
    left.set_xlabel("frequency (kHz)")
    left.set_ylabel(r"$|R|^2$ (dB)")
    _log_frequency_axis(left, f)
    left.grid(alpha=0.3, which="both")
    left.legend(fontsize=8)
    clipped = np.clip(ratios, -1.0, 4.0)
    right.hist(clipped, bins=np.linspace(-1, 4, 41), color=PALETTE[5], alpha=0.8)
    right.axvline(float(np.median(ratios)), color=PALETTE[0], lw=1.5,
                  label=f"median {np.median(ratios):.2f}")
    right.axvline(theory, color=PALETTE[4], ls="--", lw=1.5, label=f"theory {theory:g}")
    right.set_xlabel(r"delay ratio $\tau_R / \tau_{BM}$")
    right.set_ylabel("count (seed, frequency)")
    right.legend(fontsize=8)
    return fig
