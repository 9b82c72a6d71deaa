"""Analysis layer: log format check, metrics on a synthetic log with known answers, figures."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from compliant_walk.analysis import metrics, series
from compliant_walk.analysis.figures import write_figures
from compliant_walk.analysis.geometry import convex_hull_2d, signed_distance_to_hull, signed_distances_to_hulls
from compliant_walk.analysis.log_format import REQUIRED_KEYS, check_log
from compliant_walk.robot import names

DT = 0.002  # s, control period
T_END = 4.0  # s
CORNER_OFFSETS = np.array([[0.125, 0.075], [0.125, -0.075], [-0.125, -0.075], [-0.125, 0.075]])  # m, 0.25 x 0.15
RIGHT_KNEE = names.JOINTS.index("right_knee")


def _ramp(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    return np.clip((t - t0) / (t1 - t0), 0.0, 1.0)


def synthetic_log(*, board: bool = False, cop_outside: bool = False) -> dict[str, np.ndarray]:
    """4 s log with known answers.

    Phases: double support 0-1 s, left support 1-2 s, double 2-2.6 s, right support 2.6-3.6 s,
    double 3.6-4 s. The left foot slides 5 mm in x at 1.0-1.5 s (within its stance); the
    right foot lands at 2.0 s and settles 20 mm within 0.2 s (ignored as touchdown settling).
    CoP: foot centre + (0.05, 0.02) m in left support (margin 0.055 m), right centre +
    (0.10, 0) m in right support (margin 0.025 m; with cop_outside + (0.20, 0) m: -0.075 m).
    """
    t = np.arange(int(round(T_END / DT))) * DT
    n = len(t)
    support = np.zeros(n, dtype=int)
    support[(t >= 1.0) & (t < 2.0)] = 1
    support[(t >= 2.6) & (t < 3.6)] = 2
    lift = lambda t0, t1: 0.1 * np.sin(np.pi * _ramp(t, t0, t1))  # noqa: E731
    left = np.stack([0.005 * _ramp(t, 1.0, 1.5) + 0.4 * _ramp(t, 2.6, 3.6), np.full(n, 0.15), lift(2.6, 3.6)], 1)
    right = np.stack([0.2 * _ramp(t, 1.0, 2.0) + 0.02 * _ramp(t, 2.0, 2.2), np.full(n, -0.15), lift(1.0, 2.0)], 1)
    corners = np.zeros((n, 8, 3))
    for foot, centre in enumerate((left, right)):
        corners[:, 4 * foot : 4 * foot + 4] = centre[:, None, :]
        corners[:, 4 * foot : 4 * foot + 4, :2] += CORNER_OFFSETS
    if board:
        corners[t >= 2.0, :, 2] += 0.07
    feet = np.stack([series.foot_supporting({"support": support}, f) for f in (0, 1)], 1)
    supporting = np.repeat(feet, 4, axis=1)
    origin = np.where(feet[:, :1] & feet[:, 1:], 0.5 * (left + right), np.where(feet[:, :1], left, right))
    origin[:, 2] = 0.0
    cop = np.full((n, 3), np.nan)
    cop[t < 1.0] = 0.5 * (left + right)[t < 1.0]
    cop[support == 1] = left[support == 1] + [0.05, 0.02, 0.0]
    cop[support == 2] = right[support == 2] + [0.20 if cop_outside else 0.10, 0.0, 0.0]
    few = (t >= 3.6) & (t < 3.7)  # only 2 corners supporting: ignored even with a far CoP
    supporting[few] = False
    supporting[few, 4:6] = True
    cop[few] = [1.0, 0.6, 0.0]
    cop[:, 2] = 0.0
    com = np.stack([np.linspace(0.0, 0.3, n), np.linspace(0.0, -0.02, n), np.full(n, 0.76)], 1)
    com_est = com - origin + [0.0, 0.0, 0.002]
    com_des = com_est + [0.003, 0.004, 0.0]
    com_des[500] = com_est[500] + [0.03, 0.04, 0.0]
    f_true = np.where(supporting, 150.0, 0.0)
    f_des = np.where(supporting, f_true + 5.0, 100.0)
    light = (t >= 1.0) & (t < 1.1)  # supporting corner under 1 N: excluded
    f_true[light, 0], f_des[light, 0] = 0.5, 50.0
    tau = np.tile(30.0 * np.sin(2 * np.pi * 0.1 * t)[:, None], (1, 12))
    tau[t >= 2.0 - 1e-9, RIGHT_KNEE] += 7.0
    tilt = np.radians(3.0) * np.sin(np.pi * t / 4.0)
    quat = np.stack([np.cos(tilt / 2), np.sin(tilt / 2), np.zeros(n), np.zeros(n)], 1)
    ctrl_us = np.full(n, 50.0)
    ctrl_us[700] = 500.0
    log = {
        "time": t, "support": support, "step_index": (t >= 2.0).astype(int) + (t >= 3.6),
        "com_desired": com_des, "com_estimated": com_est, "support_origin_world": origin,
        "com_true_world": com, "cop_desired": np.nan_to_num(cop - origin), "cop_true_world": cop,
        "tau_desired": tau, "tau_applied": np.roll(tau, 1, axis=0) + 0.5,
        "corner_force_desired": f_des, "corner_force_true": f_true, "corner_pos_world": corners,
        "supporting_corners": supporting, "q": np.zeros((n, 12)), "qd": np.zeros((n, 12)),
        "base_pos": com + [0.0, 0.0, 0.1], "base_quat": quat, "controller_time_us": ctrl_us,
        "footstep_plan": np.array([[0.2, -0.15, 0.0], [0.4, 0.15, 0.0]]), "footstep_side": np.array([1, 0]),
        "joint_names": np.array(names.JOINTS), "corner_names": np.array(names.CORNER_SITES),
        "scenario": np.array("synthetic"), "control_period": np.array(DT), "physics_dt": np.array(0.001),
    }
    if board:
        angle = -5.0 + 10.0 * _ramp(t, 1.2, 1.5) - 10.0 * _ramp(t, 3.0, 3.3)
        log["board_angle_deg"] = angle
        log["board_axis_world"] = np.array([[0.2, -0.45, 0.07], [0.2, 0.45, 0.07]])
        log["board_corners_world"] = np.array([[-0.4, -0.45, 0.0], [0.8, -0.45, 0.0], [0.8, 0.45, 0.0], [-0.4, 0.45, 0.0]])
        log["terrain_type"] = np.array("rocker")
        rpy = np.zeros((n, 2, 3))
        rpy[:, :, 1] = -angle[:, None] * feet
        log["sole_rpy_deg"] = rpy
    return log


RECT = CORNER_OFFSETS


@pytest.mark.parametrize(
    ("point", "expected"),
    [((0.0, 0.0), 0.075), ((0.1, 0.0), 0.025), ((0.05, 0.06), 0.015), ((0.125, 0.0), 0.0),
     ((0.2, 0.0), -0.075), ((0.0, -0.1), -0.025), ((0.2, 0.1), -np.hypot(0.075, 0.025))],
)
def test_signed_distance_rectangle(point: tuple[float, float], expected: float) -> None:
    """Inside positive, outside negative, exact to 1e-12 m, in any vertex order, with interior points."""
    assert signed_distance_to_hull(point, RECT) == pytest.approx(expected, abs=1e-12)
    shuffled = np.vstack([RECT[[2, 0, 3, 1]], [[0.0, 0.0], [0.05, -0.02]]])
    assert signed_distance_to_hull(point, shuffled) == pytest.approx(expected, abs=1e-12)


def test_signed_distance_matches_reference_on_random_hulls() -> None:
    """Vectorised pair-edge method agrees with hull-then-edges to 1e-9 m on random sets of 3-8 points."""
    rng = np.random.default_rng(0)
    for m in range(3, 9):
        sets = rng.uniform(-0.3, 0.3, (200, m, 2))
        pts = rng.uniform(-0.4, 0.4, (200, 2))
        got = signed_distances_to_hulls(pts, sets)
        for p, s, g in zip(pts, sets, got, strict=True):
            hull = convex_hull_2d(s)
            a, b = hull, np.roll(hull, -1, axis=0)
            d = b - a
            cross = d[:, 0] * (p[1] - a[:, 1]) - d[:, 1] * (p[0] - a[:, 0])  # >= 0 inside a CCW hull
            tt = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
            dist = np.min(np.linalg.norm(p - (a + tt[:, None] * d), axis=1))
            assert g == pytest.approx(dist if np.all(cross >= 0) else -dist, abs=1e-9)


def test_check_log_accepts_synthetic_and_names_problems() -> None:
    """A complete log passes; a missing key and a bad shape are named in the ValueError."""
    log = synthetic_log(board=True)
    check_log(log)
    assert set(REQUIRED_KEYS) <= set(log)
    with pytest.raises(ValueError, match="com_desired"):
        check_log({k: v for k, v in log.items() if k != "com_desired"})
    with pytest.raises(ValueError, match="tau_desired"):
        check_log({**log, "tau_desired": np.zeros((len(log["time"]), 10))})
    with pytest.raises(ValueError, match="board_angle_deg"):
        check_log({**log, "board_angle_deg": np.zeros(3)})


def test_metrics_recover_known_answers() -> None:
    """Each metric of the synthetic log matches its construction (tolerances stated inline)."""
    log = synthetic_log()
    n = len(log["time"])
    assert metrics.distance_forward(log) == pytest.approx(0.3, abs=1e-12)
    assert metrics.lateral_drift(log) == pytest.approx(-0.02, abs=1e-12)
    assert metrics.com_drift_max(log) == pytest.approx(np.hypot(0.3, 0.02), abs=1e-12)
    assert metrics.com_error_max(log) == pytest.approx(0.05, abs=1e-12)
    assert metrics.com_error_rms(log) == pytest.approx(np.sqrt(((n - 1) * 0.005**2 + 0.05**2) / n), abs=1e-12)
    assert metrics.com_estimate_error_rms(log) == pytest.approx(0.002, abs=1e-12)
    assert metrics.cop_margin_planned_min(log) == pytest.approx(0.025, abs=1e-9)
    assert metrics.cop_margin_planned_min(synthetic_log(cop_outside=True)) == pytest.approx(-0.075, abs=1e-9)
    # physical polygon (feet bearing > 20 N): unload the 2-corner rows, whose far CoP is synthetic
    physical = synthetic_log(cop_outside=True)
    physical["corner_force_true"][(physical["time"] >= 3.6) & (physical["time"] < 3.7)] = 0.0
    assert metrics.cop_margin_min(physical) == pytest.approx(-0.075, abs=1e-9)
    unloaded_right = synthetic_log()
    unloaded_right["corner_force_true"][:, 4:] = 0.0  # right foot in the air: its single support has no polygon
    loaded_only = unloaded_right["supporting_corners"] & (unloaded_right["corner_force_true"] > 0)
    planned_loaded = metrics.cop_margin_planned_min({**unloaded_right, "supporting_corners": loaded_only})
    assert metrics.cop_margin_min(unloaded_right) == pytest.approx(planned_loaded, abs=1e-9)
    assert metrics.corner_force_error_rms(log) == pytest.approx(5.0, abs=1e-9)
    assert metrics.foot_slip_max(log) == pytest.approx(0.005, abs=1e-9)  # 20 mm settling ignored
    assert metrics.torque_jump_max(log) == pytest.approx(7.0, abs=0.05)  # + smooth change <= 0.04 N m/cycle
    assert metrics.torque_max(log) == pytest.approx(37.0, abs=1e-3)
    assert metrics.trunk_tilt_max_deg(log) == pytest.approx(3.0, abs=1e-6)
    assert metrics.controller_time_us(log) == {"median": 50.0, "p99": 50.0, "max": 500.0}
    assert metrics.max_terrain_height_reached(log) == pytest.approx(0.0, abs=1e-12)


def test_board_metrics() -> None:
    """Board from -5 to +5 deg and back: 2 tips; a 0.6 deg wobble: 0 tips; 7 cm board height."""
    log = synthetic_log(board=True)
    assert metrics.board_angle_min_deg(log) == pytest.approx(-5.0)
    assert metrics.board_angle_max_deg(log) == pytest.approx(5.0)
    assert metrics.board_tip_count(log) == 2
    assert metrics.max_terrain_height_reached(log) == pytest.approx(0.07, abs=1e-12)
    start, end = series.board_rocking_interval(log)
    assert start == pytest.approx(1.215, abs=2 * DT) and end == pytest.approx(3.285, abs=2 * DT)
    wobble = {**log, "board_angle_deg": 0.3 * np.sin(log["time"])}
    assert metrics.board_tip_count(wobble) == 0


@pytest.mark.parametrize("rows", [0, 1])
def test_metrics_undefined_on_short_logs(rows: int) -> None:
    """Every metric returns None (controller time: a dict of None) on an empty or 1-row log."""
    log = {k: (v[:rows] if np.ndim(v) and len(v) == len(synthetic_log()["time"]) else v)
           for k, v in synthetic_log(board=True).items()}
    for name, metric in {**metrics.METRICS, **metrics.BOARD_METRICS}.items():
        value = metric(log)
        assert value is None or value == {"median": None, "p99": None, "max": None}, name


def _result(log: dict[str, np.ndarray] | None) -> SimpleNamespace:
    gait = SimpleNamespace(steps=10, step_length_m=0.2)
    return SimpleNamespace(scenario=SimpleNamespace(name="synthetic", gait=gait), log=log, fell=False,
                           fall_time=None, steps_completed=2, sim_time=4.0, wall_time_s=0.5,
                           interrupted=False, error=None)


def _turned(log: dict, foot: int, angle_deg: np.ndarray) -> dict:
    """``log`` with ``foot``'s corners turned about its sole centre by ``angle_deg`` (N,) [deg]."""
    corners = np.array(log["corner_pos_world"], dtype=float)
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    part = corners[:, 4 * foot:4 * foot + 4, :2]
    centre = part.mean(axis=1, keepdims=True)
    rel = part - centre
    part[:] = centre + np.stack([c[:, None] * rel[..., 0] - s[:, None] * rel[..., 1],
                                 s[:, None] * rel[..., 0] + c[:, None] * rel[..., 1]], -1)
    return {**log, "corner_pos_world": corners}


def test_foot_turn_is_the_largest_turn_of_a_supporting_foot_within_its_stance() -> None:
    """The left foot supports from 0 to 2.6 s: turned 8 deg over 1.5-1.8 s it reads 8 deg (1e-9);
    a turn within the first SLIP_SETTLE_S of a stance (the right foot, 2.0-2.2 s) is settling."""
    log = synthetic_log()
    t = log["time"]
    assert metrics.foot_turn_max_deg(log) == pytest.approx(0.0, abs=1e-9)
    turned = _turned(log, 0, 8.0 * np.clip((t - 1.5) / 0.3, 0.0, 1.0))
    assert metrics.foot_turn_max_deg(turned) == pytest.approx(8.0, abs=1e-9)
    settling = _turned(log, 1, 6.0 * np.clip((t - 2.0) / 0.2, 0.0, 1.0))
    assert metrics.foot_turn_max_deg(settling) == pytest.approx(0.0, abs=1e-9)


def test_summarize_keys_and_json() -> None:
    """summary.json has exactly the agreed keys, is strict JSON, and carries the run's facts."""
    base = {"scenario", "fell", "fall_time", "steps_completed", "steps_planned", "sim_time", "distance_forward",
            "com_error_rms", "com_error_max", "com_estimate_error_rms", "cop_margin_min", "cop_margin_planned_min",
            "corner_force_error_rms",
            "foot_slip_max", "foot_turn_max_deg", "torque_jump_max", "torque_max", "controller_time_us", "real_time_factor",
            "com_drift_max", "trunk_tilt_max_deg", "interrupted", "error", "lateral_drift",
            "max_terrain_height_reached", "sensor_faults", "safe_mode_time", "safe_mode_reason",
            "odometry_error_final", "odometry_error_max",
            "mean_speed_m_s", "cop_desired_margin_min", "cop_desired_inside_fraction", "goal_error",
            "yaw_error_deg", "feet_yaw_error_deg", "command_windows"}
    board = {"board_angle_min_deg", "board_angle_max_deg", "board_tip_count"}
    flat = metrics.summarize(_result(synthetic_log()))
    assert set(flat) == base
    json.dumps(flat, allow_nan=False)
    assert flat["real_time_factor"] == pytest.approx(8.0)
    assert flat["steps_planned"] == 10 and flat["scenario"] == "synthetic"
    assert flat["foot_slip_max"] == pytest.approx(0.005, abs=1e-9)
    rocker = metrics.summarize(_result(synthetic_log(board=True)))
    assert set(rocker) == base | board and rocker["board_tip_count"] == 2
    empty = metrics.summarize(_result(None))
    json.dumps(empty, allow_nan=False)
    assert empty["distance_forward"] is None and empty["cop_margin_min"] is None


def test_write_figures(tmp_path) -> None:
    """Four PNGs for a flat run; foot_adaptation.png only with board angle and sole attitudes."""
    four = {"com.png", "topview.png", "torques_right_leg.png", "corner_forces_right_foot.png"}
    flat = write_figures(synthetic_log(), tmp_path / "flat", title="synthetic level")
    assert {p.name for p in flat} == four
    rocker = write_figures(synthetic_log(board=True), tmp_path / "rocker", title="synthetic rocker")
    assert {p.name for p in rocker} == four | {"foot_adaptation.png"}
    no_rpy = {k: v for k, v in synthetic_log(board=True).items() if k != "sole_rpy_deg"}
    assert {p.name for p in write_figures(no_rpy, tmp_path / "no_rpy")} == four
    for path in flat + rocker:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_plot_decimation_stride() -> None:
    """At most 5000 points per line."""
    assert series.stride(100) == 1
    assert series.stride(30_000) == 6 and len(range(0, 30_000, series.stride(30_000))) <= 5000
