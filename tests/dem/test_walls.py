"""The square cell's walls: moving together it stays square; the paper's stopping rule stops
them at the threshold and the packing relaxes in the fixed cell (granet.dem.protocol)."""

import numpy as np
import pytest

from granet.dem import sample_parameters
from granet.dem.protocol import (
    COMPRESS_FAST,
    JAMMED,
    STEPPED,
    simulate_packing,
    start_protocol,
)

from .protocols import SERVO
from .test_protocol import _degrees, _net_forces


def _run_to_end(run, chunk, watch):
    while True:
        status, _ = run.run(chunk)
        watch(run)
        if status == JAMMED:
            return
        assert status == STEPPED


@pytest.mark.parametrize("rule", ["servo", "threshold"])
def test_square_cell_stays_square_through_the_protocol(rule):
    params = sample_parameters("A", SERVO if rule == "servo" else {})
    assert params.wall_motion == "together"
    run = start_protocol(params, 256, seed=3)
    widths, heights = [], []

    def watch(run):
        width, height = run.cell.size()
        widths.append(width)
        heights.append(height)

    _run_to_end(run, 500, watch)
    assert abs(np.array(widths) - np.array(heights)).max() < params.diameter_large
    # the walls started far apart and ended at the jammed packing
    assert widths[0] > 1.5 * widths[-1]


def test_independent_walls_drift_off_square():
    # the same seed with the old control: each wall on its own pressure. The test above could
    # fail: the independent walls end up measurably off square
    params = sample_parameters("A", {**SERVO, "wall_motion": "independent"})
    packing = simulate_packing(params, 256, seed=3)
    together = simulate_packing(sample_parameters("A", SERVO), 256, seed=3)
    assert together.attrs["cell_width"] == together.attrs["cell_height"]
    assert packing.attrs["cell_width"] != packing.attrs["cell_height"]


def test_threshold_rule_stops_the_walls_within_one_step_of_the_threshold():
    params = sample_parameters("A", {"stopping": "threshold", "wall_speed": 0.05})
    run = start_protocol(params, 128, seed=1)
    # to the dense phase in chunks, then one step at a time
    while run.phase == COMPRESS_FAST:
        run.run(200)
    assert not run.stopped
    lowest_before = None
    while not run.stopped:
        lowest_before = run.cell.wall_pressures(run.grains.force).mean()
        speed_before = run.cell.speed.copy()
        status, _ = run.run(1)
        assert status == STEPPED
    # stopped at the first step where every wall felt the threshold; it moved until then
    assert np.all(speed_before > 0.0)
    assert lowest_before < params.pressure <= run.cell.wall_pressures(run.grains.force).mean()
    assert np.all(run.cell.speed == 0.0)
    offset = run.cell.offset.copy()
    _run_to_end(run, 2000, lambda run: None)
    # the walls did not move again
    assert np.array_equal(run.cell.offset, offset)


@pytest.mark.parametrize("stopping", ["servo", "threshold", "threshold-default"])
def test_both_rules_give_a_jammed_force_balanced_packing(stopping):
    if stopping == "servo":
        overrides = dict(SERVO)
    elif stopping == "threshold":
        # at P* = 100 the rule needs slower walls than the default's 0.05 d/τ (docs/calibration.md)
        overrides = {**SERVO, "stopping": "threshold", "wall_speed": 0.02}
    else:
        overrides = {}  # the calibrated default: threshold rule at P* = 3000
    params = sample_parameters("A", overrides)
    stopping = params.stopping
    packing = simulate_packing(params, 128, seed=0)
    assert packing.attrs["stopping"] == stopping
    assert packing.attrs["kinetic_energy_per_grain"] < params.kinetic_energy_tolerance
    bulk = packing.wall.values == 0
    degree = _degrees(packing)[bulk]
    net = np.linalg.norm(_net_forces(packing)[bulk], axis=1)
    assert net[degree >= 2].max() < 0.02 * packing.normal_force.values.mean()
    assert 2.9 < degree[degree >= 2].mean() < 4.0
    # the grains carry about the target: the virial pressure of the contacts
    assert packing.attrs["virial_pressure"] == pytest.approx(params.pressure, rel=0.25)
    if stopping == "threshold":
        assert packing.attrs["steps_walls_stopped"] > 0 and packing.attrs["steps_servo"] == 0
    else:
        assert packing.attrs["steps_servo"] > 0 and packing.attrs["steps_walls_stopped"] == 0


def test_threshold_rule_needs_walls_moving_together():
    with pytest.raises(ValueError, match="wall_motion"):
        sample_parameters("A", {"stopping": "threshold", "wall_motion": "independent"})
