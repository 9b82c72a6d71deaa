"""``compliant-walk view`` steers the dynamic gait with the arrow keys (viewer/steering.py): the
key mapping, tested without a display (GLFW key codes as the passive viewer's key_callback
gets them), each command clamped to the gait's limits and handed over once."""

from __future__ import annotations

import pytest

from compliant_walk.controller.planning.velocity_planner import CommandLimits
from compliant_walk.viewer.steering import (
    KEY_DOWN,
    KEY_LEFT,
    KEY_RIGHT,
    KEY_UP,
    SPEED_STEP_M_S,
    YAW_STEP_DEG_S,
    KeySteering,
)

LIMITS = CommandLimits(forward_m_s=0.5, backward_m_s=0.25, sideways_m_s=0.2, yaw_rate_deg_s=12.0)


def test_the_key_codes_are_glfws_arrows():
    glfw = pytest.importorskip("glfw")
    assert (KEY_RIGHT, KEY_LEFT, KEY_DOWN, KEY_UP) == (glfw.KEY_RIGHT, glfw.KEY_LEFT, glfw.KEY_DOWN, glfw.KEY_UP)


def test_up_and_down_change_the_speed_left_and_right_the_turn():
    keys = KeySteering(LIMITS)
    assert keys.take() is None
    assert keys.on_key(KEY_UP) and keys.take() == pytest.approx((SPEED_STEP_M_S, 0.0, 0.0))
    assert keys.take() is None  # handed over once
    keys.on_key(KEY_LEFT)
    assert keys.take() == pytest.approx((SPEED_STEP_M_S, 0.0, YAW_STEP_DEG_S))  # Left turns left
    keys.on_key(KEY_RIGHT)
    keys.on_key(KEY_DOWN)
    assert keys.take() == pytest.approx((0.0, 0.0, 0.0))  # back to standing


def test_the_keys_stop_at_the_gaits_limits_and_ignore_other_keys():
    keys = KeySteering(LIMITS)
    for _ in range(10):
        keys.on_key(KEY_DOWN)
        keys.on_key(KEY_RIGHT)
    assert keys.take() == pytest.approx((-LIMITS.backward_m_s, 0.0, -LIMITS.yaw_rate_deg_s))
    assert not keys.on_key(ord("A")) and keys.take() is None


def test_the_live_viewer_hands_a_key_command_to_the_controller_after_a_cycle():
    """The window's thread only records the key; the loop's after_cycle calls controller.command."""
    from types import SimpleNamespace

    from compliant_walk.viewer.live import LiveViewer

    given = []
    viewer = LiveViewer()
    viewer.plant = SimpleNamespace(time_s=1.0)
    viewer.controller = SimpleNamespace(command=lambda *v: given.append(v))
    viewer.steering = KeySteering(LIMITS)
    viewer.next_refresh = float("inf")  # no window to refresh
    assert viewer.after_cycle(1.0) and given == []
    viewer.steering.on_key(KEY_UP)
    assert viewer.after_cycle(1.0) and given == [pytest.approx((SPEED_STEP_M_S, 0.0, 0.0))]
    assert viewer.after_cycle(1.0) and len(given) == 1
