"""Pictures of the field where a reader would rather look than read: the travelling wave of
one frequency over one cycle, the click's response in time (both animations, matplotlib
``FuncAnimation`` objects that :func:`to_html` turns into a page's player of its own,
nothing from the web), and the box in 3D with its pressure field and the BM.
"""

from __future__ import annotations

import base64
import io

import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ...base.validation import check_array, check_integer, check_real
from .style import MM, WIDTH, _curve, _positions, finish, new_figure, reference_style, wave_style

__all__ = ["Movie", "travelling_wave", "click_movie", "box_field_3d", "to_html"]


class Movie(FuncAnimation):
    """A matplotlib ``FuncAnimation`` that also keeps what its frames need to be blitted.

    It plays in a window or saves as a video as any ``FuncAnimation`` does; :func:`to_html`
    draws its frames by blitting, for a page.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    draw_frame : callable
        ``draw_frame(k)`` sets the artists of frame ``k`` (``0 <= k < frame_count``).
    frame_count : int
    frame_interval : float
        ms between frames when played.
    changing : sequence of matplotlib.artist.Artist
        Those ``draw_frame`` changes, and those drawn over them, in drawing order: each
        frame is the figure's other parts, drawn once, with these drawn again on top.
    """

    def __init__(self, fig, draw_frame, frame_count: int, frame_interval: float, changing):
        self.figure, self.draw_frame, self.frame_count = fig, draw_frame, frame_count
        self.frame_interval, self.changing = frame_interval, tuple(changing)
        super().__init__(fig, draw_frame, frames=frame_count, interval=frame_interval,
                         blit=False)


def _movie_axes(ax, xm, xlabel: str, ylabel: str, legend: str):
    """A movie's axes along ``xm`` (mm), values scaled to +-1, and the figure finished; its
    (empty) title, which each frame sets."""
    ax.set_xlim(xm[0], xm[-1])
    ax.set_ylim(-1.08, 1.08)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc=legend, fontsize=8.5)
    ax.grid(alpha=0.3)
    title = ax.set_title("", loc="left", fontsize=10)
    finish(ax.figure)
    return title


def travelling_wave(v, frequency, x, *, frames: int = 16) -> Movie:
    """The BM velocity ``Re(v(x) e^{i omega t})`` along the cochlea over one cycle, between
    its envelope ``±|v|``: ``frames`` pictures at equal steps of phase.

    ``v`` (complex, m/s per m/s of stapes velocity) and ``x`` (m): one value per position;
    ``frequency`` (Hz, > 0) names the cycle; ``frames`` >= 2.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 50)
    >>> html = to_html(travelling_wave(np.exp(-1j * 300 * x), 1000.0, x, frames=4), dpi=10)
    >>> html.count("data:image/png;base64")               # one picture per frame
    4
    """
    x = _positions("x", x)
    v = _curve("v", v, len(x))
    check_real("frequency", frequency, 0.0, open_low=True)
    frames = check_integer("frames", frames, 2)
    fig = new_figure(2.8)
    ax = fig.subplots()
    xm = x / MM
    env = np.abs(v)
    scale = env.max() if env.max() > 0 else 1.0
    ax.fill_between(xm, -env / scale, env / scale, color="0.85", lw=0, label="envelope $|v|$")
    (line,) = ax.plot(xm, v.real / scale, label=r"Re $v_\mathrm{BM}$", **wave_style(1))
    title = _movie_axes(ax, xm, "$x$ (mm)", "BM velocity / its peak", "upper left")

    def draw(k):
        phase = 2 * np.pi * k / frames
        line.set_ydata((v * np.exp(1j * phase)).real / scale)
        title.set_text(f"{frequency / 1e3:g} kHz, $t$ = {k}/{frames} of a period")
        return line, title

    draw(0)
    _freeze_layout(fig)
    return Movie(fig, draw, frames, 80, (line, title, ax.get_legend()))


def click_movie(time, x, v, *, frames: int = 24) -> Movie:
    """The BM velocity along the cochlea after a click, ``frames`` pictures in time.

    ``time`` (s, increasing) ``(N,)``; ``x`` (m) ``(P,)``; ``v`` ``(P, N)`` real, the
    velocity at each place and time, drawn scaled to the largest; ``frames`` >= 2, taken at
    equal steps over ``time``.

    Examples
    --------
    >>> t, x = np.linspace(0, 5e-3, 50), np.linspace(0.001, 0.03, 20)
    >>> anim = click_movie(t, x, np.sin(6e3 * t[None, :] - 300 * x[:, None]), frames=5)
    >>> to_html(anim, dpi=10).count("data:image/png;base64")
    5
    """
    x = _positions("x", x)
    time = _positions("time", time)
    if len(time) < 2 or np.any(np.diff(time) <= 0):
        raise ValueError("time must hold at least two increasing values, s")
    v = check_array("v", v, (len(x), len(time)))
    frames = check_integer("frames", frames, 2)
    steps = np.linspace(0, len(time) - 1, frames).round().astype(int)
    scale = np.abs(v).max() if np.abs(v).max() > 0 else 1.0
    fig = new_figure(2.8)
    ax = fig.subplots()
    xm = x / MM
    ax.plot(xm, np.abs(v).max(axis=1) / scale, label="largest at the place",
            **reference_style("1d"))
    (line,) = ax.plot(xm, v[:, 0] / scale, label="BM velocity", **wave_style(1))
    title = _movie_axes(ax, xm, "position from the stapes (mm)", "BM velocity / its largest",
                        "upper right")

    def draw(k):
        n = steps[k]
        line.set_ydata(v[:, n] / scale)
        title.set_text(f"$t$ = {time[n] / 1e-3:.2f} ms after the click")
        return line, title

    draw(0)
    _freeze_layout(fig)
    return Movie(fig, draw, frames, 100, (line, title, ax.get_legend()))


def _freeze_layout(fig: Figure) -> None:
    """Lay ``fig`` out once and keep it: a layout engine would redo it for every frame."""
    fig.draw_without_rendering()
    fig.set_layout_engine("none")


def to_html(animation: Movie, *, dpi: int = 96) -> str:
    """The animation as one block of HTML: its frames as embedded PNGs and a small player
    (first, previous, play, pause, next, last, and a slider; it loops), its script
    included, nothing loaded from the web. ``dpi``: the frames' resolution; at the
    default, 96, a figure of the book's width is shown at its own size, its fonts as set.

    The figure's fixed parts are drawn once and each frame draws only
    ``animation.changing`` over them (blitting): 24 frames in 0.7 s instead of 3.6 s for a
    full drawing of each.

    Examples
    --------
    >>> x = np.linspace(0.0, 35e-3, 20)
    >>> html = to_html(travelling_wave(np.exp(-1j * 300 * x), 1000.0, x, frames=2), dpi=20)
    >>> "<script" in html and "data:image/png;base64" in html and "http" not in html
    True
    """
    if not isinstance(animation, Movie):
        raise TypeError(f"animation must be a cochlea.plotting.Movie (travelling_wave, "
                        f"click_movie), got {animation!r}"[:300])
    dpi = check_integer("dpi", dpi, 10)
    frames = [f"data:image/png;base64,{base64.b64encode(png).decode('ascii')}"
              for png in _blitted_frames(animation, dpi)]
    buttons = "".join(f'<button type="button" title="{t}">{s}</button>' for t, s in _BUTTONS)
    return ('<div class="animation">'
            f'<img alt="an animation, {len(frames)} frames" style="max-width:100%">'
            f'<div><input type="range" min="0" max="{len(frames) - 1}" value="0" '
            f'aria-label="frame" style="width:60%"></div><div>{buttons}</div>'
            f"<script>(function () {{\n"
            "const root = document.currentScript.parentElement;\n"
            f"const frames = [{','.join(repr(f) for f in frames)}];\n"
            f"{_PLAYER % {'interval': float(animation.frame_interval)}}"
            f"}})();</script></div>")


def _blitted_frames(movie: Movie, dpi: int) -> list[bytes]:
    """Every frame of ``movie`` as PNG bytes at ``dpi``; the figure left as it was."""
    from PIL import Image

    fig = movie.figure
    old_canvas, old_dpi = fig.canvas, fig.dpi
    animated = [a.get_animated() for a in movie.changing]
    try:
        fig.set_dpi(dpi)
        canvas = FigureCanvasAgg(fig)
        for a in movie.changing:
            a.set_animated(True)             # left out of the full drawing below
        canvas.draw()
        fixed = canvas.copy_from_bbox(fig.bbox)
        out = []
        for k in range(movie.frame_count):
            canvas.restore_region(fixed)
            movie.draw_frame(k)
            for a in movie.changing:
                fig.draw_artist(a)
            buf = io.BytesIO()
            Image.fromarray(np.asarray(canvas.buffer_rgba())).save(buf, format="png")
            out.append(buf.getvalue())
        movie.draw_frame(0)
        return out
    finally:
        for a, was in zip(movie.changing, animated, strict=True):
            a.set_animated(was)
        fig.set_dpi(old_dpi)
        fig.set_canvas(old_canvas)


#: The player's buttons: their titles, which the script acts on, and symbols every font has.
_BUTTONS = (("First frame", "|\u25c0\u25c0"), ("Previous frame", "|\u25c0"),
            ("Play", "\u25b6"), ("Pause", "\u275a\u275a"), ("Next frame", "\u25b6|"),
            ("Last frame", "\u25b6\u25b6|"))

#: The player's script (``root``: its block, ``frames``: the frames' data URIs).
_PLAYER = """const img = root.querySelector("img"), slider = root.querySelector("input");
let timer = null;
function show(i) {
  i = ((i %% frames.length) + frames.length) %% frames.length;
  slider.value = i;
  img.src = frames[i];
}
function stop() { if (timer !== null) { clearInterval(timer); timer = null; } }
const act = {
  "First frame": () => { stop(); show(0); },
  "Previous frame": () => { stop(); show(Number(slider.value) - 1); },
  "Play": () => {
    stop();
    timer = setInterval(() => show(Number(slider.value) + 1), %(interval)g);
  },
  "Pause": stop,
  "Next frame": () => { stop(); show(Number(slider.value) + 1); },
  "Last frame": () => { stop(); show(frames.length - 1); },
};
for (const b of root.querySelectorAll("button")) b.addEventListener("click", act[b.title]);
slider.addEventListener("input", () => { stop(); show(Number(slider.value)); });
show(0);
"""


def box_field_3d(result, *, scale: float = 0.8, cmap: str = "RdBu_r") -> Figure:
    """The box in 3D at one frequency: the pressure ``Re p`` on the partition's plane and
    on the far wall of the upper chamber, and the BM displaced by ``Re`` of its velocity.

    ``result``: an :class:`~cochlea.solvers.fe.FEResult` (``cochlea.fe.solve``); the BM's
    velocity across its width is drawn raised by ``scale`` (a fraction of the chamber's
    height at its largest); ``cmap``: a matplotlib colour map for the pressure, normalised
    to its largest magnitude. The x axis is drawn shortened (the box is 35 times longer than
    wide).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> res = fe.solve(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> fig = box_field_3d(res)
    >>> fig.axes[0].name, len(fig.axes)                   # the 3D axes and the colour bar
    ('3d', 2)
    """
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    from ...solvers.fe import FEResult
    from ...studies.fields import bm_velocity_across

    if not isinstance(result, FEResult):
        raise TypeError(f"result must be the FEResult of cochlea.fe.solve, got {result!r}"[:300])
    check_real("scale", scale, 0.0, open_low=True)
    seg = result.segments
    model, mesh = seg.model, seg.mesh
    xn, yn, zn = mesh.x_nodes(model) / MM, mesh.y_nodes(model) / MM, mesh.z_nodes(model) / MM
    p = np.asarray(result.pressure).reshape(mesh.nx + 1, mesh.ny + 1, mesh.nz + 1)
    p = p * np.exp(-1j * np.angle(p.ravel()[np.abs(p).argmax()]))
    norm = Normalize(-1.0, 1.0)
    colours = colormaps[cmap]
    big = np.abs(p).max()
    step = max(1, mesh.nx // 128)          # at most ~128 strips along x: a light picture
    fig = new_figure(4.2, width=WIDTH, layout=None)
    ax = fig.add_axes([-0.02, 0.0, 0.8, 0.93], projection="3d")
    xs = xn[::step]
    # the partition's plane z = 0 beside the BM (y >= B), and the far wall y = W
    beside = yn >= model.bm_width / MM - 1e-12
    X, Y = np.meshgrid(xs, yn[beside], indexing="ij")
    floor = p[::step, beside, 0].real / big
    ax.plot_surface(X, Y, np.zeros_like(X), facecolors=colours(norm(floor)), shade=False,
                    rstride=1, cstride=1, linewidth=0, antialiased=False)
    X, Z = np.meshgrid(xs, zn, indexing="ij")
    wall = p[::step, -1, :].real / big
    ax.plot_surface(X, np.full_like(X, yn[-1]), Z, facecolors=colours(norm(wall)),
                    shade=False, rstride=1, cstride=1, linewidth=0, antialiased=False)
    # the BM: its velocity across the width, raised above the plane
    y_bm, v = bm_velocity_across(result)
    lift = v.real / np.abs(v).max() * scale * model.height / MM
    xc = seg.x / MM
    X, Y = np.meshgrid(xc[::step], y_bm / MM, indexing="ij")
    ax.plot_surface(X, Y, lift[::step], color="#E69F00", shade=True, rstride=1, cstride=1,
                    linewidth=0, antialiased=False)
    ax.plot(xc, np.full_like(xc, y_bm[len(y_bm) // 2] / MM), lift[:, len(y_bm) // 2],
            color="#8a5a00", lw=0.8)               # the BM's centre line
    # the box's edges
    L, W, H = xn[-1], yn[-1], zn[-1]
    for (a, b) in [((0, 0, 0), (L, 0, 0)), ((0, W, 0), (L, W, 0)), ((0, 0, H), (L, 0, H)),
                   ((0, W, H), (L, W, H)), ((0, 0, 0), (0, W, 0)), ((0, 0, 0), (0, 0, H)),
                   ((0, W, 0), (0, W, H)), ((0, 0, H), (0, W, H)), ((L, 0, 0), (L, W, 0)),
                   ((L, 0, 0), (L, 0, H)), ((L, W, 0), (L, W, H)), ((L, 0, H), (L, W, H))]:
        ax.plot(*zip(a, b, strict=True), color="0.3", lw=0.6)
    ax.set_box_aspect((4.0, 1.0, 1.1), zoom=1.3)
    ax.view_init(elev=30, azim=-58)
    ax.set_xlabel("$x$ (mm)", labelpad=12)
    ax.set_ylabel("$y$ (mm)", labelpad=2)
    ax.set_zlabel("$z$ (mm)", labelpad=-1)
    ax.set_yticks([0, round(W, 1)])
    ax.set_zticks([0, round(H, 1)])
    fig.text(0.02, 0.96, f"{result.frequency / 1e3:g} kHz: Re $p$ on the partition's plane "
             "and the far wall; the BM (orange) raised by Re $v$", fontsize=9.5, va="top")
    from matplotlib.cm import ScalarMappable

    bar = fig.add_axes([0.85, 0.2, 0.02, 0.6])
    fig.colorbar(ScalarMappable(norm, colours), cax=bar, label="Re $p$ / its largest")
    return finish(fig)
