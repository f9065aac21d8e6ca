"""The numeric point-mass trajectory against analytic answers, invariants and its step error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.formats.eng import parse_eng
from app.physics.atmosphere import Atmosphere
from app.physics.errors import ModelInputError
from app.physics.trajectory import (
    Airframe,
    Launch,
    ThrustCurve,
    WindTable,
    liftoff_time_s,
    simulate,
)

G = 9.80665
MOTORS = Path(__file__).resolve().parents[1] / "fixtures" / "motors"
AREA_54MM = np.pi * 0.056**2 / 4


def k450() -> ThrustCurve:
    [m] = parse_eng((MOTORS / "k450.eng").read_text())
    return ThrustCurve(np.array(m.time_s), np.array(m.thrust_n), m.propellant_kg)


def vacuum(mass_kg: float = 2.0) -> Airframe:
    return Airframe(mass_kg, 1e-3, drag_coefficient=0.0)


# -- drag-free analytic answers ----------------------------------------------------------


def test_vacuum_initial_velocity_matches_the_parabola() -> None:
    v0 = 150.0
    angles = np.array([0.0, 5.0, 20.0, 30.0, 45.0, 60.0, 75.0])
    r = simulate(angles, vacuum(), launch=Launch(initial_speed_ms=v0))
    theta = np.radians(angles)
    np.testing.assert_allclose(r.range_m, v0**2 * np.sin(2 * theta) / G, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(r.apogee_m_agl, (v0 * np.cos(theta)) ** 2 / (2 * G), rtol=1e-9)
    np.testing.assert_allclose(r.time_to_apogee_s, v0 * np.cos(theta) / G, rtol=1e-9)
    np.testing.assert_allclose(r.flight_time_s, 2 * v0 * np.cos(theta) / G, rtol=1e-9)
    # energy is conserved: it lands as fast as it left (to the linear interpolation in the
    # last step)
    np.testing.assert_allclose(r.impact_speed_ms, v0, rtol=1e-4)
    assert r.apogee_m_agl[0] == pytest.approx(v0**2 / (2 * G), rel=1e-12)


def test_vacuum_azimuth_points_the_impact() -> None:
    r = simulate([30.0], vacuum(), launch=Launch(initial_speed_ms=100.0, azimuth_deg=90.0))
    assert r.impact_east_m[0] == pytest.approx(100.0**2 * np.sin(np.radians(60)) / G)
    assert abs(r.impact_north_m[0]) < 1e-6
    r = simulate([30.0], vacuum(), launch=Launch(initial_speed_ms=100.0, azimuth_deg=180.0))
    assert r.impact_north_m[0] == pytest.approx(-(100.0**2) * np.sin(np.radians(60)) / G)


def test_impulsive_motor_matches_the_parabola_from_its_burnout_speed() -> None:
    # 200 kN for 1 ms on 2 kg: a near-impulsive kick to 100 m/s; no propellant to lose.
    kick = ThrustCurve(np.array([0.0, 0.001, 0.0010001]), np.array([2e5, 2e5, 0.0]), 0.0)
    r = simulate([0.0, 30.0, 45.0], vacuum(), thrust=kick, step_s=1e-4)
    v = r.burnout_speed_ms
    assert v[0] == pytest.approx(2e5 / 2.0 * 0.001, rel=2e-2)
    theta = np.radians(r.angle_deg)
    # The 5 cm flown during the kick is the only difference from the impulsive parabola.
    np.testing.assert_allclose(r.range_m[1:], v[1:] ** 2 * np.sin(2 * theta[1:]) / G, rtol=5e-4)
    assert r.apogee_m_agl[0] == pytest.approx(v[0] ** 2 / (2 * G), rel=5e-4)


def test_constant_thrust_with_burn_off_follows_the_rocket_equation() -> None:
    # Constant thrust and mass burning off in proportion to impulse: mdot = m_p / t_b, so
    # v(t) = (T / mdot) ln(m0 / m(t)) - g t on a vertical flight without drag.
    thrust, burn, dry, prop = 300.0, 2.0, 3.0, 1.0
    curve = ThrustCurve(np.array([0.0, burn, burn + 1e-6]), np.array([thrust, thrust, 0.0]), prop)
    r = simulate([0.0], vacuum(dry), thrust=curve, launch=Launch(rail_length_m=1.0))
    mdot = prop / burn
    expected = thrust / mdot * np.log((dry + prop) / dry) - G * burn
    # (the curve's 1 us ramp down to zero adds about 5e-5 m/s)
    assert r.burnout_speed_ms[0] == pytest.approx(expected, rel=1e-6)


def test_rail_exit_speed_is_sqrt_2_a_l() -> None:
    # No burn-off, no drag: constant acceleration along the rail, T/m - g cos(theta).
    thrust, mass, rail = 200.0, 4.0, 2.5
    curve = ThrustCurve(np.array([0.0, 3.0, 3.0001]), np.array([thrust, thrust, 0.0]), 0.0)
    angles = np.array([0.0, 10.0, 30.0])
    r = simulate(angles, vacuum(mass), thrust=curve, launch=Launch(rail_length_m=rail))
    accel = thrust / mass - G * np.cos(np.radians(angles))
    np.testing.assert_allclose(r.rail_exit_speed_ms, np.sqrt(2 * accel * rail), rtol=1e-9)


def test_max_mach_of_a_fast_start_is_its_launch_mach() -> None:
    atmosphere = Atmosphere()
    sound = float(atmosphere.speed_of_sound_ms(0.0))
    r = simulate([0.0], vacuum(), launch=Launch(initial_speed_ms=2 * sound))
    assert r.max_mach[0] == pytest.approx(2.0, rel=1e-9)


# -- drag ---------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(
    speed=st.floats(20.0, 400.0),
    angle=st.floats(1.0, 80.0),
    cd=st.floats(0.05, 2.0),
    mass=st.floats(0.5, 20.0),
)
def test_drag_only_shortens_range_and_apogee(
    speed: float, angle: float, cd: float, mass: float
) -> None:
    launch = Launch(initial_speed_ms=speed)
    free = simulate([angle], Airframe(mass, 0.005, 0.0), launch=launch)
    dragged = simulate([angle], Airframe(mass, 0.005, cd), launch=launch)
    assert dragged.range_m[0] < free.range_m[0]
    assert dragged.apogee_m_agl[0] < free.apogee_m_agl[0]


@settings(max_examples=10, deadline=None)
@given(angle=st.floats(0.0, 60.0), cd=st.floats(0.1, 1.5), dry=st.floats(2.0, 10.0))
def test_drag_only_shortens_a_powered_flight(angle: float, cd: float, dry: float) -> None:
    launch = Launch(rail_length_m=3.0)
    free = simulate([angle], Airframe(dry, AREA_54MM, 0.0), thrust=k450(), launch=launch)
    dragged = simulate([angle], Airframe(dry, AREA_54MM, cd), thrust=k450(), launch=launch)
    assert dragged.apogee_m_agl[0] < free.apogee_m_agl[0]
    assert dragged.range_m[0] <= free.range_m[0] + 1e-9


def test_range_curve_peaks_at_45_without_drag_and_lower_with_it() -> None:
    angles = np.arange(0.0, 61.0)
    launch = Launch(initial_speed_ms=200.0)
    free = simulate(angles, Airframe(2.0, 0.005, 0.0), launch=launch)
    assert angles[np.argmax(free.range_m)] == 45.0
    assert free.range_m.max() == pytest.approx(200.0**2 / G, rel=1e-9)
    dragged = simulate(angles, Airframe(2.0, 0.005, 0.5), launch=launch)
    assert dragged.range_m.max() < 0.8 * free.range_m.max()
    # A coasting body with drag does best launched flatter than 45 deg from horizontal,
    # i.e. further than 45 deg from vertical (the known result for projectiles).
    assert angles[np.argmax(dragged.range_m)] > 45.0
    # A powered rocket's gravity turn bends it over on its own: its best rail angle from
    # vertical is below 45 deg.
    powered = simulate(angles, Airframe(3.0, AREA_54MM, 0.5), thrust=k450(), launch=Launch(3.0))
    assert 25.0 <= angles[np.argmax(powered.range_m)] <= 45.0
    free_powered = simulate(
        angles, Airframe(3.0, AREA_54MM, 0.0), thrust=k450(), launch=Launch(3.0)
    )
    assert powered.range_m.max() < free_powered.range_m.max()


def test_thin_air_flies_further() -> None:
    airframe = Airframe(3.0, AREA_54MM, 0.6)
    low = simulate([20.0], airframe, thrust=k450(), launch=Launch(3.0, site_elevation_m=0.0))
    high = simulate([20.0], airframe, thrust=k450(), launch=Launch(3.0, site_elevation_m=2000.0))
    assert high.apogee_m_agl[0] > low.apogee_m_agl[0]
    assert high.range_m[0] > low.range_m[0]


def test_mach_table_of_a_constant_is_the_constant() -> None:
    constant = Airframe(3.0, AREA_54MM, 0.45)
    table = Airframe(
        3.0, AREA_54MM, 9.9, drag_mach=np.array([0.0, 0.8, 1.2, 3.0]), drag_cd=np.full(4, 0.45)
    )
    a = simulate([0.0, 10.0], constant, thrust=k450(), launch=Launch(3.0))
    b = simulate([0.0, 10.0], table, thrust=k450(), launch=Launch(3.0))
    np.testing.assert_allclose(a.range_m, b.range_m, rtol=1e-12)
    np.testing.assert_allclose(a.apogee_m_agl, b.apogee_m_agl, rtol=1e-12)


def test_transonic_drag_rise_lowers_the_apogee() -> None:
    flat = Airframe(2.0, AREA_54MM, 0.45)
    rise = Airframe(
        2.0,
        AREA_54MM,
        0.45,
        drag_mach=np.array([0.0, 0.8, 1.1, 2.0]),
        drag_cd=np.array([0.45, 0.45, 0.9, 0.7]),
    )
    a = simulate([0.0], flat, thrust=k450(), launch=Launch(3.0))
    assert a.max_mach[0] > 0.9  # the drag rise is reached
    b = simulate([0.0], rise, thrust=k450(), launch=Launch(3.0))
    assert b.apogee_m_agl[0] < a.apogee_m_agl[0]


# -- wind ---------------------------------------------------------------------------------


def test_wind_carries_a_vertical_coast_downwind_and_still_air_keeps_it_home() -> None:
    airframe = Airframe(1.0, 0.005, 0.5)
    launch = Launch(initial_speed_ms=100.0)
    calm = simulate([0.0], airframe, launch=launch)
    assert abs(calm.impact_east_m[0]) < 1e-9 and abs(calm.impact_north_m[0]) < 1e-9
    east_wind = WindTable(np.array([0.0, 5000.0]), np.array([5.0, 5.0]), np.array([0.0, 0.0]))
    windy = simulate([0.0], airframe, launch=launch, wind=east_wind)
    assert windy.impact_east_m[0] > 10.0
    assert abs(windy.impact_north_m[0]) < 1e-9


def test_a_powered_rocket_weathercocks_into_the_wind() -> None:
    # Thrust along the airspeed: after the rail, a west wind turns the nose west, so a
    # vertical launch goes upwind while the motor burns.
    west_wind = WindTable(np.array([0.0, 20_000.0]), np.array([6.0, 6.0]), np.array([0.0, 0.0]))
    r = simulate(
        [0.0], Airframe(3.0, AREA_54MM, 0.5), thrust=k450(), launch=Launch(3.0), wind=west_wind
    )
    assert r.impact_east_m[0] < -50.0


# -- the numerics -------------------------------------------------------------------------


def test_halving_the_step_moves_the_impact_by_less_than_a_tenth_of_a_percent() -> None:
    airframe = Airframe(3.0, AREA_54MM, 0.5)
    angles = np.array([0.0, 2.0, 5.0, 10.0, 20.0, 45.0, 60.0])
    wind = WindTable(np.array([0.0, 3000.0]), np.array([3.0, 10.0]), np.array([-2.0, 4.0]))
    kwargs = {"thrust": k450(), "launch": Launch(2.0, azimuth_deg=120.0), "wind": wind}
    coarse = simulate(angles, airframe, **kwargs)  # the default steps
    fine = simulate(angles, airframe, step_s=coarse.step_s / 2, coast_step_s=0.1, **kwargs)
    shift = np.hypot(
        coarse.impact_east_m - fine.impact_east_m, coarse.impact_north_m - fine.impact_north_m
    )
    assert np.all(shift < 1e-3 * fine.range_m[1:].min())
    assert np.all(np.abs(coarse.apogee_m_agl / fine.apogee_m_agl - 1) < 1e-3)
    np.testing.assert_allclose(coarse.rail_exit_speed_ms, fine.rail_exit_speed_ms, rtol=1e-4)


def test_the_vectorised_angles_match_single_flights() -> None:
    airframe = Airframe(3.0, AREA_54MM, 0.5)
    together = simulate([0.0, 15.0, 40.0], airframe, thrust=k450(), launch=Launch(3.0))
    # (the burn grid holds every angle's liftoff time, so the grids differ a little)
    for i, angle in enumerate((0.0, 15.0, 40.0)):
        alone = simulate([angle], airframe, thrust=k450(), launch=Launch(3.0))
        assert alone.range_m[0] == pytest.approx(together.range_m[i], rel=1e-5, abs=1e-9)
        assert alone.apogee_m_agl[0] == pytest.approx(together.apogee_m_agl[i], rel=1e-5)


def test_impulse_is_the_exact_integral_of_the_curve() -> None:
    curve = ThrustCurve(np.array([0.0, 1.0, 3.0]), np.array([0.0, 100.0, 50.0]), 2.0)
    # 0-1 s: 50 t^2; 1-3 s: 50 + 100 (t-1) - 12.5 (t-1)^2
    np.testing.assert_allclose(
        curve.impulse_ns_at([0.0, 0.5, 1.0, 2.0, 3.0, 9.0]),
        [0.0, 12.5, 50.0, 137.5, 200.0, 200.0],
    )
    assert curve.total_impulse_ns == 200.0
    np.testing.assert_allclose(curve.propellant_kg_at([0.0, 1.0, 3.0]), [2.0, 1.5, 0.0])


def test_liftoff_time_is_where_thrust_meets_weight() -> None:
    curve = ThrustCurve(np.array([0.0, 1.0]), np.array([0.0, 100.0]), 0.0)
    t = liftoff_time_s(curve, 5.0, np.array([0.0, 60.0]), G)
    np.testing.assert_allclose(t, [5.0 * G / 100.0, 2.5 * G / 100.0], rtol=1e-12)


# -- bad input ----------------------------------------------------------------------------


def test_a_motor_that_cannot_lift_the_rocket_is_an_error() -> None:
    with pytest.raises(ModelInputError) as info:
        simulate([0.0], Airframe(200.0, AREA_54MM, 0.5), thrust=k450(), launch=Launch(3.0))
    assert info.value.name == "thrust" and "cannot lift off" in info.value.message


@pytest.mark.parametrize("angle", [-1.0, 90.5, float("nan")])
def test_angles_outside_0_90_are_refused(angle: float) -> None:
    with pytest.raises(ModelInputError) as info:
        simulate([angle], vacuum(), launch=Launch(initial_speed_ms=10.0))
    assert info.value.name == "angles_deg"


def test_bad_airframe_and_launcher_are_refused() -> None:
    with pytest.raises(ModelInputError, match="drag_coefficient"):
        Airframe(1.0, 0.01, -0.1)
    with pytest.raises(ModelInputError, match="rail_length_m"):
        Launch(rail_length_m=-1.0)
    with pytest.raises(ModelInputError, match="Mach numbers must increase"):
        Airframe(1.0, 0.01, 0.5, np.array([0.0, 1.0, 0.5]), np.array([0.5, 0.6, 0.7]))
    with pytest.raises(ModelInputError, match="thrust"):
        simulate([0.0], vacuum())


def test_agrees_with_scipy_on_a_powered_flight_with_drag() -> None:
    """An independent integration: the same equations in 2-D (range, height) written here
    and solved by scipy's DOP853 at tight tolerance, piece by piece between thrust points."""
    from scipy.integrate import solve_ivp

    atmosphere = Atmosphere()
    curve = k450()
    dry, area, cd, v0, theta = 3.0, AREA_54MM, 0.5, 30.0, np.radians(10.0)
    total = curve.total_impulse_ns

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        x, z, vx, vz = y
        # the impulse so far, integrated here by the trapezoid of the exact linear pieces
        ts = np.append(curve.time_s[curve.time_s < t], min(t, curve.burn_time_s))
        fs = np.interp(ts, curve.time_s, curve.thrust_n)
        burnt = float(np.sum(0.5 * (fs[1:] + fs[:-1]) * np.diff(ts))) / total
        mass = dry + curve.propellant_mass_kg * (1.0 - burnt)
        thrust = np.interp(t, curve.time_s, curve.thrust_n, right=0.0)
        speed = np.hypot(vx, vz)
        rho = float(atmosphere.density(z))
        drag = 0.5 * rho * cd * area * speed / mass
        push = thrust / mass / speed
        return np.array([vx, vz, (push - drag) * vx, (push - drag) * vz - G])

    def ground(t: float, y: np.ndarray) -> float:
        return float(y[1])

    def summit(t: float, y: np.ndarray) -> float:
        return float(y[3])

    ground.terminal = True  # type: ignore[attr-defined]
    ground.direction = -1  # type: ignore[attr-defined]
    summit.direction = -1  # type: ignore[attr-defined]
    y = np.array([0.0, 0.0, v0 * np.sin(theta), v0 * np.cos(theta)])
    top = 0.0
    nodes = [*curve.time_s, 400.0]
    for t0, t1 in zip(nodes, nodes[1:], strict=False):
        sol = solve_ivp(
            rhs, (t0, t1), y, method="DOP853", rtol=1e-11, atol=1e-9, events=(ground, summit)
        )
        if sol.y_events[1].size:
            top = float(sol.y_events[1][0][1])
        if sol.status == 1:
            impact_x = float(sol.y_events[0][0][0])
            break
        y = sol.y[:, -1]
    r = simulate([10.0], Airframe(dry, area, cd), thrust=curve, launch=Launch(initial_speed_ms=v0))
    assert r.range_m[0] == pytest.approx(impact_x, rel=2e-6)  # default steps: 7e-7
    assert r.apogee_m_agl[0] == pytest.approx(top, rel=1e-6)
