"""The clocks: a virtual one moves only when told, never back, and tells its watchers."""

from __future__ import annotations

import math

import pytest

from puma_head.clock import VirtualClock, WallClock, make_clock
from puma_head.exceptions import BadInput


def test_a_virtual_clock_moves_when_told_never_back_and_tells_its_watchers() -> None:
    clock = VirtualClock()
    seen: list[float] = []
    clock.watch(seen.append)
    assert clock.now() == 0.0 and clock.early_s == 0.0
    clock.sleep_until(0.5)
    clock.sleep(0.25)
    clock.sleep_until(0.1)  # the past: nothing moves, nobody is told
    assert clock.now() == 0.75 and seen == [0.5, 0.75]
    with pytest.raises(BadInput, match="finite time"):
        clock.sleep_until(math.nan)
    with pytest.raises(BadInput, match="finite time"):
        clock.sleep_until(math.inf)
    assert clock.now() == 0.75


def test_make_clock_by_name() -> None:
    assert isinstance(make_clock("virtual"), VirtualClock)
    wall = make_clock("wall")
    assert isinstance(wall, WallClock) and not wall.virtual and wall.early_s > 0.0
    with pytest.raises(BadInput, match="'wall' or 'virtual'"):
        make_clock("Wall")
