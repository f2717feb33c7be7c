"""The BM's dynamics as one pluggable part: passive (Table 1) or active, locally reacting.

A partition gives the two things the rest of the package asks of the BM:

* its point impedance ``Z_BM(x, w)`` per area (Pa s/m), for the dispersion relation
  (Eqs. 5-10), the 1D model and the state-space model;
* the complex stiffness per area ``kappa(x, w)`` (Pa/m) of the FE/SAFE plate, whose slices
  are calibrated so that under a uniform pressure they are as compliant as their x-uniform
  radial beam of stiffness ``s(x)`` (Eq. 12): the plate's complex bending stiffness is
  ``kappa(x, w) / kappa_s`` (:func:`cochlea.discretisation.segments.radial_stiffness`).

``BoxModel.partition`` selects one (``None``, the default, is :class:`Passive`: every
existing result unchanged). The two damping laws of the paper are kept as they are:
Eq. (13) is a *viscous* resistance ``r(x) = 2 zeta_0 m_s w_B exp(-x/l)`` in ``Z_BM``, while
the FE plate (Sec. III a) has a *hysteretic* (structural) complex stiffness
``s(x)(1 + 2 i zeta_0)``; the two dissipate the same power at the local natural frequency
``w = w_n(x)`` and differ off it (the plate's ``s 2 zeta_0 / w`` against ``r``).

The active model is Zweig's (1991) delayed-stiffness impedance,

    Z_BM = i w m + r + (s / (i w)) (1 + g rho_Z exp(-i w tau(x))),
    tau(x) = 2 pi mu / w_n(x),

with Zweig's ``rho_Z = 0.1416`` and ``mu = 1.742`` (a delay of ``mu`` periods of the local
natural frequency ``w_n(x) = sqrt(s / m_s) = w_B exp(-x/l)``, Eq. 11), a gain ``g >= 0`` and
the passive resistance ``r`` of Eq. (13) in place of Zweig's negative damping, so that
``g = 0`` is the paper's passive BM. Because ``tau`` scales with ``1 / w_n(x)``, ``Z_BM``
depends on ``x`` and ``w`` only through ``w / w_n(x)`` (times the exponential scale of
Eqs. 12, 13): the map's translation symmetry holds. On the plate the same active term
``s g rho_Z exp(-i w tau)`` is added to the hysteretic ``s (1 + 2 i zeta_0)``.

Examples
--------
>>> import numpy as np
>>> from cochlea import BoxModel, partition
>>> m = BoxModel()
>>> z0 = partition.bm_impedance(m, 1000.0, [10e-3])
>>> bool(np.allclose(z0, m.bm_impedance(1000.0, [10e-3])))        # the default is passive
True
>>> za = partition.bm_impedance(m.replace(partition=partition.Zweig(gain=0.1)), 1e3, [10e-3])
>>> bool(za.real[0] != z0.real[0])
True
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..base.validation import check_frequency, check_instance, check_real
from .parameters import BoxModel

__all__ = ["Partition", "Passive", "Zweig", "UnstableWarning", "partition_of", "bm_impedance",
           "plate_stiffness", "ZWEIG_RHO", "ZWEIG_MU"]

# The two values below are Zweig's (1991) as commonly quoted; they were not checked against
# the original paper here (no copy was reachable when this was written).
#: Zweig's (1991) strength of the delayed stiffness feedback, dimensionless.
ZWEIG_RHO = 0.1416
#: Zweig's (1991) delay in periods of the local natural frequency, dimensionless.
ZWEIG_MU = 1.742


class UnstableWarning(UserWarning):
    """A frequency-domain answer was asked of an active partition outside its stable range.

    Examples
    --------
    >>> issubclass(UnstableWarning, UserWarning)
    True
    """


class Partition:
    """Base of the BM models: the point impedance and the plate's complex stiffness.

    Subclasses are frozen dataclasses implementing :meth:`impedance` and
    :meth:`plate_stiffness`; :meth:`check_stable` warns when a frequency-domain answer of
    the model would describe a system that is unstable in time.
    """

    #: True for a partition that can put power into the wave.
    active = False

    def impedance(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """Point impedance ``Z_BM(x, w)`` per area, Pa s/m (Eq. 10 and its extensions)."""
        raise NotImplementedError

    def plate_stiffness(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """Complex stiffness per area of the FE/SAFE plate's radial mode, Pa/m."""
        raise NotImplementedError

    def check_stable(self, model: BoxModel) -> None:
        """Warn (:class:`UnstableWarning`) if the model may be unstable in time."""


def _passive_impedance(model: BoxModel, frequency: float, x) -> np.ndarray:
    omega = 2 * math.pi * check_frequency(frequency)
    return (1j * omega * model.bm_mass + model.stiffness(x) / (1j * omega)
            + model.damping(x))


@dataclass(frozen=True)
class Passive(Partition):
    """The paper's passive, locally reacting BM (Table 1).

    ``Z_BM = i w m_0 + s(x) / (i w) + r(x)`` (Eqs. 10, 12, 13, viscous) and the plate's
    hysteretic ``s(x) (1 + 2 i zeta_0)`` (Sec. III a).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = BoxModel()
    >>> bool(np.allclose(Passive().impedance(m, 1e3, [0.0]), m.bm_impedance(1e3, [0.0])))
    True
    """

    def impedance(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """``i w m_0 + s/(i w) + r``, Pa s/m (Eq. 10); ``x`` in m, ``frequency`` in Hz."""
        return _passive_impedance(check_instance("model", model, BoxModel), frequency, x)

    def plate_stiffness(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """``s(x) (1 + 2 i zeta_0)``, Pa/m (Eq. 12 with the plate's hysteretic damping)."""
        check_instance("model", model, BoxModel)
        check_frequency(frequency)
        return model.stiffness(x) * (1 + 2j * model.damping_ratio)


@dataclass(frozen=True)
class Zweig(Partition):
    """Zweig's (1991) active, locally reacting BM: a delayed stiffness feedback.

    ``Z_BM = i w m + r + (s/(i w)) (1 + gain rho exp(-i w tau))``, ``tau = 2 pi mu / w_n(x)``
    (module docstring). ``gain = 0`` is the passive BM.

    Parameters
    ----------
    gain : float
        Feedback gain ``g``, dimensionless, finite and ``>= 0`` (1: Zweig's strength).
    rho : float
        Zweig's feedback strength ``rho_Z`` (0.1416), dimensionless, > 0.
    mu : float
        The delay in periods of the local natural frequency (1.742), dimensionless, > 0.

    Examples
    --------
    >>> Zweig(gain=0.1).gain
    0.1
    >>> Zweig(gain=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: gain must be >= 0.0, got -1.0
    """

    gain: float = 1.0
    rho: float = ZWEIG_RHO
    mu: float = ZWEIG_MU

    active = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "gain", check_real("gain", self.gain, 0.0))
        object.__setattr__(self, "rho", check_real("rho", self.rho, 0.0, open_low=True))
        object.__setattr__(self, "mu", check_real("mu", self.mu, 0.0, open_low=True))

    def delay(self, model: BoxModel, x) -> np.ndarray:
        """The feedback delay ``tau(x) = 2 pi mu / w_n(x)``, s; ``w_n = sqrt(s / m_s)`` (Eq. 11).

        Examples
        --------
        >>> from cochlea import BoxModel
        >>> m = BoxModel()
        >>> round(float(Zweig().delay(m, 0.0)) * m.omega_base / (2 * math.pi), 3)  # periods
        1.742
        """
        check_instance("model", model, BoxModel)
        w_n = np.sqrt(model.stiffness(x) / model.effective_stiffness_mass)
        return 2 * math.pi * self.mu / w_n

    def active_stiffness(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """The feedback's stiffness per area ``s g rho exp(-i w tau)``, Pa/m.

        Examples
        --------
        >>> from cochlea import BoxModel
        >>> bool(np.all(Zweig(gain=0.0).active_stiffness(BoxModel(), 1e3, [0.0, 1e-2]) == 0))
        True
        """
        omega = 2 * math.pi * check_frequency(frequency)
        return (model.stiffness(x) * self.gain * self.rho
                * np.exp(-1j * omega * self.delay(model, x)))

    def low_frequency_bound(self, model: BoxModel) -> float:
        """The largest gain with ``Re Z_BM >= 0`` at every frequency: ``2 zeta_0/(2 pi mu rho)``.

        The delayed stiffness adds the resistance ``-(s g rho / w) sin(w tau)`` to ``r``;
        since ``|sin u| <= u`` it is at most ``s g rho tau`` (its value as ``w -> 0``), and
        with Eqs. (12), (13) both ``r`` and ``s tau`` scale as ``m_s w_n(x)``, so the bound is
        the same at every place. Up to it the BM is passive at every place and frequency,
        hence stable in any box (the fluid is lossless); just above it the longest waves,
        which oscillate far below ``w_n``, are negatively damped: in a uniform cochlea of
        unbounded length that is unstable. A finite box's longest wave is shorter, so the box
        can be stable a little above the bound (:func:`cochlea.extensions.statespace.stable_gain`).
        It uses the viscous ``r`` of Eq. (13); the FE plate's hysteretic damping
        ``2 zeta_0 s / w`` keeps the plate passive up to ``2 zeta_0 / rho`` instead.

        Examples
        --------
        >>> from cochlea import BoxModel
        >>> round(Zweig().low_frequency_bound(BoxModel()), 3)
        0.129
        """
        check_instance("model", model, BoxModel)
        return 2 * model.damping_ratio / (2 * math.pi * self.mu * self.rho)

    def check_stable(self, model: BoxModel) -> None:
        """Warn (:class:`UnstableWarning`) if ``gain`` exceeds :meth:`low_frequency_bound`.

        A warning, not an error: the bound is sufficient for stability but not necessary in
        a finite box, and a frequency-domain answer of an unstable model is still the
        (formal) response to a tone switched on at ``t = -inf`` that the book's analyses of
        the gain's effect use, clearly labelled.
        """
        bound = self.low_frequency_bound(model)
        if self.gain > bound:
            warnings.warn(
                f"Zweig partition with gain {self.gain:g} > {bound:.4g}: its BM resistance is "
                f"negative at low frequencies, so the model is unstable in a long enough "
                f"cochlea (stable range: 0 <= gain <= {bound:.4g} in any box, the passive "
                f"range; the 1D box's own limit, a little higher, is "
                f"cochlea.statespace.stable_gain(model)); this frequency-domain answer may "
                "not be a steady state", UnstableWarning, stacklevel=4)

    def impedance(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """``i w m + r + (s/(i w))(1 + g rho exp(-i w tau))``, Pa s/m; ``x`` m, Hz."""
        check_instance("model", model, BoxModel)
        self.check_stable(model)
        omega = 2 * math.pi * check_frequency(frequency)
        return (_passive_impedance(model, frequency, x)
                + self.active_stiffness(model, frequency, x) / (1j * omega))

    def plate_stiffness(self, model: BoxModel, frequency: float, x) -> np.ndarray:
        """``s (1 + 2 i zeta_0) + s g rho exp(-i w tau)``, Pa/m."""
        check_instance("model", model, BoxModel)
        self.check_stable(model)
        return (Passive().plate_stiffness(model, frequency, x)
                + self.active_stiffness(model, frequency, x))


def partition_of(model: BoxModel) -> Partition:
    """The partition of ``model``: ``model.partition``, or :class:`~cochlea.model.partition.Passive`
    for ``None``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> partition_of(BoxModel())
    Passive()
    """
    check_instance("model", model, BoxModel)
    return Passive() if model.partition is None else model.partition


def bm_impedance(model: BoxModel, frequency: float, x) -> np.ndarray:
    """``Z_BM(x, w)`` of the model's partition, Pa s/m; ``x`` in m, ``frequency`` in Hz.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> bm_impedance(BoxModel(), 1e3, [0.0, 1e-2]).shape
    (2,)
    """
    return partition_of(model).impedance(model, frequency, x)


def plate_stiffness(model: BoxModel, frequency: float, x) -> np.ndarray:
    """The FE/SAFE plate's complex stiffness per area of the model's partition, Pa/m.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = BoxModel()
    >>> bool(np.allclose(plate_stiffness(m, 1e3, [0.0]), m.stiffness([0.0]) * (1 + 0.2j)))
    True
    """
    return partition_of(model).plate_stiffness(model, frequency, x)
