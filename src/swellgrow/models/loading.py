"""Loadings on the body's surface, shared by every model: ``P_b/G`` as a function of ``t, J``.

A loading is one object with

* ``pressure(t, J)``: the pressure ``P_b/G`` on the surface at time ``t`` (units of
  ``tau_g``) and body volume ratio ``J`` (``Jbar = r_N^3`` of the spherical model);
  complex-safe in ``J``, since the spherical Jacobian is taken by complex steps;
* ``pressure_ln(ln_J)``: the same from ``ln J`` (the uniform model works in logarithms,
  where ``J`` itself may overflow long before any output does);
* its events: ``pending_events()``, those that may still happen, each an
  :class:`swellgrow.numerics.events.Event` of ``(t, J)`` (a confining shell's contact,
  ``J - Jc``, and its burst at a prescribed time, ``t - t_burst``), which the model
  locates between its steps with :func:`swellgrow.numerics.events.find_crossings`
  and reports back with ``record_event(name, t)``; ``events()``, their times so far;
* the state a checkpoint must store to continue a run (``state()`` / ``restore()``).

:func:`build_loading` turns a scenario's ``LoadingSpec`` into one: a constant
pressure (``pressure_over_G``, or ``pressure_over_Ph`` as a fraction of the model's
homeostatic pressure ``P_h``), a piecewise linear pressure history, or a confining
Mooney-Rivlin shell (eq:Tb_shell) with contact (eq:lama_confine) and a burst.
Adding a loading: a class here with these methods and attributes (those of
:class:`Loading`) and one branch in :func:`build_loading`.
"""

from __future__ import annotations

import math
from typing import Any, Protocol, runtime_checkable

import numpy as np

from swellgrow.numerics.events import Event
from swellgrow.physics import confinement

__all__ = [
    "ConstantPressure",
    "Loading",
    "PressureHistory",
    "ShellLoading",
    "build_loading",
]


@runtime_checkable
class Loading(Protocol):
    """What a model needs of a loading (see the module docstring)."""

    #: the confining shell's spec (``None`` for a prescribed pressure)
    shell: Any
    #: the shell is rigid to double precision (uniform model only)
    rigid: bool
    #: whether the shell has burst (always ``False`` for a prescribed pressure)
    burst: bool
    #: the shell's burst time and the time of first contact (``None``: not set, not yet)
    burst_time: float | None
    contact_time: float | None
    #: the shell's contact volume ``J_c`` and its logarithm (``inf``: out of reach)
    Jc: float
    ln_jc: float
    #: ``P_b/G`` of a constant pressure (``None``: the pressure varies)
    constant: float | None

    def set_contact_volume(self, J0: float) -> None:
        """Place the shell for the initial body volume ``J0`` (nothing without a shell)."""
        ...

    def pending_events(self, log: bool = False) -> tuple[Event, ...]:
        """The events that may still happen, as functions of ``(t, J)`` (``(t, ln J)``: ``log``)."""
        ...

    def record_event(self, name: str, t: float) -> None:
        """Note that the event ``name`` of :meth:`pending_events` happened at ``t``."""
        ...

    def pressure(self, t: float, J: Any) -> Any:
        """``P_b/G`` at time ``t`` and body volume ratio ``J`` (complex-safe in ``J``)."""
        ...

    def pressure_ln(self, ln_j: np.ndarray) -> np.ndarray:
        """``P_b/G`` at ``ln J`` (real arrays)."""
        ...

    def events(self) -> dict[str, float | None]:
        """The times reported: ``contact_time`` so far (``None``: not yet), ``burst_time``
        the prescribed one (``None``: no burst)."""
        ...

    def state(self) -> dict[str, Any]:
        """What a checkpoint stores to restore this loading (plain values)."""
        ...

    def restore(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`state` of the same run."""
        ...


class _Prescribed:
    """A pressure prescribed as a function of time alone: no events, no state."""

    shell = None
    rigid = False
    burst = False
    burst_time: float | None = None
    contact_time: float | None = None
    Jc = math.inf
    ln_jc = math.inf
    constant: float | None = None

    def set_contact_volume(self, J0: float) -> None:
        return None

    def pending_events(self, log: bool = False) -> tuple[Event, ...]:
        return ()

    def record_event(self, name: str, t: float) -> None:
        raise ValueError(f"a prescribed pressure has no event {name!r}")

    def events(self) -> dict[str, float | None]:
        return {"burst_time": None, "contact_time": None}

    def state(self) -> dict[str, Any]:
        # the keys a shell stores, with its "nothing happened" values: one checkpoint layout
        return {"burst": False, "contact_time": None}

    def restore(self, state: dict[str, Any]) -> None:
        return None


class ConstantPressure(_Prescribed):
    """A constant pressure ``P_b/G = value`` (0: a free body)."""

    def __init__(self, value: float = 0.0) -> None:
        self.constant = float(value)

    def pressure(self, t: float, J: Any) -> Any:
        # + 0 J: the result has J's type and shape (complex inside the Jacobian)
        return self.constant + 0.0 * J

    def pressure_ln(self, ln_j: np.ndarray) -> np.ndarray:
        return np.full_like(ln_j, self.constant)


class PressureHistory(_Prescribed):
    """A pressure history ``P_b/G(t)``, linear between the given points, constant beyond."""

    def __init__(self, times: np.ndarray, values: np.ndarray) -> None:
        self.times = np.asarray(times, dtype=float)
        self.values = np.asarray(values, dtype=float)

    def pressure(self, t: float, J: Any) -> Any:
        return float(np.interp(t, self.times, self.values)) + 0.0 * J

    def pressure_ln(self, ln_j: np.ndarray) -> np.ndarray:  # pragma: no cover - not used
        raise NotImplementedError("a pressure history needs the time: use pressure(t, J)")


class ShellLoading:
    """A confining Mooney-Rivlin shell (eq:Tb_shell) of contact volume ``Jc``, which may burst.

    The shell exerts ``confinement_pressure(J/Jc)`` (zero out of contact, eq:lama_confine)
    until it bursts, nothing after.  ``Jc`` is ``Jc_over_J0 J0``, known once the initial
    state is: it is ``inf`` (out of reach) until :meth:`set_contact_volume`.  ``rigid``:
    the shell is so stiff that its pressure is not resolved as a function of ``J`` in
    double precision (the uniform model then holds the volume at ``Jc`` in contact).

    Events (:meth:`pending_events`): ``contact_time``, the first contact, a zero of the
    gap ``J - Jc`` (``ln J - ln Jc`` with ``log``) crossed upwards, terminal (the
    pressure has a kink there); ``burst_time``, a zero of ``t - burst_time`` at that
    prescribed time (``at``), terminal.  State: ``burst`` (whether it has burst) and
    ``contact_time`` (``None`` before contact), which :meth:`record_event` sets as the
    models locate the events.
    """

    constant: float | None = None

    def __init__(self, shell: Any, *, rigid: bool = False, burst: bool = False) -> None:
        self.shell = shell
        self.rigid = rigid
        self.burst = burst
        self.burst_time: float | None = shell.burst_time
        self.contact_time: float | None = None
        self.Jc = math.inf
        self.ln_jc = math.inf

    def set_contact_volume(self, J0: float) -> None:
        """Place the contact volume at ``Jc_over_J0 J0`` (``J0``: the initial body volume).

        A body that fills the shell at ``t = 0`` (``Jc <= J0``, i.e. ``Jc_over_J0 = 1``)
        is in contact from the start, unless the shell bursts then: contact at 0 is
        recorded (no step can see it cross).
        """
        self.Jc = self.shell.Jc_over_J0 * J0
        self.ln_jc = math.log(self.Jc)
        burst_later = self.burst_time is None or self.burst_time > 0
        if self.contact_time is None and not self.burst and burst_later and self.Jc <= J0:
            self.contact_time = 0.0

    def pressure(self, t: float, J: Any) -> Any:
        if self.burst:
            return 0.0 * J
        s = self.shell
        return confinement.confinement_pressure(J / self.Jc, s.Gc_over_G, s.B_over_A, s.n)

    def pressure_ln(self, ln_j: np.ndarray) -> np.ndarray:
        s = self.shell
        # J/Jc from logarithms: no overflow of J itself; inf only if J/Jc is not a double
        with np.errstate(over="ignore"):
            ratio = np.exp(ln_j - self.ln_jc)
        return confinement.confinement_pressure(ratio, s.Gc_over_G, s.B_over_A, s.n)

    def pending_events(self, log: bool = False) -> tuple[Event, ...]:
        out: list[Event] = []
        if self.contact_time is None and not self.burst and math.isfinite(self.Jc):
            if log:
                out.append(Event("contact_time", self._gap_ln, terminal=True))
            else:
                out.append(Event("contact_time", self._gap, terminal=True))
        if self.burst_time is not None and not self.burst:
            out.append(Event("burst_time", self._to_burst, terminal=True, at=self.burst_time))
        return tuple(out)

    def _gap(self, t: float, J: float) -> float:
        return J - self.Jc

    def _gap_ln(self, t: float, ln_j: float) -> float:
        return ln_j - self.ln_jc

    def _to_burst(self, t: float, J: float) -> float:
        return t - self.burst_time

    def record_event(self, name: str, t: float) -> None:
        if name == "contact_time":
            if self.contact_time is None:
                self.contact_time = float(t)
        elif name == "burst_time":
            self.burst = True
        else:
            raise ValueError(f"a shell has no event {name!r}")

    def events(self) -> dict[str, float | None]:
        return {"burst_time": self.burst_time, "contact_time": self.contact_time}

    def state(self) -> dict[str, Any]:
        return {"burst": bool(self.burst), "contact_time": self.contact_time}

    def restore(self, state: dict[str, Any]) -> None:
        self.burst = bool(state["burst"])
        self.contact_time = state.get("contact_time")


def build_loading(spec: Any, p_homeostatic: float, *, rigid: bool = False) -> Loading:
    """The loading of a scenario's ``LoadingSpec``.

    ``p_homeostatic``: the model's ``P_h/G``, the unit of ``pressure_over_Ph``.
    ``rigid``: a shell treated as rigid (see :class:`ShellLoading`).
    """
    if spec.shell is not None:
        return ShellLoading(spec.shell, rigid=rigid)
    if spec.pressure_history is not None:
        ts, ps = zip(*spec.pressure_history, strict=True)
        return PressureHistory(np.array(ts), np.array(ps))
    return ConstantPressure(constant_pressure(spec, p_homeostatic))


def constant_pressure(spec: Any, p_homeostatic: float) -> float:
    """``P_b/G`` of a constant-pressure ``LoadingSpec`` (0 when none is given)."""
    if spec.pressure_over_Ph is not None:
        return spec.pressure_over_Ph * p_homeostatic
    return spec.pressure_over_G or 0.0
