"""The approach ("fast until loaded"): past far_packing_fraction the walls (the box) move at
approach_speed_factor × their slow speed until a static pressure first reaches
approach_pressure_fraction × P*, then at their slow speed for good (granet.dem.cell)."""

import math

import numpy as np
import pytest

from granet.dem import sample_parameters
from granet.dem.cell import COUNTERS, QUASI_STATIC, Control, Rules, approach_update, approaching
from granet.dem.protocol import STEPPED, ProtocolRun, simulate_packing, start_protocol

#: the small packing of these tests: N = 128 at twice the default time step
N = 128
TIME_STEP = 2.0e-4

#: the step counts of the default protocol on that packing (sample A, seed 0), measured before
#: the approach's parameters existed; benchmarks/dem/law_bit_identity.py compares the arrays
TODAY = {
    "square": {
        "steps": 47950,
        "steps_fast_walls": 2028,
        "steps_wall_speed": 45875,
        "steps_walls_stopped": 47,
    },
    "periodic": {"steps": 10000, "steps_compress_fast": 4900, "steps_compress": 5100},
}
#: the approach's own step count in the file, per cell
APPROACH = {"square": "steps_approach_speed", "periodic": "steps_compress_approach"}
SLOW = {"square": "steps_wall_speed", "periodic": "steps_compress"}


def _params(cell: str = "square", **overrides):
    return sample_parameters("A", {"cell": cell, **overrides}).replace(time_step=TIME_STEP)


@pytest.fixture(scope="module")
def packings():
    """(cell, approach_speed_factor) -> the packing of sample A, seed 0."""
    return {
        (cell, factor): simulate_packing(_params(cell, approach_speed_factor=factor), N, seed=0)
        for cell in ("square", "periodic")
        for factor in (1.0, 4.0, 10.0)
    }


@pytest.mark.parametrize("cell", ["square", "periodic"])
def test_the_default_is_todays_run(cell, packings):
    default = packings[(cell, 1.0)]
    assert default.attrs["approach_speed_factor"] == 1.0
    for name, steps in TODAY[cell].items():
        assert default.attrs[name] == steps, name
    assert default.attrs[APPROACH[cell]] == 0
    # a factor of 1 leaves no approach, whatever the fraction
    other = simulate_packing(_params(cell, approach_pressure_fraction=0.5), N, seed=0)
    for name in default.data_vars:
        assert np.array_equal(default[name].values, other[name].values), name
    assert other.attrs["steps"] == default.attrs["steps"]


def _rules(**changes):
    values = {
        "time_step": 1e-4, "skin": 0.2, "check_interval": 50, "target": 3000.0,
        "far_fraction": 0.7, "approach_factor": 4.0, "approach_pressure": 30.0,
        "servo_speed": 0.1, "stall_steps": 1000, "tolerance_energy": 1e-3,
        "tolerance_pressure": 0.02, "n_bulk": 100.0, "bulk_area": 60.0,
        "threshold_rule": True, "hold": False,
    }  # fmt: skip
    values.update(changes)
    return Rules(**values)


def test_the_end_of_the_approach_is_latched():
    rules = _rules()
    control = Control(np.zeros(COUNTERS, np.int64), np.full(2, np.inf))
    quiet = 1e-6  # kinetic energy per grain: n·E_k far below 1 % of the pressure
    # below far_packing_fraction, or a pressure the agitation accounts for: still approaching
    approach_update(rules, control, 0.69, 100.0, 1.0, quiet)
    approach_update(rules, control, 0.75, 100.0, 1.0, 2.0 * QUASI_STATIC * 100.0)
    approach_update(rules, control, 0.75, 29.0, 1.0, quiet)
    assert approaching(rules, control.counters)
    # a static pressure at the approach pressure in a dense cell ends it ...
    approach_update(rules, control, 0.75, 30.0, 1.0, quiet)
    assert not approaching(rules, control.counters)
    # ... for good: a pressure that falls back, however low, does not restart it
    for pressure in (0.0, 1.0, 29.9):
        approach_update(rules, control, 0.75, pressure, 1.0, quiet)
        assert not approaching(rules, control.counters)
    # with a factor of 1 there is no approach at all
    assert not approaching(_rules(approach_factor=1.0), np.zeros(COUNTERS, np.int64))


def _walls_unloaded(run, counters):
    """The run's grains with the walls moved back 0.05 d (no wall grain touches the packing any
    more, the cell stays dense), going on with ``counters``."""
    cell = run.cell.copy()
    cell.offset -= 0.05
    best_energy = run.control()[1]
    return ProtocolRun(run.params, run.state(), cell, control=(counters, best_energy, run.energy))


def test_the_walls_keep_wall_speed_once_loaded():
    params = _params(approach_speed_factor=10.0)
    run = start_protocol(params, N, seed=0)
    while not run.loaded:
        status, _ = run.run(params.check_interval)
        assert status == STEPPED and run.servo is False and run.stopped is False
    assert run.fraction >= params.far_packing_fraction
    assert run.control()[0][5] > 0  # the walls were in the approach before
    latched = _walls_unloaded(run, run.control()[0])
    assert latched.run(1)[0] == STEPPED
    # the walls touch nothing, the cell is dense: the approach would be on but for the latch
    assert latched.pressure < params.approach_pressure_fraction * params.pressure
    assert latched.fraction >= params.far_packing_fraction
    assert np.all(latched.cell.speed == params.wall_speed)
    # the same with the latch undone: the walls are back at the approach speed (the test above
    # could fail)
    counters = run.control()[0]
    counters[6] = 0
    undone = _walls_unloaded(run, counters)
    assert undone.run(1)[0] == STEPPED
    assert np.all(undone.cell.speed == 10.0 * params.wall_speed)
    # and the steps after the latch count as steps at wall_speed, not in the approach
    approach_steps = run.control()[0][5]
    slow_steps = run.control()[0][2]
    assert latched.run(200)[0] == STEPPED
    assert latched.control()[0][5] == approach_steps
    assert latched.control()[0][2] == slow_steps + 201


@pytest.mark.parametrize("cell", ["square", "periodic"])
def test_the_steps_at_the_slow_speed_fall_with_the_factor(cell, packings):
    default = packings[(cell, 1.0)].attrs
    for factor in (4.0, 10.0):
        attrs = packings[(cell, factor)].attrs
        assert attrs["approach_speed_factor"] == factor
        assert attrs[APPROACH[cell]] > 0, factor
        assert attrs[SLOW[cell]] < default[SLOW[cell]], factor
        assert attrs["steps"] < default["steps"], factor
        # every step is counted once
        counted = [key for key in attrs if key.startswith("steps_")]
        assert sum(attrs[key] for key in counted) == attrs["steps"]
    # the fast compression is the default's: the approach starts past far_packing_fraction
    fast = "steps_fast_walls" if cell == "square" else "steps_compress_fast"
    assert packings[(cell, 4.0)].attrs[fast] == default[fast]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"approach_speed_factor": 0.5}, r"'approach_speed_factor' = 0.5 is outside its range \[1"),
        ({"approach_speed_factor": math.inf}, "'approach_speed_factor' must be finite"),
        ({"approach_speed_factor": "fast"}, "'approach_speed_factor' must be a number"),
        ({"approach_pressure_fraction": 1.0}, r"'approach_pressure_fraction' = 1.0 is outside"),
        ({"approach_pressure_fraction": -0.01}, r"'approach_pressure_fraction' = -0.01 is out"),
    ],
)
def test_a_bad_value_is_refused(overrides, message):
    with pytest.raises(ValueError, match=message):
        sample_parameters("A", overrides)
    with pytest.raises(ValueError, match=message):
        sample_parameters("A").replace(**overrides)


def test_a_control_of_another_layout_is_refused():
    run = start_protocol(_params(), 16, seed=0)
    counters, best_energy, energy = run.control()
    with pytest.raises(ValueError, match=f"expected {COUNTERS} counters"):
        ProtocolRun(run.params, run.state(), run.cell, control=(counters[:5], best_energy, energy))
