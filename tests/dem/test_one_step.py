"""The packing protocol and :func:`granet.dem.advance` run one step: from one mid-protocol state
(under the pressure servo), the protocol's bulk dynamics with its walls held still and advance
give the same bits."""

import numpy as np
import pytest

from granet.dem import ContactLaw, advance, sample_parameters
from granet.dem.integrate import STEPPED, permuted
from granet.dem.neighbours import spatial_order
from granet.dem.protocol import COMPRESS, RELAX, ProtocolRun, start_protocol

from .protocols import SERVO

#: steps compared: many energy checks (every 50 steps the protocol closes its step, advance
#: defers every closing kick but the last)
STEPS = 1230


@pytest.fixture(scope="module")
def servo_state():
    """A protocol stopped 2000 steps after the servo took over, renumbered in the order advance
    gives its grains (so that both sum the pair forces in the same order)."""
    # a tolerance the run cannot reach here: the packing must not jam during the comparison
    params = sample_parameters("A", {**SERVO, "kinetic_energy_tolerance": 1e-12})
    run = start_protocol(params, 96, seed=2)
    while not run.servo:
        status, _ = run.run(500)
        assert status == STEPPED and run.steps < 100_000
    status, _ = run.run(2000)
    assert status == STEPPED and run.servo and run.phase in (COMPRESS, RELAX)
    state = run.state()
    assert np.abs(state.velocity[~state.fixed]).max() > 1e-4  # the grains still move
    assert state.history_i.size > 0  # sticking contacts carry tangential springs
    order = spatial_order(state.position, 2.0 * state.radius.max() + params.neighbour_skin)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    cell = run.cell.copy()
    cell.grains = inverse[cell.grains]
    return params, permuted(state, order), cell, run.control()


def _advance(params, state, steps):
    law = ContactLaw.from_parameters(params)
    final, _ = advance(
        state, law, steps, params.time_step, neighbour_skin=params.neighbour_skin,
        stability_fraction=params.stability_fraction,
    )  # fmt: skip
    return final


def _same(first, second):
    return all(
        np.array_equal(getattr(first, name), getattr(second, name))
        for name in ("position", "velocity", "omega", "history_i", "history_j", "history")
    )


def test_protocol_with_walls_held_still_is_advance(servo_state):
    params, state, cell, control = servo_state
    # advance keeps this order (it reorders its grains along the same cell grid)
    grid = 2.0 * state.radius.max() + params.neighbour_skin
    assert np.array_equal(spatial_order(state.position, grid), np.arange(state.n))
    held = ProtocolRun(params, state, cell, control=control, hold=True)
    assert np.array_equal(held.grains.position, state.position)  # the walls are where they were
    status, _ = held.run(STEPS)
    assert status == STEPPED and held.steps == STEPS
    protocol = held.state()
    expected = _advance(params, state, STEPS)
    moving = ~state.fixed
    assert np.abs(protocol.position - state.position)[moving].max() > 1e-6  # grains moved
    for name in ("position", "velocity", "omega", "history_i", "history_j", "history"):
        assert np.array_equal(getattr(protocol, name), getattr(expected, name)), name


def test_the_comparison_sees_moving_walls(servo_state):
    """The same run with the servo moving the walls differs: the check above can fail."""
    params, state, cell, control = servo_state
    driven = ProtocolRun(params, state, cell, control=control)
    assert driven.run(STEPS)[0] == STEPPED
    assert not _same(driven.state(), _advance(params, state, STEPS))
