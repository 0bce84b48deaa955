"""The world as an RGB image: cells in the colour of what they are seen as, stations lettered,
a bar per need under the grid."""

from __future__ import annotations

import numpy as np

from attentional.viz.palette import RGB
from attentional.viz.rgb import BAR_PX, render_rgb
from attentional.world.config import NeedConfig
from attentional.world.objects import ObservedClass
from tests.conftest import STATIONS_5X5

PX = 12


def test_a_station_has_its_own_colour_and_letter(make_world):
    world = make_world(STATIONS_5X5)
    image = render_rgb(world, PX)
    w_cell = image[0:PX, 4 * PX : 5 * PX]
    # The corner past the letter is the station's colour (kind 7 is seen as STATION_W, not
    # as a moving object).
    assert tuple(w_cell[PX - 1, PX - 1]) == RGB[ObservedClass.STATION_W]
    assert tuple(image[3 * PX - 1, 3 * PX - 1]) == RGB[ObservedClass.STATION_F]
    assert np.all(w_cell == 255, axis=2).sum() > 0  # its letter in white
    assert image.shape == (5 * PX + BAR_PX + 2, 5 * PX, 3)  # the energy bar alone


def test_each_need_has_a_bar_in_its_station_s_colour_as_long_as_its_level(make_world):
    water = NeedConfig(name="water", station="W", capacity=30)
    world = make_world(STATIONS_5X5, needs=(water,))
    world.levels = [15]
    image = render_rgb(world, PX)
    assert image.shape == (5 * PX + 2 * (BAR_PX + 2), 5 * PX, 3)
    bar = image[5 * PX + BAR_PX + 2 + 1 + BAR_PX // 2]  # the middle row of water's bar
    coloured = np.all(bar == RGB[ObservedClass.STATION_W], axis=1)
    assert coloured.sum() == round(0.5 * 5 * PX) and coloured[: coloured.sum()].all()
