"""Layers from apogee to the ground with the main deployment on a boundary."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.physics.errors import ModelInputError
from app.physics.layers import DescentFlight, make_layers

FT = 0.3048


def test_spreadsheet_layers() -> None:
    layers = make_layers(750 * FT, 24_000 * FT, 100 * FT, 1_000 * FT)
    assert layers.count == 240
    np.testing.assert_allclose(layers.thickness_m, 100 * FT)
    assert layers.top_m_amsl[0] == pytest.approx(24_750 * FT)
    assert layers.bottom_m_amsl[-1] == pytest.approx(750 * FT)
    assert int(layers.under_main.sum()) == 10
    # Contiguous: each layer's bottom is the next one's top.
    np.testing.assert_array_equal(layers.bottom_m_amsl[:-1], layers.top_m_amsl[1:])


def test_deployment_splits_a_layer_and_the_last_layer_is_short() -> None:
    layers = make_layers(0.0, 1050.0, 100.0, 333.0)
    boundaries = np.append(layers.top_m_amsl, layers.bottom_m_amsl[-1])
    assert 333.0 in boundaries.tolist()
    assert layers.count == 12  # 11 cut by 100 m (last one 50 m) + the split at 333 m
    assert layers.thickness_m.sum() == pytest.approx(1050.0)
    assert layers.thickness_m[-1] == pytest.approx(50.0)
    assert np.all(layers.top_m_amsl[layers.under_main] <= 333.0)
    assert np.all(layers.bottom_m_amsl[~layers.under_main] >= 333.0)


def test_ejection_at_apogee_and_no_main() -> None:
    assert make_layers(0.0, 1000.0, 30.48, 1000.0).under_main.all()
    assert not make_layers(0.0, 1000.0, 30.48, None).under_main.any()


@pytest.mark.parametrize("layer_ft", [9.9, 1000.1, 0.0])
def test_layer_thickness_outside_10_to_1000_ft(layer_ft: float) -> None:
    with pytest.raises(ModelInputError) as info:
        make_layers(0.0, 1000.0, layer_ft * FT)
    assert info.value.name == "layer_m"


def test_apogee_below_main_deployment() -> None:
    with pytest.raises(ModelInputError) as info:
        DescentFlight(site_elevation_m=0.0, apogee_m_agl=300.0, main_deploy_m_agl=400.0)
    assert info.value.name == "main_deploy_m_agl"


# No deadline: the machine is shared and a slow example is not a wrong one.
@settings(deadline=None)
@given(
    apogee=st.floats(50.0, 20_000.0),
    layer=st.floats(10 * FT, 1000 * FT),
    deploy_share=st.floats(0.0, 1.0),
    site=st.floats(-100.0, 3000.0),
)
def test_layers_cover_the_descent(
    apogee: float, layer: float, deploy_share: float, site: float
) -> None:
    deploy = apogee * deploy_share
    layers = make_layers(site, apogee, layer, deploy)
    assert layers.thickness_m.sum() == pytest.approx(apogee, rel=1e-9)
    assert np.all(layers.thickness_m > 0)
    assert np.all(layers.thickness_m <= layer + 1e-6)
    boundaries = np.append(layers.top_m_amsl, layers.bottom_m_amsl[-1]) - site
    assert np.min(np.abs(boundaries - deploy)) < 1e-3  # snapped within a millimetre
