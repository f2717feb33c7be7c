"""One function per figure of the paper (and Table 1), shared by the book and the CLI.

Each function draws into a new :class:`matplotlib.figure.Figure` and returns it; the data
come in as arguments (computed by the other modules), so nothing here computes physics.
Positions are drawn in mm, wavenumbers in 1/mm, velocities in dB re 1 (per unit stapes
velocity) and phases in cycles. Colours: the Okabe-Ito palette (colour-blind safe).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle
from matplotlib.ticker import NullFormatter

from ...base.validation import check_array, check_instance, check_real
from ...model.parameters import BoxModel

__all__ = ["PALETTE", "table1_rows", "table1_markdown", "fig1_box_model", "fig2_wavenumbers",
           "fig3_response", "fig4_segment", "fig5_waves", "fig6_pressures",
           "fig7_decomposition", "backward_waves", "readings_response", "cost_growth",
           "section_growth", "convergence", "slow_wave_sections",
           "place_map", "tuning_curves", "best_frequency_map", "tuning_along",
           "click_waveforms", "click_image", "chamber_wavenumbers", "chamber_response",
           "chamber_pressures", "round_window_effect", "active_wavenumbers",
           "active_responses", "growth_rates", "strip_dispersion", "coupled_waves",
           "joined_response", "propagation_counts", "sweep_scaling"]

#: Okabe-Ito colours: black, orange, sky blue, bluish green, vermillion, blue, reddish
#: purple, yellow.
PALETTE = ["#000000", "#E69F00", "#56B4E9", "#009E73", "#D55E00", "#0072B2", "#CC79A7",
           "#F0E442"]
MM = 1e-3


def _positions(name: str, x) -> np.ndarray:
    x = check_array(name, x, ndim=1)
    if len(x) == 0:
        raise ValueError(f"{name} must hold at least one value, got an empty array")
    return x


def _curve(name: str, v, n: int) -> np.ndarray:
    """A drawn curve: ``n`` numbers (NaN allowed: a gap in the line)."""
    return check_array(name, v, (n,), dtype=complex, finite=False)


def _labels(name: str, labels, n: int | None = None) -> list[str]:
    if isinstance(labels, str) or not isinstance(labels, list | tuple) \
            or not all(isinstance(s, str) for s in labels):
        raise TypeError(f"{name} must be a list or tuple of strings, got {labels!r}")
    if n is not None and len(labels) != n:
        raise ValueError(f"{name} must hold {n} labels, got {len(labels)}: {labels!r}")
    return list(labels)


def _pairs(name: str, items, n: int | None) -> list:
    """``[(values, label), ...]``: curves (``n`` values) or marks (``n=None``: a position)."""
    if items is None:
        return []
    if not isinstance(items, list | tuple):
        raise TypeError(f"{name} must be a list of (values, label) pairs, got {items!r}")
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, list | tuple) or len(item) != 2 or not isinstance(item[1], str):
            raise TypeError(f"{name}[{i}] must be a pair (values, label), got {item!r}"[:300])
        v = (_curve(f"{name}[{i}] values", item[0], n) if n is not None
             else check_real(f"{name}[{i}] position", item[0]))
        out.append((v, item[1]))
    return out


def _floor(floor_db) -> float:
    return check_real("floor_db", floor_db)


def _db(v) -> np.ndarray:
    with np.errstate(divide="ignore"):  # an exact zero (e.g. p = 0 at the apex) -> -inf
        return 20 * np.log10(np.abs(v))


# ---- Table 1 ----------------------------------------------------------------------------
def table1_rows(model: BoxModel | None = None, mass_1d: float = 0.3) -> list[tuple[str, str, str]]:
    """Table 1 as ``(parameter, symbol, value)`` rows, from a :class:`BoxModel` (display units).

    ``model``: a :class:`BoxModel` or ``None`` (Table 1); ``mass_1d``: the 1D BM mass shown,
    kg/m², > 0.

    Examples
    --------
    >>> table1_rows()[0]
    ('Total length', '$L$', '35 mm')
    """
    m = BoxModel() if model is None else check_instance("model", model, BoxModel)
    check_real("mass_1d", mass_1d, 0.0, open_low=True)
    return [
        ("Total length", "$L$", f"{m.length / MM:g} mm"),
        ("Width of fluid chamber", "$W$", f"{m.width / MM:g} mm"),
        ("Height of fluid chamber", "$H$", f"{m.height / MM:g} mm"),
        ("Width of the BM", "$B$", f"{m.bm_width / MM:g} mm"),
        ("Natural frequency length scale", "$l$", f"{m.length_scale / MM:g} mm"),
        ("Effective height of fluid chamber", "$h$", f"{m.effective_height / MM:.1f} mm"),
        ("Natural frequency at base", r"$\omega_\mathrm{B}$",
         rf"$2\pi \times {m.omega_base / (2 * np.pi) / 1e3:g}$ kHz"),
        ("1D BM mass", r"$m_{0(\mathrm{1D})}$", f"{mass_1d:g} kg m⁻²"),
        ("3D BM mass", r"$m_{0(\mathrm{3D})}$", f"{m.bm_mass:g} kg m⁻²"),
        ("BM damping ratio", r"$\zeta_0$", f"{m.damping_ratio:g}"),
        (r"Parameter in 3D $Z_\mathrm{FC}$", "$a$", rf"${m.a / 1e-7:g} \times 10^{{-7}}$ m²"),
        ("", "$b$", rf"${m.b / 1e-8:g} \times 10^{{-8}}$ m²"),
    ]


def table1_markdown(model: BoxModel | None = None, mass_1d: float = 0.3) -> str:
    """Table 1 as a Markdown table (arguments as :func:`table1_rows`).

    Examples
    --------
    >>> print(table1_markdown().splitlines()[2])
    | Total length | $L$ | 35 mm |
    """
    lines = ["| Parameter | Symbol | Assumed value |", "| --- | --- | --- |"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in table1_rows(model, mass_1d)]
    return "\n".join(lines)


def _drawing(size, xlim, ylim):
    """A figure with one frameless, equal-aspect axes for a schematic drawing."""
    fig = Figure(figsize=size)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


# ---- Fig. 1 -----------------------------------------------------------------------------
def fig1_box_model() -> Figure:
    """Fig. 1: the box model, two chambers, the partition with the BM, stapes, helicotrema.

    Examples
    --------
    >>> len(fig1_box_model().axes)
    1
    """
    fig, ax = _drawing((8, 3.6), (-1.5, 12.5), (-3.2, 3.6))
    ox, oy = 0.9, 0.6   # oblique offset for the depth (y) direction
    length, h = 10.0, 1.6

    def box(y0, color):
        front = Rectangle((0, y0), length, h, fc=color, ec="k", lw=1)
        top = Polygon([(0, y0 + h), (length, y0 + h), (length + ox, y0 + h + oy),
                       (ox, y0 + h + oy)], fc=color, ec="k", lw=1, alpha=0.6)
        side = Polygon([(length, y0), (length + ox, y0 + oy), (length + ox, y0 + h + oy),
                        (length, y0 + h)], fc=color, ec="k", lw=1, alpha=0.8)
        for p in (front, top, side):
            ax.add_patch(p)

    box(0.15, "#cfe8f6")      # upper chamber (scala vestibuli)
    box(-1.75, "#cfe8f6")     # lower chamber (scala tympani)
    # the partition with the BM along one side (the far side, y from 0 to B)
    part = Polygon([(0, 0), (length, 0), (length + ox, oy), (ox, oy)], fc="#dddddd", ec="k",
                   lw=1)
    ax.add_patch(part)
    bm = Polygon([(0.0, 0.0), (length - 0.9, 0.0), (length - 0.9 + 0.3 * ox, 0.3 * oy),
                  (0.3 * ox, 0.3 * oy)], fc=PALETTE[1], ec="k", lw=1)
    ax.add_patch(bm)
    ax.text(4.2, 0.06, "BM", ha="center", va="bottom", fontsize=10)
    ax.text(5.5, 0.45, "rigid partition", ha="center", va="bottom", fontsize=8)
    ax.text(5.0, 1.0, "fluid chamber (upper)", ha="center", fontsize=10)
    ax.text(5.0, -0.95, "fluid chamber (lower, mirror image: pressure $-p$)", ha="center",
            fontsize=10)
    # helicotrema: gap at the apex joining the chambers
    ax.add_patch(Rectangle((length - 0.9, -0.05), 0.9, 0.1, fc="white", ec="none"))
    ax.add_patch(FancyArrowPatch((length - 0.3, 1.0), (length - 0.3, -1.0),
                                 connectionstyle="arc3,rad=-0.6", arrowstyle="->",
                                 mutation_scale=12, color=PALETTE[5]))
    ax.text(length + 1.1, -0.2, "helicotrema\n($p = 0$)", fontsize=9, color=PALETTE[5])
    # stapes and round window at the base
    ax.add_patch(Rectangle((-0.35, 0.55), 0.35, 0.8, fc=PALETTE[4], ec="k"))
    ax.add_patch(FancyArrowPatch((-1.2, 0.95), (-0.4, 0.95), arrowstyle="-|>",
                                 mutation_scale=14, color=PALETTE[4]))
    ax.text(-1.3, 1.55, "stapes", fontsize=9, color=PALETTE[4])
    ax.add_patch(Rectangle((-0.35, -1.35), 0.35, 0.8, fc="white", ec="k", ls="--"))
    ax.text(-1.5, -1.75, "round\nwindow", fontsize=8, ha="right")
    # axes
    o = np.array([0.0, -2.7])
    for d, lab in [((1.4, 0), "$x$"), ((0.55 * ox, 0.55 * oy), "$y$"), ((0, 0.9), "$z$")]:
        ax.add_patch(FancyArrowPatch(o, o + d, arrowstyle="-|>", mutation_scale=10))
        ax.text(*(o + 1.15 * np.array(d) + [0.05, 0.0]), lab, fontsize=10)
    ax.annotate("", (length, -2.3), (0, -2.3), arrowprops=dict(arrowstyle="<->"))
    ax.text(length / 2, -2.6, "$L$ = 35 mm  (base, $x = 0$ → apex, $x = L$)", ha="center",
            fontsize=9)
    ax.text(length + ox + 0.1, 1.2, "$H$", fontsize=9)
    ax.text(length + 0.25, 2.15, "$W$", fontsize=9)
    return fig


# ---- Fig. 2 -----------------------------------------------------------------------------
def fig2_wavenumbers(x, k3, k1d=None, labels=("wave 1", "wave 2"), title=None) -> Figure:
    """Fig. 2: Re and Im of the two forward roots of Eq. (9) vs x; the 1D root dashed.

    ``x`` (m), ``k3`` ``(len(x), 2)`` rad/m, ``k1d`` ``(len(x),)`` rad/m or ``None``,
    ``labels`` two strings, ``title`` a string or ``None``.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 5)
    >>> fig = fig2_wavenumbers(x, np.ones((5, 2)) * (1e3 - 1e2j), np.ones(5) * 1e3)
    >>> len(fig.axes)
    4
    """
    x = _positions("x", x)
    k3 = check_array("k3", k3, (len(x), 2), dtype=complex, finite=False)
    if k1d is not None:
        k1d = _curve("k1d", k1d, len(x))
    labels = _labels("labels", labels, 2)
    if title is not None and not isinstance(title, str):
        raise TypeError(f"title must be a string or None, got {title!r}")
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True)
    xm = np.asarray(x) / MM
    for row in range(2):
        for col, (part, name) in enumerate([(np.real, "Re"), (np.imag, "Im")]):
            ax = axs[row, col]
            ax.plot(xm, part(k3[:, row]) * MM, color=PALETTE[5], label=labels[row] + " (3D)")
            if row == 0 and k1d is not None:
                ax.plot(xm, part(k1d) * MM, "--", color=PALETTE[4], label="1D (Eq. 7)")
            ax.set_ylabel(f"{name} $k$ (mm$^{{-1}}$)")
            ax.set_title(f"{labels[row]}: {name} $k$", fontsize=10)
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel("$x$ (mm)")
        axs[row, 0].legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


# ---- Fig. 3 -----------------------------------------------------------------------------
def fig3_response(x, v_fe, v_wkb=None, labels=("full FE", "WKB (wave 1)"), floor_db=-80.0,
                  extra=None) -> Figure:
    """Fig. 3: amplitude (dB) and phase (cycles) of the modal BM velocity vs x.

    ``x`` (m) and each velocity (``v_fe``, ``v_wkb`` or ``None``) one value per position;
    ``labels`` two strings; ``floor_db`` the lowest level shown, dB. ``extra``: optional list
    of ``(v, label)`` drawn thin (e.g. another reading).

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> len(fig3_response(x, np.exp(-1j * 1e3 * x), np.exp(-1j * 1e3 * x)).axes)
    2
    """
    x = _positions("x", x)
    v_fe = _curve("v_fe", v_fe, len(x))
    if v_wkb is not None:
        v_wkb = _curve("v_wkb", v_wkb, len(x))
    labels = _labels("labels", labels, 2)
    floor_db = _floor(floor_db)
    extra = _pairs("extra", extra, len(x))
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    xm = np.asarray(x) / MM
    curves = [(v_fe, labels[0], "-", PALETTE[0], 1.8)]
    if v_wkb is not None:
        curves.append((v_wkb, labels[1], "--", PALETTE[4], 1.5))
    for v, lab in extra or []:
        curves.append((v, lab, ":", PALETTE[5], 1.2))
    for v, lab, ls, c, lw in curves:
        a1.plot(xm, _db(v), ls, color=c, lw=lw, label=lab)
        a2.plot(xm, np.unwrap(np.angle(v)) / (2 * np.pi), ls, color=c, lw=lw, label=lab)
    top = max(np.max(_db(v)) for v, *_ in curves)
    a1.set_ylim(max(floor_db, top - 100), top + 10)
    a1.set_ylabel(r"$|v_\mathrm{BM}|$ (dB re $V_\mathrm{s}$)")
    a2.set_ylabel("phase (cycles)")
    a2.set_xlabel("$x$ (mm)")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    return fig


def readings_response(x, responses, labels, x_marks=None) -> Figure:
    """Modal BM velocity amplitude for several readings of the paper on one axis.

    ``responses``: a non-empty list of curves (one value per ``x``), ``labels`` one string
    each; ``x_marks``: optional ``(position m, label)`` pairs drawn as vertical lines.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> fig = readings_response(x, [np.ones(8), 2 * np.ones(8)], ["a", "b"], [(0.02, "place")])
    >>> len(fig.axes[0].lines)
    3
    """
    x = _positions("x", x)
    if not isinstance(responses, list | tuple) or not responses:
        raise TypeError(f"responses must be a non-empty list of curves, got {responses!r}"[:300])
    responses = [_curve(f"responses[{i}]", v, len(x)) for i, v in enumerate(responses)]
    labels = _labels("labels", labels, len(responses))
    x_marks = _pairs("x_marks", x_marks, None)
    fig = Figure(figsize=(8, 3.6), layout="constrained")
    ax = fig.subplots()
    xm = np.asarray(x) / MM
    for i, (v, lab) in enumerate(zip(responses, labels, strict=True)):
        ax.plot(xm, _db(v), color=PALETTE[(i + 1) % len(PALETTE)], label=lab)
    top = max(np.max(_db(v)) for v in responses)
    ax.set_ylim(top - 80, top + 8)
    for xv, lab in x_marks or []:
        ax.axvline(xv / MM, color="0.5", ls=":", lw=1)
        ax.text(xv / MM, 0.02, " " + lab, rotation=90, va="bottom", fontsize=8,
                transform=ax.get_xaxis_transform())
    ax.set_xlabel("$x$ (mm)")
    ax.set_ylabel("modal BM velocity (dB)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


# ---- Fig. 4 -----------------------------------------------------------------------------
def fig4_segment() -> Figure:
    """Fig. 4: one segment of the WFE model with its left and right faces, p and q.

    Examples
    --------
    >>> len(fig4_segment().axes)
    1
    """
    fig, ax = _drawing((7, 3.7), (-3.2, 7.2), (-1.45, 4.2))
    ox, oy = 1.2, 0.8
    w, h = 3.0, 2.4

    def face(x0, color, label):
        ax.add_patch(Polygon([(x0, 0), (x0 + ox, oy), (x0 + ox, oy + h), (x0, h)], fc=color,
                             ec="k", alpha=0.9))
        for i in range(1, 4):   # the 8 x 4 grid lines (drawn lightly, 4 x 4 shown)
            ax.plot([x0, x0 + ox], [i * h / 4, i * h / 4 + oy], color="0.4", lw=0.5)
            ax.plot([x0 + i * ox / 4, x0 + i * ox / 4], [i * oy / 4, i * oy / 4 + h],
                    color="0.4", lw=0.5)
        ax.text(x0 + ox / 2, h + oy + 0.25, label, ha="center", fontsize=10)

    face(0, "#cfe8f6", "left face")
    ax.plot([0, w], [0, 0], "k")
    ax.plot([0, w], [h, h], "k")
    ax.plot([ox, w + ox], [h + oy, h + oy], "k")
    ax.plot([ox, w + ox], [oy, oy], "k", ls=":")
    face(w, "#a9d4ee", "right face")
    ax.add_patch(Polygon([(0, 0), (w, 0), (w + 0.45 * ox, 0.45 * oy), (0.45 * ox, 0.45 * oy)],
                         fc=PALETTE[1], ec="k", alpha=0.9))
    ax.text(w / 2 + 0.3, -0.45, "BM plate slice (condensed, Eq. 24)", ha="center", fontsize=9)
    ax.annotate("", (w, -0.85), (0, -0.85), arrowprops=dict(arrowstyle="<->"))
    ax.text(w / 2, -1.15, r"$\Delta$", ha="center", fontsize=10)
    ax.add_patch(FancyArrowPatch((-1.6, 1.6), (0.1, 1.6), arrowstyle="-|>",
                                 mutation_scale=14, color=PALETTE[5]))
    ax.text(-3.1, 1.85, r"$\mathbf{p}_\mathrm{L}(n),\ \mathbf{q}_\mathrm{L}(n)$", fontsize=11,
            color=PALETTE[5])
    ax.add_patch(FancyArrowPatch((w + ox + 0.1, 1.6), (w + ox + 1.8, 1.6), arrowstyle="<|-",
                                 mutation_scale=14, color=PALETTE[4]))
    ax.text(w + ox + 0.4, 1.85, r"$\mathbf{p}_\mathrm{R}(n),\ \mathbf{q}_\mathrm{R}(n)$",
            fontsize=11, color=PALETTE[4])
    ax.text(w / 2 + 0.6, 3.8, r"segment $n$: $\tilde{\mathbf{D}}(n)\,\mathbf{p}(n) = "
            r"\mathbf{q}(n)$", ha="center", fontsize=11)
    return fig


# ---- Fig. 5 -----------------------------------------------------------------------------
def fig5_waves(x, k, radial_y, radial_shapes, labels) -> Figure:
    """Fig. 5: (a) Re k and (b) Im k of the selected waves vs x; (c) their radial BM shapes.

    ``k`` ``(nx, n)`` rad/m; ``radial_shapes`` ``(n_y, n)`` complex BM velocity across the
    width at each wave's place of largest Re k (normalised here); ``x`` (m) and
    ``radial_y`` (m) positions; ``labels`` one string per column.

    Examples
    --------
    >>> x, y = np.linspace(0.0, 35e-3, 8), np.linspace(0.0, 0.3e-3, 5)
    >>> k = np.ones((8, 2)) * (1e3 - 1e2j)
    >>> shapes = np.sin(np.pi * y / 0.3e-3)[:, None] * np.ones(2) + 0.1
    >>> len(fig5_waves(x, k, y, shapes, ["wave 1", "wave 2"]).axes)
    3
    """
    x = _positions("x", x)
    radial_y = _positions("radial_y", radial_y)
    labels = _labels("labels", labels)
    k = check_array("k", k, (len(x), len(labels)), dtype=complex, finite=False)
    radial_shapes = check_array("radial_shapes", radial_shapes, (len(radial_y), len(labels)),
                                dtype=complex)
    fig = Figure(figsize=(8, 8), layout="constrained")
    a, b, c = fig.subplots(3, 1)
    xm = np.asarray(x) / MM
    for j, lab in enumerate(labels):
        col = PALETTE[j % len(PALETTE)] if j else PALETTE[0]
        a.plot(xm, k[:, j].real * MM, color=col, label=lab)
        b.plot(xm, k[:, j].imag * MM, color=col, label=lab)
        s = radial_shapes[:, j]
        s = s * np.exp(-1j * np.angle(s[np.abs(s).argmax()]))
        c.plot(np.asarray(radial_y) / MM, s.real / np.abs(s).max(), color=col, label=lab)
    a.set_ylabel("Re $k$ (mm$^{-1}$)")
    b.set_ylabel("Im $k$ (mm$^{-1}$)")
    for ax in (a, b):
        ax.set_xlabel("$x$ (mm)")
        ax.grid(alpha=0.3)
    b.set_ylim(max(b.get_ylim()[0], -40), 0.5)
    c.set_xlabel("$y$ (mm)")
    c.set_ylabel("normalised BM velocity")
    c.grid(alpha=0.3)
    a.legend(fontsize=8, ncol=5)
    a.set_title("(a)", loc="left", fontsize=10)
    b.set_title("(b)", loc="left", fontsize=10)
    c.set_title("(c)", loc="left", fontsize=10)
    return fig


# ---- Fig. 6 -----------------------------------------------------------------------------
def fig6_pressures(y_nodes, z_nodes, pressures, labels, bm_width) -> Figure:
    """Fig. 6: each wave's pressure over the cross-section, both chambers (mirror: -p).

    ``pressures`` ``(n_face, n)`` complex, face nodes ordered ``iy * (nz + 1) + iz``;
    ``y_nodes``, ``z_nodes`` the face's node positions (m); ``labels`` ``n`` strings;
    ``bm_width`` (m) > 0.

    Examples
    --------
    >>> y, z = np.linspace(0.0, 1e-3, 3), np.linspace(0.0, 1e-3, 2)
    >>> fig = fig6_pressures(y, z, np.arange(1.0, 13.0).reshape(6, 2), ["a", "b"], 0.3e-3)
    >>> len(fig.axes)                              # two panels and the colour bar
    3
    """
    y_nodes, z_nodes = _positions("y_nodes", y_nodes), _positions("z_nodes", z_nodes)
    labels = _labels("labels", labels)
    if not labels:
        raise ValueError("labels must hold at least one label, got none")
    pressures = check_array("pressures", pressures, (len(y_nodes) * len(z_nodes), len(labels)),
                            dtype=complex)
    check_real("bm_width", bm_width, 0.0, open_low=True)
    n = len(labels)
    fig = Figure(figsize=(2.0 * n + 1.0, 4.0), layout="constrained")
    axs = fig.subplots(1, n, sharey=True)
    ny, nz = len(y_nodes), len(z_nodes)
    y = np.asarray(y_nodes) / MM
    z = np.asarray(z_nodes) / MM
    zz = np.concatenate([-z[::-1], z])
    im = None
    for j, ax in enumerate(np.atleast_1d(axs)):
        p = pressures[:, j].reshape(ny, nz)
        p = p * np.exp(-1j * np.angle(p.ravel()[np.abs(p).argmax()]))
        p = (p.real / np.abs(p).max()).T                   # (nz, ny)
        full = np.vstack([-p[::-1], p])                    # lower chamber mirrored, -p
        im = ax.pcolormesh(y, zz, full, shading="gouraud", cmap="RdBu_r", vmin=-1, vmax=1)
        ax.plot([0, bm_width / MM], [0, 0], color=PALETTE[1], lw=4, solid_capstyle="butt")
        ax.plot([bm_width / MM, y[-1]], [0, 0], color="k", lw=2)
        ax.set_title(labels[j], fontsize=10)
        ax.set_xlabel("$y$ (mm)")
        ax.set_aspect("equal")
    np.atleast_1d(axs)[0].set_ylabel("$z$ (mm)")
    fig.colorbar(im, ax=axs, shrink=0.8, label="normalised pressure")
    return fig


# ---- Fig. 7 -----------------------------------------------------------------------------
def fig7_decomposition(x, contributions, labels, v_wkb, v_fe, floor_db=-80.0) -> Figure:
    """Fig. 7: each selected wave's contribution, the WKB slow wave and the full FE (dB).

    ``contributions`` ``(len(x), len(labels))``; ``v_wkb``, ``v_fe`` one value per ``x``.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> v = np.exp(-1j * 1e3 * x)
    >>> fig = fig7_decomposition(x, np.stack([v, v / 10], axis=1), ["1", "2"], v, v)
    >>> len(fig.axes[0].lines)
    4
    """
    x = _positions("x", x)
    labels = _labels("labels", labels)
    contributions = check_array("contributions", contributions, (len(x), len(labels)),
                                dtype=complex, finite=False)
    v_wkb, v_fe = _curve("v_wkb", v_wkb, len(x)), _curve("v_fe", v_fe, len(x))
    floor_db = _floor(floor_db)
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    xm = np.asarray(x) / MM
    ax.plot(xm, _db(v_fe), color="0.6", lw=4, label="full FE", zorder=1)
    for j, lab in enumerate(labels):
        ax.plot(xm, _db(contributions[:, j]), color=PALETTE[(j + 1) % len(PALETTE)],
                label=lab, zorder=2)
    ax.plot(xm, _db(v_wkb), "--", color=PALETTE[0], label="WKB (wave 1)", zorder=3)
    top = np.max(_db(v_fe))
    ax.set_ylim(max(floor_db, top - 100), top + 10)
    ax.set_xlabel("$x$ (mm)")
    ax.set_ylabel(r"$|v_\mathrm{BM}|$ (dB re $V_\mathrm{s}$)")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    return fig


def backward_waves(x, forward, backward_sets, labels) -> Figure:
    """The forward slow wave and estimates of the backward one, amplitude (dB) vs x.

    ``forward`` and each of ``backward_sets`` one value per ``x``; ``labels`` one string
    per backward set.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> len(backward_waves(x, np.ones(8), [1e-3 * np.ones(8)], ["plain"]).axes[0].lines)
    2
    """
    x = _positions("x", x)
    forward = _curve("forward", forward, len(x))
    if not isinstance(backward_sets, list | tuple):
        raise TypeError(f"backward_sets must be a list of curves, got {backward_sets!r}"[:300])
    backward_sets = [_curve(f"backward_sets[{i}]", b, len(x))
                     for i, b in enumerate(backward_sets)]
    labels = _labels("labels", labels, len(backward_sets))
    fig = Figure(figsize=(8, 4.0), layout="constrained")
    ax = fig.subplots()
    xm = np.asarray(x) / MM
    ax.plot(xm, _db(forward), color=PALETTE[0], lw=2, label="forward slow wave")
    for i, (b, lab) in enumerate(zip(backward_sets, labels, strict=True)):
        ax.plot(xm, _db(b), color=PALETTE[(i + 4) % len(PALETTE)], label=lab)
    top = np.max(_db(forward))
    ax.set_ylim(top - 160, top + 10)
    ax.set_xlabel("$x$ (mm)")
    ax.set_ylabel("modal BM velocity (dB)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def place_map(frequencies, peaks, places, labels=("FE response peak",
                                                  "natural-frequency place")) -> Figure:
    """Position of the response peak (and of the natural-frequency place) vs frequency.

    ``frequencies`` (Hz, > 0), ``peaks`` and ``places`` (m): one value each per frequency;
    ``labels`` two strings.

    Examples
    --------
    >>> f = np.array([500.0, 1000.0, 2000.0])
    >>> len(place_map(f, [0.027, 0.021, 0.016], [0.027, 0.021, 0.016]).axes[0].lines)
    2
    """
    frequencies = _positions("frequencies", frequencies)
    if np.any(frequencies <= 0):
        raise ValueError(f"frequencies must be > 0 Hz (a log axis), got {frequencies}")
    peaks = check_array("peaks", peaks, (len(frequencies),))
    places = check_array("places", places, (len(frequencies),))
    labels = _labels("labels", labels, 2)
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    f = np.asarray(frequencies) / 1e3
    ax.semilogx(f, np.asarray(peaks) / MM, "o-", color=PALETTE[5], label=labels[0])
    ax.semilogx(f, np.asarray(places) / MM, "--", color=PALETTE[4], label=labels[1])
    ticks = [t for t in (0.25, 0.5, 1, 2, 4, 8, 16) if f.min() <= t <= f.max()]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel("position from the stapes (mm)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def cost_growth(sizes, times, labels, xlabel) -> Figure:
    """Log-log plot of wall time against problem size for several methods.

    ``sizes`` (> 0) and each of ``times`` (s, > 0) one value per size; ``labels`` one string
    per method; ``xlabel`` a string.

    Examples
    --------
    >>> fig = cost_growth([64, 128], [[0.01, 0.02], [0.1, 0.4]], ["FE", "WFE"], "nx")
    >>> len(fig.axes[0].lines)
    2
    """
    sizes = _positions("sizes", sizes)
    if not isinstance(times, list | tuple):
        raise TypeError(f"times must be a list of timings, one per method, got {times!r}"[:300])
    times = [check_array(f"times[{i}]", t, (len(sizes),)) for i, t in enumerate(times)]
    if np.any(sizes <= 0) or any(np.any(t <= 0) for t in times):
        raise ValueError("sizes and times must be > 0 (a log-log plot)")
    labels = _labels("labels", labels, len(times))
    if not isinstance(xlabel, str):
        raise TypeError(f"xlabel must be a string, got {xlabel!r}")
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    for i, (t, lab) in enumerate(zip(times, labels, strict=True)):
        ax.loglog(sizes, t, "o-", color=PALETTE[(i + 1) % len(PALETTE)], label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("median wall time (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def _instances(name: str, items, cls, what: str) -> None:
    """``TypeError`` unless ``items`` is a non-empty list or tuple of ``cls``."""
    if not isinstance(items, list | tuple) or not items:
        raise TypeError(f"{name} must be a non-empty list of {cls.__name__}, got "
                        f"{items!r}"[:300])
    for i, item in enumerate(items):
        check_instance(f"{name}[{i}]", item, cls, what)


#: How :func:`convergence` names the quantities of a
#: :class:`cochlea.studies.convergence.Convergence`.
CONVERGENCE_LABELS = {"peak_place": "peak place", "peak_level": "peak level",
                      "damping_threshold": "damping threshold", "added_mass": "added mass"}


def convergence(studies) -> Figure:
    """The successive changes of each result under refinement, one panel per study.

    ``studies``: a list of :class:`cochlea.studies.convergence.Convergence`. Each quantity ``q`` is
    drawn as ``|q_(i+1) - q_i| / |q_f|`` (``q_f`` on the finest mesh) against the finer
    mesh's element size relative to the coarsest (1/2, 1/4, ...), log-log, with a dashed
    line of slope 2 (the linear elements' order) for reference; a quantity that does not
    change (the added mass along x) is left out.

    Examples
    --------
    >>> import numpy as np
    >>> from cochlea import Mesh
    >>> from cochlea.studies.convergence import Convergence
    >>> q = np.array([1.0, 1.25, 1.3125])                       # differences 1/4, 1/16
    >>> c = Convergence(meshes=tuple(Mesh(n) for n in (64, 128, 256)), refined="x",
    ...                 peak_place=q, peak_level=q, damping_threshold=q,
    ...                 added_mass=np.ones(3), added_mass_exact=1.0, orders={}, richardson={})
    >>> fig = convergence([c])
    >>> len(fig.axes), len(fig.axes[0].lines)                   # three quantities + slope 2
    (1, 4)
    """
    from ...studies.convergence import Convergence

    _instances("studies", studies, Convergence, "a cochlea.convergence.Convergence")
    fig = Figure(figsize=(4.2 * len(studies), 3.8), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(studies), sharey=True))
    for ax, c in zip(axes, studies, strict=True):
        h = 0.5 ** np.arange(1, len(c.meshes))
        for i, (name, label) in enumerate(CONVERGENCE_LABELS.items()):
            q = getattr(c, name)
            d = np.abs(np.diff(q)) / abs(q[-1])
            if not np.any(d > 0):
                continue
            ax.loglog(h, d, "o-", color=PALETTE[i % len(PALETTE)], label=label)
        ref = ax.get_lines()[0].get_ydata()[0] if ax.get_lines() else 1.0
        ax.loglog(h, ref * (h / h[0]) ** 2, "--", color="0.5", lw=1, label="slope 2")
        what = "cross-section (y, z)" if c.refined == "section" else "segments (x)"
        ax.set_title(f"refining the {what}", fontsize=10)
        ax.set_xlabel("element size / the coarsest mesh's")
        ax.set_xticks(h, [f"1/{round(1 / v)}" for v in h])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(alpha=0.3, which="both")
        ax.invert_xaxis()
    axes[0].set_ylabel("relative change from the coarser mesh")
    richest = max(axes, key=lambda a: len(a.get_lines()))      # every quantity's line
    richest.legend(fontsize=8)
    return fig


def slow_wave_sections(waves, labels, nyquist: float | None = None,
                       window=(20e-3, 35e-3)) -> Figure:
    """The slow wave's ``Re k`` and ``-Im k`` (1/mm) along x on several cross-sections.

    ``waves``: a list of :class:`cochlea.solvers.wfe.Waves` (column 0, the slow wave tracked from
    the base, is drawn); ``labels``: one string each; ``nyquist``: ``pi / Delta`` (rad/m), the
    largest ``Re k`` the segments represent, drawn dashed on the ``Re k`` panel;
    ``window``: the x range drawn, m.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> w = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> fig = slow_wave_sections([w], ["2 × 1"], nyquist=np.pi / w.delta)
    >>> len(fig.axes), len(fig.axes[0].lines)
    (2, 2)
    """
    from ...solvers.wfe import Waves

    _instances("waves", waves, Waves, "the Waves of cochlea.wfe.analyse")
    labels = _labels("labels", labels, len(waves))
    fig = Figure(figsize=(8, 3.6), layout="constrained")
    re_ax, im_ax = fig.subplots(1, 2, sharex=True)
    for i, (w, label) in enumerate(zip(waves, labels, strict=True)):
        keep = (w.x >= window[0]) & (w.x <= window[1])
        x, k = w.x[keep] * 1e3, w.k[keep, 0] * 1e-3
        colour = PALETTE[(i + 1) % len(PALETTE)]
        re_ax.plot(x, k.real, color=colour, label=label)
        im_ax.plot(x, -k.imag, color=colour, label=label)
    if nyquist is not None:
        re_ax.axhline(check_real("nyquist", nyquist, 0.0) * 1e-3, ls="--", color="0.5", lw=1,
                      label=r"$\pi / \Delta$")
    re_ax.set_ylabel(r"Re $k$ (mm$^{-1}$)")
    im_ax.set_ylabel(r"$-$Im $k$ (mm$^{-1}$)")
    for ax in (re_ax, im_ax):
        ax.set_xlabel("x (mm)")
        ax.grid(alpha=0.3)
    re_ax.legend(fontsize=8)
    return fig


def section_growth(growths, labels) -> Figure:
    """Log-log plot of ``fe.solve``'s wall time against the nodes per face, with fitted lines.

    ``growths``: a list of :class:`cochlea.paper.quantities.CostGrowth` (one per method, each with
    its own sections); ``labels``: one string each. Each is drawn as measured points and its
    least-squares power law ``a n^b`` (dashed), the exponent ``b`` in the legend.

    Examples
    --------
    >>> import numpy as np
    >>> from cochlea.paper.quantities import CostGrowth
    >>> g = CostGrowth(sections=((1, 1, 1), (2, 2, 2)), n_face=np.array([6, 15]),
    ...                seconds=np.array([0.01, 0.05]), exponent=1.76, method="modes", nx=32)
    >>> fig = section_growth([g], ["duct modes"])
    >>> len(fig.axes[0].lines), fig.axes[0].get_legend().get_texts()[0].get_text()
    (2, 'duct modes: $n^{1.76}$')
    """
    from ..quantities import CostGrowth

    _instances("growths", growths, CostGrowth, "a cochlea.quantities.CostGrowth")
    labels = _labels("labels", labels, len(growths))
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    for i, (g, lab) in enumerate(zip(growths, labels, strict=True)):
        colour = PALETTE[(i + 1) % len(PALETTE)]
        n, t = g.n_face.astype(float), g.seconds
        a = np.exp(np.mean(np.log(t) - g.exponent * np.log(n)))
        ax.loglog(n, t, "o", color=colour, label=f"{lab}: $n^{{{g.exponent:.2f}}}$")
        ax.loglog(n, a * n**g.exponent, "--", color=colour, lw=1)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("pressure nodes per face, $n$")
    ax.set_ylabel("wall time (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def tuning_curves(frequencies, responses, labels) -> Figure:
    """Level (dB) and phase (cycles) of responses against frequency: tuning curves.

    ``frequencies`` (Hz, > 0, increasing); ``responses``: one complex array per place, each
    ``len(frequencies)`` long; ``labels``: one string each. The phase is unwrapped along
    frequency from the lowest. The level axis shows the 80 dB below the highest peak.

    Examples
    --------
    >>> f = np.geomspace(100.0, 1e4, 50)
    >>> len(tuning_curves(f, [1 / (1 - (f / 1e3) ** 2 + 0.1j * f / 1e3)], ["x"]).axes)
    2
    """
    frequencies = _positions("frequencies", frequencies)
    if np.any(frequencies <= 0) or np.any(np.diff(frequencies) <= 0):
        raise ValueError("frequencies must be > 0 Hz and increasing (a log axis)")
    if not isinstance(responses, list | tuple) or not responses:
        raise TypeError(f"responses must be a non-empty list of arrays, got {responses!r}"[:300])
    responses = [_curve(f"responses[{i}]", r, len(frequencies)) for i, r in enumerate(responses)]
    labels = _labels("labels", labels, len(responses))
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    f = np.asarray(frequencies) / 1e3
    for i, (r, label) in enumerate(zip(responses, labels, strict=True)):
        colour = PALETTE[(i + 1) % len(PALETTE)]
        top.semilogx(f, _db(r), color=colour, label=label)
        bottom.semilogx(f, np.unwrap(np.angle(r)) / (2 * np.pi), color=colour, label=label)
    top_db = max(float(np.nanmax(_db(r))) for r in responses)
    top.set_ylim(top_db - 80, top_db + 5)      # 80 dB below the highest peak, as Fig. 3
    top.set_ylabel("BM velocity / stapes velocity (dB)")
    bottom.set_ylabel("phase (cycles)")
    bottom.set_xlabel("frequency (kHz)")
    ticks = [t for t in (0.25, 0.5, 1, 2, 4, 8, 16) if f.min() <= t <= f.max()]
    bottom.set_xticks(ticks, [f"{t:g}" for t in ticks])
    bottom.xaxis.set_minor_formatter(NullFormatter())
    for ax in (top, bottom):
        ax.grid(alpha=0.3, which="both")
    top.legend(fontsize=8)
    return fig


def best_frequency_map(x, best, natural, labels=("best frequency (FE)",
                                                 "natural frequency (Eq. 11)")) -> Figure:
    """The tonotopic map: best frequency and natural frequency (Hz) against place (m).

    Examples
    --------
    >>> x = np.array([0.01, 0.02])
    >>> len(best_frequency_map(x, [4e3, 1e3], [4.5e3, 1.1e3]).axes[0].lines)
    2
    """
    x = _positions("x", x)
    best = check_array("best", best, (len(x),), finite=False)
    natural = check_array("natural", natural, (len(x),))
    labels = _labels("labels", labels, 2)
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    ax.semilogy(np.asarray(x) / MM, np.asarray(natural) / 1e3, "--", color=PALETTE[4],
                label=labels[1])
    ax.semilogy(np.asarray(x) / MM, np.asarray(best) / 1e3, "o", ms=3, color=PALETTE[5],
                label=labels[0])
    ax.set_xlabel("position from the stapes (mm)")
    ax.set_ylabel("frequency (kHz)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


# ---- Both chambers (cochlea.extensions.chambers) -----------------------------------------
def chamber_wavenumbers(x, slow, fast, slow_long, fast_long,
                        labels=("slow wave (WFE, both chambers)", "fast wave (WFE)",
                                "slow root, long-wave two-duct model",
                                "fast root, long-wave ($k_0$)")) -> Figure:
    """Real and minus imaginary parts of the slow and fast waves' k (1/mm, log scale) vs x.

    ``slow``, ``fast`` (the WFE's) and ``slow_long``, ``fast_long`` (a model's): one complex
    wavenumber (rad/m) per ``x`` (m); ``labels``: four strings. Parts that are not positive
    (the lossless fast wave's ``Im k``) are left out of the log axes.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> k = 1e3 - 1e2j + 0 * x
    >>> len(chamber_wavenumbers(x, k, 4.2 + 0 * x, k, 4.2 + 0 * x).axes)
    2
    """
    x = _positions("x", x)
    curves = [_curve(n, v, len(x)) for n, v in
              (("slow", slow), ("fast", fast), ("slow_long", slow_long),
               ("fast_long", fast_long))]
    labels = _labels("labels", labels, 4)
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    xm = np.asarray(x) / MM
    styles = [("-", PALETTE[5], 2.4), ("-", PALETTE[4], 2.4), ("--", PALETTE[0], 1.4),
              (":", PALETTE[0], 1.8)]
    for v, lab, (ls, c, lw) in zip(curves, labels, styles, strict=True):
        re = np.where(v.real > 0, v.real * MM, np.nan)
        im = np.where(-v.imag > 0, -v.imag * MM, np.nan)
        a1.plot(xm, re, ls, color=c, lw=lw, label=lab)
        if np.any(np.isfinite(im)):
            a2.plot(xm, im, ls, color=c, lw=lw, label=lab)
    a1.set_yscale("log")
    a2.set_yscale("log")
    a1.set_ylabel(r"Re $k$ (1/mm)")
    a2.set_ylabel(r"$-$Im $k$ (1/mm)")
    a2.set_xlabel("$x$ (mm)")
    a1.legend(fontsize=8, loc="center left")
    for a in (a1, a2):
        a.grid(alpha=0.3, which="both")
    return fig


def chamber_response(x, v_two, v_mirrored, labels=("both chambers, stapes + round window",
                                                   "mirrored model")) -> Figure:
    """BM response of the two-chamber model against the mirrored one, with the difference.

    Three panels against ``x`` (m): both levels (dB re the stapes velocity), the
    difference in dB, and the difference in phase (cycles). ``v_two``, ``v_mirrored``: one
    modal BM velocity per ``x``, non-zero; ``labels``: two strings.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 8)
    >>> len(chamber_response(x, np.exp(-1j * 1e3 * x), 1.01 * np.exp(-1j * 1e3 * x)).axes)
    3
    """
    x = _positions("x", x)
    v_two = _curve("v_two", v_two, len(x))
    v_mirrored = _curve("v_mirrored", v_mirrored, len(x))
    labels = _labels("labels", labels, 2)
    ratio = v_two / v_mirrored
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    a1, a2, a3 = fig.subplots(3, 1, sharex=True, height_ratios=[2, 1, 1])
    xm = np.asarray(x) / MM
    a1.plot(xm, _db(v_two), color=PALETTE[5], lw=2.2, label=labels[0])
    a1.plot(xm, _db(v_mirrored), ":", color=PALETTE[0], lw=1.6, label=labels[1])
    top = max(np.max(_db(v_two)), np.max(_db(v_mirrored)))
    a1.set_ylim(top - 80, top + 8)
    a1.set_ylabel(r"$|v_\mathrm{BM}|$ (dB re $V_\mathrm{s}$)")
    a1.legend(fontsize=8)
    a2.plot(xm, _db(ratio), color=PALETTE[4])
    a2.set_ylabel("difference (dB)")
    a3.plot(xm, np.angle(ratio) / (2 * np.pi), color=PALETTE[3])
    a3.set_ylabel("difference (cycles)")
    a3.set_xlabel("$x$ (mm)")
    for a in (a1, a2, a3):
        a.grid(alpha=0.3)
    return fig


def chamber_pressures(x_faces, p_sv, p_st, p_mirrored, x, amplitudes, labels) -> Figure:
    """The two chambers' pressures and the waves' amplitudes along the cochlea.

    (a) Face-mean pressures (dB re 1 Pa per m/s) of the SV (``p_sv``), the ST (``p_st``)
    and the mirrored model's chamber (``p_mirrored``), one per face position ``x_faces``
    (m). (b) Wave amplitudes (dB, the eigenvectors' unit 2-norm pressures), one curve per
    ``labels`` entry in ``amplitudes``, one value per segment centre ``x`` (m).

    Examples
    --------
    >>> xf, x = np.linspace(0.0, 35e-3, 9), np.linspace(1e-3, 34e-3, 8)
    >>> len(chamber_pressures(xf, xf + 1, xf + 2, xf + 3, x, [x + 1], ["slow"]).axes)
    2
    """
    x_faces = _positions("x_faces", x_faces)
    p = [_curve(n, v, len(x_faces)) for n, v in
         (("p_sv", p_sv), ("p_st", p_st), ("p_mirrored", p_mirrored))]
    x = _positions("x", x)
    if not isinstance(amplitudes, list | tuple) or not amplitudes:
        raise TypeError(f"amplitudes must be a non-empty list of curves, got "
                        f"{amplitudes!r}"[:300])
    amplitudes = [_curve(f"amplitudes[{i}]", a, len(x)) for i, a in enumerate(amplitudes)]
    labels = _labels("labels", labels, len(amplitudes))
    fig = Figure(figsize=(8, 6.0), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    xf = np.asarray(x_faces) / MM
    for v, lab, ls, c in zip(p, ("scala vestibuli", "scala tympani", "mirrored model"),
                             ("-", "-", ":"), (PALETTE[5], PALETTE[4], PALETTE[0]),
                             strict=True):
        a1.plot(xf, _db(v), ls, color=c, lw=1.8, label=lab)
    top = max(np.nanmax(_db(v)[np.isfinite(_db(v))]) for v in p)
    a1.set_ylim(top - 90, top + 8)
    a1.set_ylabel("mean pressure (dB re 1 Pa s/m)")
    a1.legend(fontsize=8)
    colours = [PALETTE[5], PALETTE[4], PALETTE[6], PALETTE[3], PALETTE[1]]
    for i, (a, lab) in enumerate(zip(amplitudes, labels, strict=True)):
        a2.plot(np.asarray(x) / MM, _db(a), color=colours[i % len(colours)],
                ls=("-", "-", "--")[i % 3], lw=2.2 if i == 1 else 1.6, label=lab)
    a2.set_ylabel("wave amplitude (dB re 1 Pa s/m)")
    a2.set_xlabel("$x$ (mm)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    return fig


def round_window_effect(ratios, level_db, cycles) -> Figure:
    """BM response at the peak against the round window's stiffness (log axis).

    ``ratios``: window stiffness over the fluid's compression stiffness (> 0);
    ``level_db`` (dB) and ``cycles``: the response relative to the mirrored model's, one
    per ratio.

    Examples
    --------
    >>> len(round_window_effect([0.1, 1.0, 10.0], [0.0, -1.0, -5.0], [0.0, 0.0, 0.0]).axes)
    2
    """
    ratios = _positions("ratios", ratios)
    if np.any(ratios <= 0):
        raise ValueError(f"ratios must be > 0 (a log axis), got {ratios!r}")
    level_db = check_array("level_db", level_db, (len(ratios),))
    cycles = check_array("cycles", cycles, (len(ratios),))
    fig = Figure(figsize=(8, 4.2), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.semilogx(ratios, level_db, "o-", color=PALETTE[5])
    a2.semilogx(ratios, cycles, "o-", color=PALETTE[3])
    a1.set_ylabel("level re mirrored (dB)")
    a2.set_ylabel("phase re mirrored (cycles)")
    a2.set_xlabel(r"round-window stiffness / fluid compression stiffness $\rho c^2 / 2L$")
    for a in (a1, a2):
        a.grid(alpha=0.3, which="both")
    return fig


def tuning_along(x, q10, qerb, group_delay, best_frequency) -> Figure:
    """Q10 and QERB, and the group delay at BF (ms and periods of BF), against place (m).

    All arrays one value per place (NaN: a gap). ``group_delay`` in s, ``best_frequency`` in
    Hz.

    Examples
    --------
    >>> x = np.array([0.01, 0.02])
    >>> len(tuning_along(x, [1.1, 1.2], [1.9, 2.0], [3e-4, 2e-3], [4e3, 1e3]).axes)
    3
    """
    x = _positions("x", x)
    q10, qerb, delay, bf = (check_array(name, v, (len(x),), finite=False) for name, v in (
        ("q10", q10), ("qerb", qerb), ("group_delay", group_delay),
        ("best_frequency", best_frequency)))
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    xm = np.asarray(x) / MM
    top.plot(xm, q10, "o-", ms=3, color=PALETTE[5], label="Q10")
    top.plot(xm, qerb, "s-", ms=3, color=PALETTE[1], label="QERB")
    top.set_ylabel("sharpness")
    top.set_ylim(0, None)
    top.legend(fontsize=8)
    bottom.semilogy(xm, delay / 1e-3, "o-", ms=3, color=PALETTE[5], label="ms")
    bottom.set_ylabel("group delay at BF (ms)")
    right = bottom.twinx()
    right.plot(xm, delay * bf, "--", color=PALETTE[4], label="periods of BF")
    right.set_ylabel("group delay at BF (periods of BF)", color=PALETTE[4])
    right.set_ylim(0, None)
    bottom.set_xlabel("position from the stapes (mm)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3, which="both")
    return fig


def _click_data(time, v, rows):
    time = _positions("time", time)
    v = check_array("v", v, (rows, len(time)), finite=True)
    return time, v


def click_waveforms(time, v, labels, envelopes=None) -> Figure:
    """Click responses at several places: one trace per place, each scaled to its own peak.

    ``time`` (s, increasing), ``v`` (P, N): the waveforms (any unit), ``labels``: one string
    per place (drawn at the right, above its trace); ``envelopes`` (P, N), optional, drawn dashed
    with the same scaling. Traces are stacked from the stapes (top) down.

    Examples
    --------
    >>> t = np.linspace(0, 5e-3, 200)
    >>> len(click_waveforms(t, [np.sin(6e3 * t)], ["x = 5 mm"]).axes[0].lines)
    1
    """
    labels = _labels("labels", labels)
    time, v = _click_data(time, v, len(labels))
    env = None if envelopes is None else check_array("envelopes", envelopes, v.shape)
    fig = Figure(figsize=(6.4, 1.0 + 0.9 * len(labels)), layout="constrained")
    ax = fig.subplots()
    t = time / 1e-3
    for i, label in enumerate(labels):
        scale = np.abs(v[i]).max() if env is None else env[i].max()
        colour = PALETTE[(i + 1) % len(PALETTE)]
        ax.plot(t, v[i] / scale / 2.2 - i, color=colour, lw=1)
        if env is not None:
            ax.plot(t, env[i] / scale / 2.2 - i, "--", color=colour, lw=0.7)
        ax.text(t[-1], -i + 0.12, label, fontsize=8, va="bottom", ha="right")
    ax.set_yticks([])
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time after the click (ms)")
    ax.set_ylabel("BM velocity, each place scaled to its peak")
    ax.grid(alpha=0.3, axis="x")
    return fig


def click_image(time, x, v, arrival=None) -> Figure:
    """Place x time image of the click's travelling wave: ``v`` (P, N) at places ``x`` (m)
    and times ``time`` (s), each place scaled to its own peak (a diverging colour map).

    ``arrival``: optional ``(x, t)`` pair of arrays (m, s), a curve drawn on the image (for
    example the group delay at each place's best frequency).

    Examples
    --------
    >>> t, x = np.linspace(0, 5e-3, 50), np.linspace(0.001, 0.03, 20)
    >>> v = np.sin(6e3 * t[None, :] - 300 * x[:, None])
    >>> len(click_image(t, x, v).axes)
    2
    """
    x = _positions("x", x)
    time, v = _click_data(time, v, len(x))
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    scale = np.abs(v).max(axis=1, keepdims=True)
    img = ax.pcolormesh(time / 1e-3, x / MM, v / np.where(scale > 0, scale, 1), cmap="RdBu_r",
                        vmin=-1, vmax=1, shading="nearest", rasterized=True)
    fig.colorbar(img, ax=ax, label="BM velocity / its peak at the place")
    if arrival is not None:
        if not isinstance(arrival, list | tuple) or len(arrival) != 2:
            raise TypeError(f"arrival must be a pair (x, t) of arrays, got {arrival!r}"[:300])
        ax_x = _positions("arrival x", arrival[0])
        ax_t = check_array("arrival t", arrival[1], (len(ax_x),), finite=False)
        ax.plot(ax_t / 1e-3, ax_x / MM, "k--", lw=1, label="group delay at BF")
        ax.legend(fontsize=8, loc="lower right")
    ax.set_xlabel("time after the click (ms)")
    ax.set_ylabel("position from the stapes (mm)")
    ax.set_xlim(time[0] / 1e-3, time[-1] / 1e-3)
    return fig


# ---- Beyond the passive BM ---------------------------------------------------

def _curve_sets(name: str, sets, n: int) -> list[np.ndarray]:
    if not isinstance(sets, list | tuple) or not sets:
        raise TypeError(f"{name} must be a non-empty list of arrays, got {sets!r}"[:300])
    return [_curve(f"{name}[{i}]", v, n) for i, v in enumerate(sets)]


def active_wavenumbers(x, wave1, wave2, labels, xmax: float | None = None) -> Figure:
    """Imaginary parts of waves 1 and 2 (1/mm) against x (mm), one curve per gain.

    ``x`` in m; ``wave1``, ``wave2``: one complex array (rad/m) per gain, ``len(x)`` long;
    ``labels``: one string each; ``xmax`` (m, optional): draw only ``x <= xmax``.
    ``Im k > 0`` is a growing forward wave (shaded).

    Examples
    --------
    >>> x = np.linspace(0.0, 0.035, 8)
    >>> len(active_wavenumbers(x, [x * 0 + 1j], [x * 0 - 1j], ["g = 0"]).axes)
    2
    """
    x = _positions("x", x)
    wave1 = _curve_sets("wave1", wave1, len(x))
    wave2 = _curve_sets("wave2", wave2, len(x))
    labels = _labels("labels", labels, len(wave1))
    if len(wave2) != len(wave1):
        raise ValueError(f"wave2 must hold {len(wave1)} curves, got {len(wave2)}")
    keep = x <= (np.inf if xmax is None else check_real("xmax", xmax, 0.0, open_low=True))
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for i, (k1, k2, label) in enumerate(zip(wave1, wave2, labels, strict=True)):
        colour = PALETTE[i % len(PALETTE)]
        top.plot(x[keep] * 1e3, k1[keep].imag / 1e3, color=colour, label=label)
        bottom.plot(x[keep] * 1e3, k2[keep].imag / 1e3, color=colour, label=label)
    for ax, name in ((top, "wave 1"), (bottom, "wave 2")):
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_ylabel(f"Im k, {name} (1/mm)")
        ax.grid(alpha=0.3)
    low, high = top.get_ylim()
    top.axhspan(0.0, max(high, 0.0), color=PALETTE[7], alpha=0.15, lw=0)
    top.set_ylim(low, high)
    bottom.set_xlabel("x (mm)")
    top.legend(fontsize=8)
    return fig


def active_responses(x, responses, labels, floor_db: float = -60.0) -> Figure:
    """Level (dB re stapes velocity) of the modal BM velocity against x (mm), per gain.

    Examples
    --------
    >>> x = np.linspace(0.0, 0.035, 8)
    >>> len(active_responses(x, [np.exp(-x)], ["g = 0"]).axes)
    1
    """
    x = _positions("x", x)
    responses = _curve_sets("responses", responses, len(x))
    labels = _labels("labels", labels, len(responses))
    floor_db = _floor(floor_db)
    fig = Figure(figsize=(6.4, 3.8), layout="constrained")
    ax = fig.subplots()
    for i, (v, label) in enumerate(zip(responses, labels, strict=True)):
        ax.plot(x * 1e3, _db(v), color=PALETTE[i % len(PALETTE)], label=label)
    top = max(float(np.nanmax(_db(v))) for v in responses)
    ax.set_ylim(top + floor_db, top + 5)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("BM velocity / stapes velocity (dB)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def growth_rates(gains, rates, labels, bound: float) -> Figure:
    """Growth rate (1/s) of the rightmost state-space eigenvalue against the gain.

    ``gains``: increasing, >= 0; ``rates``: one real array per case (``len(gains)``);
    ``bound``: the passive range's end, drawn dashed. Above zero: unstable.

    Examples
    --------
    >>> g = np.linspace(0.0, 0.4, 5)
    >>> len(growth_rates(g, [g - 0.2], ["smooth"], 0.13).axes[0].lines)
    3
    """
    gains = _positions("gains", gains)
    rates = [check_array(f"rates[{i}]", r, (len(gains),)) for i, r in
             enumerate(rates if isinstance(rates, list | tuple) else [None])]
    labels = _labels("labels", labels, len(rates))
    fig = Figure(figsize=(6.4, 3.8), layout="constrained")
    ax = fig.subplots()
    for i, (r, label) in enumerate(zip(rates, labels, strict=True)):
        ax.plot(gains, r, "o-", ms=3, color=PALETTE[i % len(PALETTE)], label=label)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.axvline(bound, color="0.3", ls="--", lw=1, label="end of the passive range")
    ax.set_xlabel("gain g")
    ax.set_ylabel("growth rate (1/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def strip_dispersion(frequencies, k_wfe, k_exact, labels) -> Figure:
    """Wavenumber (1/mm) of the in-vacuo strip's first radial wave against frequency (kHz).

    ``frequencies`` in Hz; ``k_wfe`` (markers) and ``k_exact`` (lines): one complex array
    (rad/m) per case, ``len(frequencies)`` long; ``Re k`` above the cut-on, ``-Im k``
    (dashed, evanescent) below it.

    Examples
    --------
    >>> f = np.array([1e3, 2e3])
    >>> len(strip_dispersion(f, [np.array([1j, 2])], [np.array([1j, 2])], ["e = 1"]).axes)
    1
    """
    frequencies = _positions("frequencies", frequencies)
    k_wfe = _curve_sets("k_wfe", k_wfe, len(frequencies))
    k_exact = _curve_sets("k_exact", k_exact, len(frequencies))
    labels = _labels("labels", labels, len(k_wfe))
    if len(k_exact) != len(k_wfe):
        raise ValueError(f"k_exact must hold {len(k_wfe)} curves, got {len(k_exact)}")
    fig = Figure(figsize=(6.4, 3.8), layout="constrained")
    ax = fig.subplots()
    f = frequencies / 1e3
    for i, (kw, ke, label) in enumerate(zip(k_wfe, k_exact, labels, strict=True)):
        colour = PALETTE[(i + 1) % len(PALETTE)]
        ax.plot(f, ke.real / 1e3, color=colour, label=f"{label}: Re k, closed form")
        ax.plot(f, -ke.imag / 1e3, color=colour, ls="--", label=f"{label}: -Im k")
        ax.plot(f, kw.real / 1e3, "o", ms=3, color=colour)
        ax.plot(f, -kw.imag / 1e3, "s", ms=3, mfc="none", color=colour)
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel("wavenumber (1/mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return fig


def coupled_waves(x, wave_sets, labels) -> Figure:
    """Re k (1/mm, log axis) of the propagating waves against x (mm), one colour per case.

    ``x`` in m; ``wave_sets``: one ``(len(x), n)`` complex array (rad/m) per case, NaN where
    no wave propagates (:func:`cochlea.extensions.coupled_plate.propagating_waves`); ``labels``: one
    each.

    Examples
    --------
    >>> x = np.array([0.01, 0.02])
    >>> k = np.array([[100.0, np.nan], [np.nan, 1e4]])
    >>> len(coupled_waves(x, [k], ["e = 0.1"]).axes)
    1
    """
    x = _positions("x", x)
    if not isinstance(wave_sets, list | tuple) or not wave_sets:
        raise TypeError(f"wave_sets must be a non-empty list of arrays, got {wave_sets!r}"[:300])
    sets = [check_array(f"wave_sets[{i}]", w, (len(x), None), dtype=complex, finite=False)
            for i, w in enumerate(wave_sets)]
    labels = _labels("labels", labels, len(sets))
    fig = Figure(figsize=(6.4, 3.8), layout="constrained")
    ax = fig.subplots()
    markers = "os^v"
    for i, (w, label) in enumerate(zip(sets, labels, strict=True)):
        colour = PALETTE[i % len(PALETTE)]
        for j in range(w.shape[1]):
            ax.semilogy(x * 1e3, w[:, j].real / 1e3, markers[j % 4], ms=max(8 - 1.5 * i, 2),
                        color=colour,
                        mfc="none" if j else colour, label=label if j == 0 else None)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("Re k of the propagating waves (1/mm)")
    ax.set_xlim(0, x.max() * 1e3 * 1.02)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def joined_response(x, responses, labels, x_waves, k, contributions, contribution_labels,
                    marks=None, place: float | None = None, floor_db: float = -60.0,
                    k_label: str = "tracked wave (WFE)") -> Figure:
    """The FE response with the BM joined along x, its tracked wave and its split into waves.

    Top: level (dB re stapes velocity) of the modal BM velocity against x (mm), one curve
    per case (``responses``, ``len(x)`` each, m/s per m/s; ``labels``). Middle: ``Re k``
    (1/mm, log axis) of one tracked wave ``k`` (rad/m, ``len(x_waves)``), with ``marks``:
    triples ``(x_m, k_m, label)`` of other wavenumbers drawn as markers (m, rad/m, NaN
    skipped). Bottom: the level of each of ``contributions`` (``len(x_waves)`` each, with
    ``contribution_labels``), the first drawn black. ``place`` (m): a dotted line on all
    three; ``floor_db``: the level axes span ``floor_db`` below the top curve's peak;
    ``k_label``: the tracked wave's legend entry.

    Examples
    --------
    >>> x = np.linspace(0.001, 0.035, 8)
    >>> fig = joined_response(x, [np.exp(-x)], ["e = 1"], x, x * 1e5 + 0j, [np.exp(-x)],
    ...                       ["FE"], marks=[(x, x * 1e5, "SAFE")], place=0.02)
    >>> len(fig.axes)
    3
    """
    x = _positions("x", x)
    responses = _curve_sets("responses", responses, len(x))
    labels = _labels("labels", labels, len(responses))
    x_waves = _positions("x_waves", x_waves)
    k = _curve("k", k, len(x_waves))
    contributions = _curve_sets("contributions", contributions, len(x_waves))
    contribution_labels = _labels("contribution_labels", contribution_labels,
                                  len(contributions))
    floor_db = _floor(floor_db)
    if marks is not None and not isinstance(marks, list | tuple):
        raise TypeError(f"marks must be a list of (x, k, label) triples, got {marks!r}"[:300])
    fig = Figure(figsize=(6.4, 8.4), layout="constrained")
    top, mid, bottom = fig.subplots(3, 1, sharex=True)
    for i, (v, label) in enumerate(zip(responses, labels, strict=True)):
        top.plot(x / MM, _db(v), color=PALETTE[i % len(PALETTE)], label=label)
    peak = max(float(np.nanmax(_db(v))) for v in responses)
    top.set_ylim(peak + floor_db, peak + 5)
    top.set_ylabel("BM velocity / stapes velocity (dB)")
    if not isinstance(k_label, str):
        raise TypeError(f"k_label must be a string, got {k_label!r}")
    mid.semilogy(x_waves / MM, k.real / 1e3, color=PALETTE[0], label=k_label)
    for i, mark in enumerate(marks or []):
        if not isinstance(mark, list | tuple) or len(mark) != 3 or not isinstance(mark[2], str):
            raise TypeError(f"marks[{i}] must be a triple (x, k, label), got {mark!r}"[:300])
        xm = _positions(f"marks[{i}] x", mark[0])
        km = _curve(f"marks[{i}] k", mark[1], len(xm))
        mid.semilogy(xm / MM, km.real / 1e3, "os^v"[i % 4], ms=max(8 - 3 * i, 3), mfc="none",
                     color=PALETTE[(i + 1) % len(PALETTE)], label=mark[2])
    mid.set_ylabel("Re k (1/mm)")
    for i, (v, label) in enumerate(zip(contributions, contribution_labels, strict=True)):
        bottom.plot(x_waves / MM, _db(v), color=PALETTE[i % len(PALETTE)],
                    lw=2 if i == 0 else 1.2, label=label)
    bottom.set_ylim(peak + floor_db, peak + 5)
    bottom.set_ylabel("contribution (dB)")
    bottom.set_xlabel("x (mm)")
    for ax in (top, mid, bottom):
        if place is not None:
            ax.axvline(check_real("place", place) / MM, color="0.4", ls=":", lw=1)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    return fig


def propagation_counts(*propagations) -> Figure:
    """How many waves propagate together along x, one panel per frequency.

    ``propagations``: :class:`cochlea.paper.predictions.Propagation` results at the same frequencies
    and positions; one step line per ratio ``e = D_x / D_y`` of each, and a dashed line at
    each frequency's characteristic place.

    Examples
    --------
    >>> from cochlea import BoxModel, predictions
    >>> p = predictions.propagating_counts(BoxModel(), [1e3, 2e3], [0.0], [5e-3, 30e-3])
    >>> len(propagation_counts(p).axes)
    2
    """
    from ..predictions import Propagation

    if not propagations:
        raise TypeError("propagation_counts needs at least one Propagation")
    ps = [check_instance(f"propagations[{i}]", p, Propagation)
          for i, p in enumerate(propagations)]
    first = ps[0]
    for i, p in enumerate(ps[1:], 1):
        if not (np.array_equal(p.frequencies, first.frequencies)
                and np.array_equal(p.x, first.x)):
            raise ValueError(f"propagations[{i}] has other frequencies or positions than "
                             "propagations[0]")
    lines = [(e, p.counts[:, j]) for p in ps for j, e in enumerate(p.ratios)]
    nf = len(first.frequencies)
    fig = Figure(figsize=(6.4, 1.2 + 1.4 * nf), layout="constrained")
    axes = fig.subplots(nf, 1, sharex=True, squeeze=False)[:, 0]
    top = max(max(int(p.counts.max()) for p in ps), 1)
    for i, (ax, f, place) in enumerate(zip(axes, first.frequencies, first.places,
                                           strict=True)):
        for j, (e, n) in enumerate(lines):
            ax.step(first.x * 1e3, n[i] + 0.06 * (j - (len(lines) - 1) / 2), where="mid",
                    color=PALETTE[j % len(PALETTE)], lw=1.6,
                    label="locally reacting" if e == 0 else f"e = {e:g}")
        ax.axvline(place * 1e3, color="0.4", ls="--", lw=1)
        ax.text(place * 1e3, top + 0.3, " characteristic place", fontsize=8, va="center",
                color="0.3")
        ax.set_ylim(-0.3, top + 0.6)
        ax.set_yticks(range(top + 1))
        ax.set_ylabel("waves")
        ax.set_title(f"{f / 1e3:g} kHz", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("x (mm)")
    return fig


def sweep_scaling(workers, wall, parts, had=None) -> Figure:
    """A sweep's wall time and speed-up against the number of workers, with its cost model.

    ``workers``: worker counts (integers >= 1, increasing); ``wall``: the measured wall time
    on each, s (> 0); ``parts``: a mapping from each term of the cost model (e.g.
    "start-up", "per-task cost", "solves", "serial") to its time on each worker count, s
    (>= 0), drawn as stacked bars whose height is the model's prediction. Left: the times,
    with the ideal ``T(1) / N`` dashed; right: the speed-up ``T(1) / T(N)`` measured and
    predicted (as :meth:`cochlea.studies.parallel_scaling.Scaling.parts` gives them). ``had``,
    optional: the model's times on the cores the workers actually had, s, one per worker count
    (crosses).

    Examples
    --------
    >>> fig = sweep_scaling([1, 2], [4.0, 2.3], {"solves": [3.8, 1.9], "start-up": [0.1, 0.2]})
    >>> [len(ax.patches) for ax in fig.axes], len(fig.axes[1].lines)
    ([4, 0], 3)
    """
    workers = check_array("workers", workers, ndim=1)
    if len(workers) == 0 or np.any(workers < 1) or np.any(workers != np.round(workers)) \
            or np.any(np.diff(workers) <= 0):
        raise ValueError(f"workers must be increasing integers >= 1, got {workers.tolist()}")
    wall = check_array("wall", wall, (len(workers),))
    if np.any(wall <= 0):
        raise ValueError(f"wall must be > 0 s, got {wall.tolist()}")
    if not isinstance(parts, dict) or not parts:
        raise TypeError(f"parts must be a non-empty dict of name -> times, got {parts!r}"[:300])
    terms = {}
    for name, t in parts.items():
        if not isinstance(name, str):
            raise TypeError(f"parts' names must be strings, got {name!r}")
        terms[name] = t = check_array(f"parts[{name!r}]", t, (len(workers),))
        if np.any(t < 0):
            raise ValueError(f"parts[{name!r}] must be >= 0 s, got {t.tolist()}")
    model = np.sum(list(terms.values()), axis=0)
    if had is not None:
        had = check_array("had", had, (len(workers),))
        if np.any(had <= 0):
            raise ValueError(f"had must be > 0 s, got {had.tolist()}")
    fig = Figure(figsize=(8, 4.4), layout="constrained")
    ax, sp = fig.subplots(1, 2)
    pos = np.arange(len(workers))
    bottom = np.zeros(len(workers))
    for i, (name, t) in enumerate(terms.items()):
        ax.bar(pos, t, 0.5, bottom=bottom, color=PALETTE[(i + 1) % len(PALETTE)],
               label=f"model, a core each: {name}")
        bottom = bottom + t
    ax.plot(pos, wall, "o", color=PALETTE[0], ms=8, label="measured")
    if had is not None:
        ax.plot(pos, had, "x", color=PALETTE[4], ms=10, mew=2,
                label="model, on the cores had")
    ax.plot(pos, wall[0] * workers[0] / workers, "--", color=PALETTE[0], lw=1,
            label="ideal $T(1)/N$")
    ax.set_xticks(pos, [str(int(n)) for n in workers])
    ax.set_xlabel("workers $N$")
    ax.set_ylabel("wall time (s), start-up included")
    ax.set_xlim(-0.6, len(workers) - 0.4)
    # below both panels: nothing of the data hidden
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=3,
               fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    sp.plot(workers, wall[0] / wall, "o-", color=PALETTE[0], label="measured")
    sp.plot(workers, model[0] / model, "s--", color=PALETTE[5], label="cost model")
    if had is not None:
        sp.plot(workers, had[0] / had, "x-.", color=PALETTE[4], ms=8, mew=2,
                label="model, on the cores had")
    sp.plot(workers, workers / workers[0], ":", color=PALETTE[0], lw=1, label="ideal")
    sp.set_xticks(workers)
    sp.set_xlabel("workers $N$")
    sp.set_ylabel("speed-up $T(1)/T(N)$")
    sp.legend(fontsize=7)
    sp.grid(alpha=0.3)
    return fig
