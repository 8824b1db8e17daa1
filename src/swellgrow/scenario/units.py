"""Physical quantities in scenario files, converted to the dimensionless groups.

A scenario is *physical* when its ``[material]`` table gives ``G`` (rather than
``G_over_mustar``).  Quantities are strings with units, parsed by pint
(``G = "1 kPa"``, ``D = "3.6e-7 cm^2/s"``, ``t_end = "20 day"``).  They are
converted to SI and then to the groups of section 4.5 with
:func:`swellgrow.physics.dimensionless_groups`, giving an ordinary dimensionless
scenario; the time unit of ``time.t_end`` becomes the unit of reported times.

Keys of a physical scenario (units in brackets; anything pint knows is accepted):

``[material]``  ``G``, ``K`` [pressure, or "inf"], ``chi``, ``dmu0`` [pressure] or
``eta``, ``temperature`` [temperature], ``omega_f`` [volume per molecule],
``alpha``, ``mobility``;
``[geometry]``  ``R0`` [length] (spherical model);
``[diffusion]`` ``D`` [length^2/time] (spherical model), or ``tau_g_over_tau_d``;
``transient``, ``initial_mu_bar``;
``[growth]``    ``tau_g`` [time] or ``k_g`` [1/(pressure time)];
``[loading]``   ``pressure`` [pressure] or ``pressure_over_Ph``, or
``pressure_history = [["0 day", "0 kPa"], ...]``; ``[loading.shell]`` ``Gc``
[pressure] (or ``Gc_over_G``), ``B_over_A``, ``n``, ``Jc_over_J0``,
``burst_time`` [time];
``[time]``      ``t_end`` [time], ``output`` [times];
``[mesh]``, ``[solver]`` as in dimensionless scenarios.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from swellgrow.errors import ParameterError, SwellgrowError
from swellgrow.physics.groups import dimensionless_groups
from swellgrow.physics.limits import CHI_RANGE

#: pint dimensionality strings of the physical keys
DIMENSIONS = {
    "pressure": "[mass] / [length] / [time] ** 2",
    "length": "[length]",
    "volume": "[length] ** 3",
    "time": "[time]",
    "diffusivity": "[length] ** 2 / [time]",
    "temperature": "[temperature]",
    "rate constant": "[length] * [time] / [mass]",
}
SI = {
    "pressure": "Pa",
    "length": "m",
    "volume": "m**3",
    "time": "s",
    "diffusivity": "m**2/s",
    "temperature": "K",
    "rate constant": "1/(Pa*s)",
}
EXAMPLES = {
    "pressure": "'1 kPa'",
    "length": "'56.33 um'",
    "volume": "'1.66e-28 m^3'",
    "time": "'1.0317 day'",
    "diffusivity": "'3.6e-7 cm^2/s'",
    "temperature": "'300 K'",
    "rate constant": "'1e-10 1/(Pa*s)'",
}

PHYSICAL_MATERIAL_KEYS = ("G", "K", "temperature", "omega_f", "dmu0")


class UnitsError(ParameterError):
    """A physical quantity is malformed, has an unknown unit or the wrong dimension."""


@lru_cache(maxsize=1)
def _registry():
    try:
        import pint
    except ImportError:  # pragma: no cover - depends on the environment
        raise SwellgrowError(
            'physical units in scenario files need pint: pip install "swellgrow[units]"'
        ) from None
    return pint.UnitRegistry()


@dataclass(frozen=True)
class UnitsInfo:
    """How a physical scenario maps to the dimensionless one it became."""

    time_unit: str
    tau_g_seconds: float
    groups: dict[str, Any] = field(default_factory=dict)
    physical: dict[str, Any] = field(default_factory=dict)

    def seconds_per_unit(self) -> float:
        return quantity_si(f"1 {self.time_unit}", "time", "time unit")

    def to_user_time(self, t_bar):
        """Times in units of ``tau_g`` to the scenario's time unit."""
        return t_bar * (self.tau_g_seconds / self.seconds_per_unit())


def is_physical(data: dict[str, Any]) -> bool:
    mat = data.get("material")
    return isinstance(mat, dict) and any(k in mat for k in PHYSICAL_MATERIAL_KEYS)


def quantity_si(value: Any, kind: str, key: str, *, allow_inf: bool = False) -> float:
    """The SI value of a quantity given as a string with units (``kind`` from DIMENSIONS)."""
    if allow_inf and isinstance(value, str) and value.strip().lower() in ("inf", "infinity"):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, str):
        raise UnitsError(
            f"{key}: expected a {kind} with its unit as a string, e.g. {EXAMPLES[kind]}, "
            f"got {value!r}"
        )
    ureg = _registry()
    import pint

    try:
        q = ureg.Quantity(value.strip())
    except pint.errors.UndefinedUnitError as exc:
        raise UnitsError(f"{key}: unknown unit in {value!r} ({exc})") from None
    except Exception:
        raise UnitsError(f"{key}: cannot read {value!r} as a quantity") from None
    if not isinstance(q, ureg.Quantity) or isinstance(q.magnitude, complex):
        raise UnitsError(f"{key}: cannot read {value!r} as a quantity, e.g. {EXAMPLES[kind]}")
    if not q.check(DIMENSIONS[kind]):
        raise UnitsError(
            f"{key}: {value!r} has dimension {q.dimensionality}, expected a {kind} "
            f"(e.g. {EXAMPLES[kind]})"
        )
    try:
        si = float(q.to(SI[kind]).magnitude)
    except Exception:
        raise UnitsError(f"{key}: cannot convert {value!r} to {SI[kind]}") from None
    if not math.isfinite(si):
        raise UnitsError(f"{key}: {value!r} is not finite")
    return si


def _number(table: dict, key: str, where: str) -> float:
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise UnitsError(f"{where}.{key}: expected a finite number, got {v!r}")
    return float(v)


def _pop_table(data: dict, name: str) -> dict:
    t = data.pop(name, {})
    if not isinstance(t, dict):
        raise UnitsError(f"{name}: expected a table ([{name}]), got {t!r}")
    return dict(t)


def _shown(key: object) -> str:
    return str(key) if re.fullmatch(r"[A-Za-z0-9_]+", str(key)) else repr(key)


def _no_leftovers(table: dict, where: str, allowed: tuple[str, ...]) -> None:
    for key in table:
        if key not in allowed:
            raise UnitsError(
                f"{where}.{_shown(key)}: unknown key in a physical scenario "
                f"(allowed: {', '.join(allowed)})"
            )


def to_dimensionless(data: dict[str, Any]) -> tuple[dict[str, Any], UnitsInfo]:
    """Convert a physical scenario mapping to a dimensionless one and its :class:`UnitsInfo`."""
    src = copy.deepcopy(dict(data))
    out: dict[str, Any] = {}
    for key in ("model", "mesh", "solver"):
        if key in src:
            out[key] = src.pop(key)
    model = out.get("model")

    mat = _pop_table(src, "material")
    if "G_over_mustar" in mat:
        raise UnitsError("material.G_over_mustar: do not mix G with G_over_mustar; give one")
    for req in ("G", "temperature", "omega_f", "chi"):
        if req not in mat:
            raise UnitsError(f"material.{req}: missing (required in a physical scenario)")
    G = quantity_si(mat.pop("G"), "pressure", "material.G")
    K = quantity_si(mat.pop("K", "inf"), "pressure", "material.K", allow_inf=True)
    T = quantity_si(mat.pop("temperature"), "temperature", "material.temperature")
    omega = quantity_si(mat.pop("omega_f"), "volume", "material.omega_f")
    chi = _number(mat, "chi", "material")
    mat.pop("chi")
    if not CHI_RANGE[0] <= chi <= CHI_RANGE[1]:
        raise UnitsError(
            f"material.chi: {chi!r} is out of range; allowed: {CHI_RANGE[0]:g} to {CHI_RANGE[1]:g}"
        )
    if ("dmu0" in mat) == ("eta" in mat):
        raise UnitsError("material: give exactly one of dmu0 (with a unit) and eta")
    dmu0 = quantity_si(mat.pop("dmu0"), "pressure", "material.dmu0") if "dmu0" in mat else None
    eta = None
    if "eta" in mat:
        eta = _number(mat, "eta", "material")
        mat.pop("eta")
    extra_mat = {k: mat.pop(k) for k in ("alpha", "mobility") if k in mat}
    _no_leftovers(
        mat,
        "material",
        ("G", "K", "chi", "dmu0", "eta", "temperature", "omega_f", "alpha", "mobility"),
    )

    growth = _pop_table(src, "growth")
    tau_g = k_g = None
    if "tau_g" in growth:
        tau_g = quantity_si(growth.pop("tau_g"), "time", "growth.tau_g")
    if "k_g" in growth:
        k_g = quantity_si(growth.pop("k_g"), "rate constant", "growth.k_g")
    _no_leftovers(growth, "growth", ("tau_g", "k_g"))
    if tau_g is None and k_g is None:
        raise UnitsError("growth.tau_g: missing (give tau_g, e.g. '1.0317 day', or k_g)")

    geometry = _pop_table(src, "geometry")
    R0 = quantity_si(geometry.pop("R0"), "length", "geometry.R0") if "R0" in geometry else None
    _no_leftovers(geometry, "geometry", ("R0",))
    diffusion = _pop_table(src, "diffusion")
    D = quantity_si(diffusion.pop("D"), "diffusivity", "diffusion.D") if "D" in diffusion else None
    if D is not None and R0 is None:
        raise UnitsError("geometry.R0: missing (needed with diffusion.D for tau_d = R0^2/D)")
    if D is not None and "tau_g_over_tau_d" in diffusion:
        raise UnitsError("diffusion: give D or tau_g_over_tau_d, not both")
    try:
        gr = dimensionless_groups(
            G=G,
            K=K,
            temperature=T,
            omega_f=omega,
            chi=chi,
            dmu0=dmu0,
            eta=eta,
            D=D,
            R0=R0 if D is not None else None,
            tau_g=tau_g,
            k_g=k_g,
        )
    except ParameterError as exc:
        raise UnitsError(f"material: {exc}") from None
    if gr.eta >= 1:
        key = "material.dmu0" if dmu0 is not None else "material.eta"
        raise UnitsError(
            f"{key}: {gr.dmu0:.6g} Pa corresponds to eta = {gr.eta:.6g} >= 1: growth is "
            f"never feasible (the critical conversion energy is {gr.dmu0 / gr.eta:.6g} Pa)"
        )
    tau = gr.tau_g
    # the conversion energy is passed on as given (dmu0 or eta): no round trip
    energy = {"dmu0_bar": gr.dmu0_bar} if dmu0 is not None else {"eta": gr.eta}
    out["material"] = dict(
        chi=chi,
        G_over_mustar=gr.G_over_mustar,
        K_over_G="inf" if math.isinf(gr.K_over_G) else gr.K_over_G,
        **energy,
        **extra_mat,
    )
    if D is not None:
        diffusion["tau_g_over_tau_d"] = gr.tau_g_over_tau_d
    elif "tau_g_over_tau_d" not in diffusion:
        diffusion["tau_g_over_tau_d"] = "inf"
    out["diffusion"] = diffusion

    time = _pop_table(src, "time")
    if "t_end" not in time:
        raise UnitsError("time.t_end: missing (e.g. '20 day')")
    t_end_raw = time.pop("t_end")
    t_end_s = quantity_si(t_end_raw, "time", "time.t_end")
    unit = str(_registry().Quantity(t_end_raw.strip()).units)
    if "output" not in time or not isinstance(time["output"], list):
        raise UnitsError("time.output: expected a list of times with units, e.g. ['0 day']")
    outputs = [
        quantity_si(v, "time", f"time.output[{i}]") / tau for i, v in enumerate(time.pop("output"))
    ]
    _no_leftovers(time, "time", ("t_end", "output"))
    out["time"] = {"t_end": t_end_s / tau, "output": outputs}

    loading = _pop_table(src, "loading")
    if loading:
        ld: dict[str, Any] = {}
        if "pressure" in loading:
            ld["pressure_over_G"] = (
                quantity_si(loading.pop("pressure"), "pressure", "loading.pressure") / G
            )
        if "pressure_over_Ph" in loading:
            ld["pressure_over_Ph"] = loading.pop("pressure_over_Ph")
        if "pressure_history" in loading:
            hist = loading.pop("pressure_history")
            if not isinstance(hist, list):
                raise UnitsError("loading.pressure_history: expected [[time, pressure], ...]")
            pairs = []
            for i, item in enumerate(hist):
                if not isinstance(item, list) or len(item) != 2:
                    raise UnitsError(f"loading.pressure_history[{i}]: expected [time, pressure]")
                pairs.append(
                    [
                        quantity_si(item[0], "time", f"loading.pressure_history[{i}][0]") / tau,
                        quantity_si(item[1], "pressure", f"loading.pressure_history[{i}][1]") / G,
                    ]
                )
            ld["pressure_history"] = pairs
        if "shell" in loading:
            sh = dict(loading.pop("shell"))
            if "Gc" in sh:
                sh["Gc_over_G"] = quantity_si(sh.pop("Gc"), "pressure", "loading.shell.Gc") / G
            if "burst_time" in sh:
                sh["burst_time"] = (
                    quantity_si(sh["burst_time"], "time", "loading.shell.burst_time") / tau
                )
            ld["shell"] = sh
        _no_leftovers(
            loading, "loading", ("pressure", "pressure_over_Ph", "pressure_history", "shell")
        )
        out["loading"] = ld
    if src:
        key = sorted(src, key=str)[0]
        raise UnitsError(f"{_shown(key)}: unknown table or key in a physical scenario")
    if model is None:
        raise UnitsError("model: missing (one of 'uniform', 'spherical')")
    groups = dict(
        G_over_mustar=gr.G_over_mustar,
        K_over_G=gr.K_over_G,
        eta=gr.eta,
        dmu0_bar=gr.dmu0_bar,
        mu_star_Pa=gr.mu_star,
        tau_g_s=tau,
        tau_d_s=gr.tau_d,
        tau_g_over_tau_d=gr.tau_g_over_tau_d,
        k_g=gr.k_g,
    )
    return out, UnitsInfo(time_unit=unit, tau_g_seconds=tau, groups=groups, physical=data)
