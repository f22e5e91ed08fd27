"""Every physical and protocol knob of a packing simulation, the sample table A–E, validation.

Units throughout granet.dem: m = mass of a large disc, d = its diameter, τ = √(d/g); forces in m g,
stiffnesses in m g / d, damping coefficients in m √(g/d) (``damping: absolute``) or 1/τ
(``damping: reduced_mass``), 2D pressure (force per unit length of wall) in m g / d, energies
in m g d.

The defaults are the values of Arévalo, Zuriguel & Maza (2007), section "Numerical method"; the
protocol knobs the paper does not give (wall speeds, target pressure, tolerance) are chosen and
measured in docs/dem.md and docs/calibration.md (the target pressure and the stopping rule).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

DAMPING_CONVENTIONS = ("absolute", "reduced_mass")
#: the contact laws (granet.dem.law.LAWS: the law of each name)
CONTACT_LAWS = ("hooke", "hertz_mindlin")
#: the cell of the protocol: walls of grains (square, circle; granet.dem.walls) or a periodic
#: box without walls (granet.dem.periodic)
CELLS = ("square", "circle", "periodic")
#: how the four walls of the square cell move (granet.dem.protocol)
WALL_MOTIONS = ("together", "independent")
#: how the compression ends (granet.dem.protocol)
STOPPING_RULES = ("servo", "threshold")


@dataclass(frozen=True)
class SimulationParameters:
    """All knobs of one packing simulation (frozen; build with :func:`sample_parameters`).

    Grains and contact law
    ----------------------
    diameter_large : diameter of the large discs [d] (defines the unit d; mass 1 m).
    diameter_small : diameter of the small discs [d]; the paper's 9:7 diameter ratio.
    fraction_large : number fraction of large discs, in [0, 1] (exactly round(fraction_large · N)).
    contact_law : the contact law, by name (granet.dem.law): ``"hooke"`` (linear springs, the
        paper's) or ``"hertz_mindlin"`` (springs ∝ √δ: granet.dem.law.HertzMindlinLaw). The
        knobs below are its parameters, in its units.
    friction : Coulomb coefficient μ ≥ 0 (tangential force capped at μ |F_n|).
    normal_stiffness : k_n (Hooke: F_n = k_n δ, [m g / d]; Hertz–Mindlin: F_n = k_n a δ with the
        contact radius a = √(R_eff δ), [m g / d²]).
    tangential_stiffness_ratio : k_s / k_n (> 0; the paper's 2/7; Hertz–Mindlin: k_t / k_n,
        the Mindlin spring k_t a).
    normal_damping : γ_n; damping force γ_n v_n (absolute) or m_eff γ_n v_n (reduced_mass),
        times a with Hertz–Mindlin.
    tangential_damping : γ_s, same convention as γ_n.
    damping : ``"absolute"`` (the paper's γ in m √(g/d)) or ``"reduced_mass"`` (LAMMPS
        gran/hooke/history, γ in 1/τ).
    limit_damping : if True the total normal force is clipped at 0, so an unloading dashpot never
        pulls two grains together (the LAMMPS ``limit_damping`` keyword); if False the normal force
        may turn attractive while the grains separate, as in LAMMPS' default.
    frictionless_reduction : if True and friction == 0, skip the tangential history and the
        rotation (the tangential force is then exactly zero anyway); False forces the full path.

    Integration
    -----------
    time_step : dt [τ].
    stability_fraction : a run is refused when dt > stability_fraction · min(2/ω_max, 2/c_max),
        ω_max the highest two-grain contact frequency (Hooke: √(2 k_n / m_min)), c_max the
        fastest dashpot rate, both from the contact law (granet.dem.integrate.stability_rates).
    neighbour_skin : Verlet-list skin [d]; lists are rebuilt when a grain moved more than skin/2.

    Protocol
    --------
    cell : ``"square"`` (four straight walls of grains), ``"circle"`` (a ring of grains) or
        ``"periodic"`` (a square box periodic in x and y, no walls: every grain is a bulk grain;
        compressed by an affine deformation of the box, granet.dem.periodic).
    initial_packing_fraction : bulk area fraction of the random initial placement (≈ 0.1).
    initial_speed : standard deviation of each initial velocity component [d/τ].
    wall_speed : wall speed [d/τ] of the final compression and of the pressure servo.
    wall_speed_far : wall speed [d/τ] while the cell's bulk packing fraction is below
        far_packing_fraction (walls fast while far from a dense state).
    far_packing_fraction : bulk packing fraction of the cell below which walls move at
        wall_speed_far (periodic cell: below which the box shrinks at strain_rate_far).
    approach_speed_factor : ≥ 1; past far_packing_fraction the walls move at this factor times
        wall_speed (periodic cell: the box at this factor times strain_rate) until the mean
        wall pressure (the virial pressure) first reaches approach_pressure_fraction × P* as a
        static pressure (the kinetic pressure n·E_k of every moving grain below 1 % of it), then
        at wall_speed (strain_rate) for the rest of the compression, whatever the pressure does:
        the approach, where the walls push an assembly that does not resist yet. 1 (the default)
        leaves no approach.
    approach_pressure_fraction : in [0, 1); the fraction of P* = :attr:`pressure` that ends the
        approach (read only when approach_speed_factor > 1).
    strain_rate_far : periodic cell: compression strain rate −(1/L) dL/dt [1/τ] of the box
        side L while the packing fraction is below far_packing_fraction.
    strain_rate : periodic cell: compression strain rate [1/τ] after that, until the pressure
        servo takes over (servo rule) or the box stops at the target (threshold rule).
    wall_motion : square cell: ``"together"`` (the four walls move at one speed, driven by the
        mean pressure on them, so the cell stays square) or ``"independent"`` (each wall driven
        by its own pressure: the protocol of granet 0.1, whose cells end up to 15 % off square).
        The ring of the circular cell is one wall either way.
    stopping : ``"servo"`` (a pressure servo holds the walls at the target through relaxation)
        or ``"threshold"`` (the paper's rule: the walls advance until the pressure on them
        reaches the target, then stop for good, and the packing relaxes in the fixed cell).
        Periodic cell: the same two rules on the box and the virial pressure.
    servo_gain : dimensionless loop gain of the pressure servo that holds the walls at the
        target once the pressure reached half of it: maximum servo speed
        servo_gain · P*/√(k m) [d/τ] (:attr:`servo_speed`, k = :attr:`contact_stiffness`; see
        granet.dem.protocol; keep it well below 1).
        Periodic cell: the servo on the box side, see granet.dem.periodic.
    target_pressure : 2D wall pressure of the jammed state [m g / d], before pressure_factor
        (periodic cell: the virial pressure of the contacts).
    pressure_factor : multiplies target_pressure (sample D: 1.5).
    pressure_tolerance : relative tolerance on the wall pressure for a packing to count as done.
    kinetic_energy_tolerance : kinetic energy per bulk grain [m g d] below which the packing
        counts as jammed (translational + rotational).
    max_steps : the protocol stops with an error after this many steps.
    check_interval : steps between two checks of the end-of-relaxation criterion and of the
        quasi-static hand-over to the servo (kinetic energy is computed at these checks only).
    """

    diameter_large: float = 1.0
    diameter_small: float = 7.0 / 9.0
    fraction_large: float = 0.15
    contact_law: str = "hooke"
    friction: float = 0.5
    normal_stiffness: float = 1.0e5
    tangential_stiffness_ratio: float = 2.0 / 7.0
    normal_damping: float = 150.0
    tangential_damping: float = 300.0
    damping: str = "absolute"
    limit_damping: bool = True
    frictionless_reduction: bool = True
    time_step: float = 1.0e-4
    stability_fraction: float = 0.3
    neighbour_skin: float = 0.2
    cell: str = "square"
    initial_packing_fraction: float = 0.1
    initial_speed: float = 1.0
    # the calibrated protocol (docs/calibration.md): the paper's stopping rule, slow walls, the
    # target whose nodes/N slope is nearest the paper's 1.9, a relaxation tolerance scaled with
    # the elastic energy of a contact, (P* d)^2 / 2 k_n (1e-5 at P* = 100)
    wall_speed: float = 0.05
    wall_speed_far: float = 20.0
    far_packing_fraction: float = 0.7
    # no approach by default: the calibrated protocol is the one measured
    approach_speed_factor: float = 1.0
    approach_pressure_fraction: float = 0.01
    strain_rate_far: float = 1.0
    strain_rate: float = 0.1
    wall_motion: str = "together"
    stopping: str = "threshold"
    servo_gain: float = 0.6
    target_pressure: float = 3000.0
    pressure_factor: float = 1.0
    pressure_tolerance: float = 0.02
    kinetic_energy_tolerance: float = 9.0e-3
    max_steps: int = 2_000_000
    check_interval: int = 50

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def pressure(self) -> float:
        """The wall pressure the protocol aims at: target_pressure · pressure_factor [m g / d]."""
        return self.target_pressure * self.pressure_factor

    @property
    def contact_stiffness(self) -> float:
        """k = dF_n/dδ of a contact between two large discs carrying the force scale P d of the
        target, from the contact law [m g / d] (Hooke: k_n, whatever the force). The scale of
        :attr:`servo_speed` and :attr:`quasi_static_number`."""
        # (the law module imports this one)
        from granet.dem.law import ContactLaw

        law = ContactLaw.from_parameters(self)
        return law.contact_stiffness(self.pressure * self.diameter_large, 0.5 * self.diameter_large)

    @property
    def quasi_static_number(self) -> float:
        """u = v √(k m) / (P d) of the final compression: the force with which a wall grain
        moving at ``wall_speed`` hits a grain, against the force scale P d of the target
        (m = 1, the mass of a large disc; d its diameter; P = :attr:`pressure`;
        k = :attr:`contact_stiffness`). The walls are quasi-static for u ≪ 1
        (docs/calibration.md)."""
        return (
            self.wall_speed
            * math.sqrt(self.contact_stiffness)
            / (self.pressure * self.diameter_large)
        )

    @property
    def servo_speed(self) -> float:
        """v_s = servo_gain · P/√(k m), the largest speed of the pressure servo [d/τ] (m = 1,
        k = :attr:`contact_stiffness`): the loop gain against a sound crossing time is then
        servo_gain (granet.dem.protocol; granet.dem.periodic drives its box side with it)."""
        return self.servo_gain * self.pressure / math.sqrt(self.contact_stiffness)

    def to_attrs(self) -> dict[str, Any]:
        """The parameters as netCDF-safe attributes (bools as 0/1 ints)."""
        attrs: dict[str, Any] = {}
        for field in fields(self):
            value = getattr(self, field.name)
            attrs[field.name] = int(value) if isinstance(value, bool) else value
        return attrs

    def replace(self, **changes: Any) -> SimulationParameters:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


def relaxation_tolerance_at(params: SimulationParameters, target_pressure: float) -> float:
    """The kinetic-energy tolerance of the protocol of ``params`` carried to another target P*.

    The energy left when relaxation ends must stay small against the elastic energy of a
    contact, (P* d)² / 2 k_n, so the tolerance scales as P*²:
    ``kinetic_energy_tolerance · (target_pressure / params.target_pressure)²`` (the default,
    9e-3 m g d at P* = 3000, is 1e-5 at P* = 100). The one home of this rule: the protocol
    scan (granet.study.calibration.design) and the presets ``low_pressure`` and
    ``low_pressure_300`` of config.yaml follow it.

    The pressure is the target P* before ``pressure_factor``: every sample of one protocol
    relaxes to the same tolerance. Sample D (1.5 P*) keeps the tolerance of P*, not that of its
    own pressure (a test (1/1.5)² ≈ 0.44 times stricter against its own contacts' energy), as
    the default protocol has always run it; following D's own pressure would change D's default
    packings. Its wall speed, by contrast, follows its own pressure (the quasi-static number).

    Parameters
    ----------
    params : the protocol whose ``kinetic_energy_tolerance`` and ``target_pressure`` are carried
        (``pressure_factor`` is not read).
    target_pressure : the new target P* [m g / d], finite and > 0.

    Returns
    -------
    The tolerance at ``target_pressure`` [m g d].

    Raises
    ------
    TypeError when ``params`` is not a :class:`SimulationParameters`; ValueError when
    ``target_pressure`` is not a finite number > 0.
    """
    if not isinstance(params, SimulationParameters):
        raise TypeError(
            f"relaxation_tolerance_at: params must be SimulationParameters, got {type(params)!r}"
        )
    if (
        isinstance(target_pressure, bool)
        or not isinstance(target_pressure, (int, float))
        or not math.isfinite(target_pressure)
        or target_pressure <= 0
    ):
        raise ValueError(
            f"relaxation_tolerance_at: target_pressure must be a finite number > 0, "
            f"got {target_pressure!r}"
        )
    return params.kinetic_energy_tolerance * (target_pressure / params.target_pressure) ** 2


#: overrides of each sample on top of the base parameters (docs/architecture.md)
SAMPLES: dict[str, dict[str, Any]] = {
    "A": {},
    "B": {"fraction_large": 1.0},
    "C": {"friction": 0.25},
    "D": {"friction": 0.25, "pressure_factor": 1.5},
    "E": {"cell": "circle"},
}

_FIELD_TYPES = {field.name: field.type for field in fields(SimulationParameters)}

# (low, high, low inclusive, high inclusive) for numeric fields
_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "diameter_large": (0.0, math.inf, False, False),
    "diameter_small": (0.0, math.inf, False, False),
    "fraction_large": (0.0, 1.0, True, True),
    "friction": (0.0, math.inf, True, False),
    "normal_stiffness": (0.0, math.inf, False, False),
    "tangential_stiffness_ratio": (0.0, math.inf, False, False),
    "normal_damping": (0.0, math.inf, True, False),
    "tangential_damping": (0.0, math.inf, True, False),
    "time_step": (0.0, math.inf, False, False),
    "stability_fraction": (0.0, 1.0, False, True),
    "neighbour_skin": (0.0, math.inf, False, False),
    "initial_packing_fraction": (0.0, 1.0, False, False),
    "initial_speed": (0.0, math.inf, True, False),
    "wall_speed": (0.0, math.inf, False, False),
    "wall_speed_far": (0.0, math.inf, False, False),
    "far_packing_fraction": (0.0, 1.0, True, True),
    # a factor below 1 would slow the walls where nothing resists them
    "approach_speed_factor": (1.0, math.inf, True, False),
    "approach_pressure_fraction": (0.0, 1.0, True, False),
    "strain_rate_far": (0.0, math.inf, False, False),
    "strain_rate": (0.0, math.inf, False, False),
    "servo_gain": (0.0, math.inf, False, False),
    "target_pressure": (0.0, math.inf, False, False),
    "pressure_factor": (0.0, math.inf, False, False),
    "pressure_tolerance": (0.0, 1.0, False, False),
    "kinetic_energy_tolerance": (0.0, math.inf, False, False),
    "max_steps": (1, math.inf, True, False),
    "check_interval": (1, math.inf, True, False),
}

_CHOICES = {
    "contact_law": CONTACT_LAWS,
    "damping": DAMPING_CONVENTIONS,
    "cell": CELLS,
    "wall_motion": WALL_MOTIONS,
    "stopping": STOPPING_RULES,
}


def _check_value(name: str, value: Any) -> None:
    kind = _FIELD_TYPES[name]
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"parameter {name!r} must be true or false, got {value!r}")
        return
    if kind == "str":
        if not isinstance(value, str) or value not in _CHOICES[name]:
            choices = " | ".join(_CHOICES[name])
            raise ValueError(f"parameter {name!r} must be one of {choices}, got {value!r}")
        return
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"parameter {name!r} must be an integer, got {value!r}")
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"parameter {name!r} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"parameter {name!r} must be finite, got {value!r}")
    low, high, low_inclusive, high_inclusive = _RANGES[name]
    too_low = value < low or (value == low and not low_inclusive)
    too_high = value > high or (value == high and not high_inclusive)
    if too_low or too_high:
        left = "[" if low_inclusive else "("
        right = "]" if high_inclusive else ")"
        raise ValueError(
            f"parameter {name!r} = {value!r} is outside its range {left}{low}, {high}{right}"
        )


def _validate(params: SimulationParameters) -> None:
    for name in _FIELD_TYPES:
        _check_value(name, getattr(params, name))
    if params.diameter_small > params.diameter_large:
        raise ValueError(
            f"parameter 'diameter_small' = {params.diameter_small} exceeds 'diameter_large' = "
            f"{params.diameter_large}"
        )
    if params.stopping == "threshold" and params.wall_motion != "together":
        # the threshold is one number for the cell: walls that stop one by one would be another
        # protocol, which nobody asked for
        raise ValueError(
            "parameter 'stopping' = 'threshold' needs 'wall_motion' = 'together' (the walls stop "
            "when the mean pressure on them reaches the target)"
        )
    if params.cell == "periodic" and params.wall_motion != "together":
        # the box has one side length for both axes: there is no wall to move on its own
        raise ValueError(
            "parameter 'wall_motion' = 'independent' has no meaning for 'cell' = 'periodic' (the "
            "square box is deformed as a whole); use 'together'"
        )


def _coerce(name: str, value: Any) -> Any:
    """Accept an int where a float is expected, and a numeric string such as "1e5" (YAML 1.1
    reads 1e5, without a dot, as a string)."""
    if _FIELD_TYPES[name] != "float" or isinstance(value, bool):
        return value
    if isinstance(value, int):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def coerce_parameters(values: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a mapping of parameter values, each coerced as :func:`sample_parameters` does:
    an int or a numeric string (``"1e5"``) becomes a float where the parameter is a float.

    Unknown keys and values of other kinds are kept as they are, for the checks to refuse by name.
    The study workflow coerces its config with this before its JSON schema, so that
    ``granet simulate --config`` and the workflow accept the same configs.
    """
    return {
        key: _coerce(key, value) if key in _FIELD_TYPES else value for key, value in values.items()
    }


def _apply(values: dict[str, Any], overrides: dict[str, Any] | None, where: str) -> None:
    if overrides is None:
        return
    if not isinstance(overrides, dict):
        raise ValueError(f"{where}: expected a mapping of parameter names to values")
    for key, value in overrides.items():
        if key not in _FIELD_TYPES:
            known = ", ".join(sorted(_FIELD_TYPES))
            raise ValueError(f"{where}: unknown parameter {key!r} (known: {known})")
        value = _coerce(key, value)
        _check_value(key, value)
        values[key] = value


def sample_parameters(
    sample: str,
    overrides: dict[str, Any] | None = None,
    base: dict[str, Any] | None = None,
    samples: dict[str, dict[str, Any]] | None = None,
) -> SimulationParameters:
    """The parameters of one sample: defaults ← base ← the sample's overrides ← overrides.

    Parameters
    ----------
    sample : sample name, a key of ``samples`` (A–E by default).
    overrides : parameter values applied last (e.g. ``--set`` on the command line).
    base : parameter values replacing the defaults before the sample's own overrides (the
        ``dem:`` block of config.yaml, with a preset applied on top).
    samples : the sample table; :data:`SAMPLES` when None (the ``samples:`` block of the config).

    Returns
    -------
    The validated, frozen :class:`SimulationParameters`.

    Raises
    ------
    ValueError naming the unknown sample, the unknown key, or the wrong type or out-of-range value.
    """
    table = SAMPLES if samples is None else samples
    if sample not in table:
        raise ValueError(f"unknown sample {sample!r} (known: {', '.join(sorted(table))})")
    values: dict[str, Any] = {}
    _apply(values, base, "dem parameters")
    _apply(values, table[sample], f"sample {sample}")
    _apply(values, overrides, "overrides")
    return SimulationParameters(**values)
