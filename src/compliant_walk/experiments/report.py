"""``report.md`` of ``compliant-walk reproduce``: the paper against our runs, and every figure.

:func:`compare` turns the runs' summaries into the rows of the "paper vs ours" table, each
with a verdict ("agrees", "differs", or "n/a" when the run or the number is missing), the
rule that decided it, and, where we differ, a sentence saying so plainly.
:func:`write_report` writes the Markdown, with figures embedded by relative path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from compliant_walk.outputs.run_files import FIGURES_DIR, SEQUENCE_FILE, VIDEO_FILE

REPORT_FILE = "report.md"
PAPER_COM_ERROR_M = 0.03
"""m: the paper's steady-state CoM error on hardware (III-A)."""
DRIFT_MIN_M = 0.005
"""m: the least sideways CoM displacement that counts as a lateral drift, and
:data:`DRIFT_OVER_LEVEL` the least multiple of the level walk's. The paper puts its
footprints' drift down to the board ("the unanticipated slope"), so a drift must be the
board's: clearly more than the same gait drifts on level ground (3 times), and not lost
in the foot placement (half a centimetre: foot slip on level ground reaches 5.8 mm)."""
DRIFT_OVER_LEVEL = 3.0
CLIMB_HEIGHT_M = 0.04
"""m: sole height that counts as having climbed onto the board (its axis is 0.07 m high)."""
CORNER_FORCE_RMS_N = 15.0
"""N: RMS corner-force error we count as tracking, a fifth of a corner's standing load (62.25 kg g / 8 = 76 N)."""
PAPER_BOARD_TIPS = 2
"""The paper's board "rocked the slope two times" (Fig. 12)."""
FIGURE_ORDER = (SEQUENCE_FILE, "com.png", "topview.png", "torques_right_leg.png", "corner_forces_right_foot.png",
                "foot_adaptation.png")

Summary = Mapping[str, Any]


@dataclass(frozen=True)
class Comparison:
    """One row of the paper-vs-ours table."""

    quantity: str
    experiment: str
    paper: str
    ours: str
    verdict: str
    judged_by: str
    remark: str = ""


def _cm(x: float) -> str:
    return f"{100 * x:.2f} cm"


def _num(s: Summary | None, key: str) -> float | None:
    v = None if s is None else s.get(key)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def _times(n: int) -> str:
    return {1: "once", 2: "twice"}.get(n, f"{n} times")


def _verdict(ok: bool | None) -> str:
    return "n/a" if ok is None else ("agrees" if ok else "differs")


def _walk(s: Summary) -> str:
    steps = f"{s.get('steps_completed')}/{s.get('steps_planned')} steps"
    if s.get("fell"):
        t = _num(s, "fall_time")
        return f"fell{f' at t = {t:.1f} s' if t is not None else ''} after {steps}"
    return f"no fall, {steps}"


def climbed(s: Summary | None) -> bool | None:
    """Whether a run stood on ground at least :data:`CLIMB_HEIGHT_M` high and did not fall (None: unknown)."""
    h = _num(s, "max_terrain_height_reached")
    return None if s is None or h is None else (h >= CLIMB_HEIGHT_M and not s.get("fell"))


def _com_row(s: Summary | None) -> Comparison:
    rms, mx = _num(s, "com_error_rms"), _num(s, "com_error_max")
    ok = None if mx is None else mx <= PAPER_COM_ERROR_M
    ours = "n/a" if rms is None or mx is None else f"RMS {_cm(rms)}, max {_cm(mx)}"
    if ok is False:
        remark = f"Our CoM error on level ground reaches {_cm(mx)}, more than the paper's 3 cm."
    elif ok and rms:
        remark = (f"Ours is about {PAPER_COM_ERROR_M / rms:.0f} times smaller (RMS) than the paper's hardware error: "
                  "our simulated plant matches the controller's model and its sensing is exact.")
    else:
        remark = ""
    return Comparison("CoM steady-state error", "III-A", "3 cm (hardware)", ours, _verdict(ok),
                      "max horizontal distance of estimated from desired CoM <= 3 cm", remark)


def _fall_row(section: str, s: Summary | None) -> Comparison:
    if s is None:
        return Comparison("Fall or not", section, "no fall", "not run", "n/a", "did not fall")
    remark = f"Ours {_walk(s)} in {section}, where the paper's robot did not fall." if s.get("fell") else ""
    return Comparison("Fall or not", section, "no fall", _walk(s), _verdict(not s.get("fell")), "did not fall", remark)


def _static_fall_row(s: Summary | None) -> Comparison:
    up = climbed(s)
    remark = ""
    if up:
        remark = ("Ours walked along the axis with the static gait without falling, "
                  "where the paper's static gait failed to climb the board.")
    return Comparison("Fall or not", "III-C, static gait", "failed to climb", "not run" if s is None else _walk(s),
                      _verdict(None if up is None else not up), "fell, or did not climb", remark)


def _board_row(s: Summary | None) -> Comparison:
    tips, lo, hi = _num(s, "board_tip_count"), _num(s, "board_angle_min_deg"), _num(s, "board_angle_max_deg")
    if tips is None or lo is None or hi is None:
        return Comparison("Board rocked", "III-B", "twice", "n/a", "n/a", "limit-to-limit tips = 2")
    n = int(tips)
    ours = f"tipped {_times(n) if n else 'never'}, {lo:.1f} to {hi:.1f} deg"
    remark = "" if n == PAPER_BOARD_TIPS else (f"Our board tipped limit to limit {_times(n)} "
                                               f"(between {lo:.1f} and {hi:.1f} deg); the paper's rocked twice.")
    return Comparison("Board rocked", "III-B", "twice", ours, _verdict(n == PAPER_BOARD_TIPS),
                      "limit-to-limit tips = 2", remark)


def _drift_row(s: Summary | None, level: Summary | None) -> Comparison:
    rule = (f"sideways CoM displacement, start to end, either way >= {_cm(DRIFT_MIN_M)} and "
            f">= {DRIFT_OVER_LEVEL:.0f} x the level walk's")
    d = _num(s, "lateral_drift")
    if d is None:
        return Comparison("Lateral drift", "III-B", "footprints drift laterally", "n/a", "n/a", rule)
    ref = _num(level, "lateral_drift")
    ours = f"{_cm(abs(d))} to the {'left' if d > 0 else 'right'}" + (f" (level: {_cm(abs(ref))})" if ref is not None else "")
    least = max(DRIFT_MIN_M, DRIFT_OVER_LEVEL * abs(ref)) if ref is not None else DRIFT_MIN_M
    ok = abs(d) >= least
    remark = "" if ok else (f"Ours drifted only {_cm(abs(d))} sideways, less than the {_cm(least)} we count as the "
                            "board's drift.")
    return Comparison("Lateral drift", "III-B", "footprints drift laterally", ours, _verdict(ok), rule, remark)


def _climb_row(s: Summary | None, timed: Summary | None) -> Comparison:
    up, h = climbed(s), _num(s, "max_terrain_height_reached")
    if up is None or h is None:
        return Comparison("Static gait climbs along the axis", "III-C, static gait", "no", "n/a", "n/a", "")
    remark = ""
    if up:
        remark = "Our static gait climbed onto the board and did not fall, where the paper's failed to climb."
        timed_up = climbed(timed)
        if timed_up is False:
            remark += (" Our swing ends at the touchdown its observer feels; with the paper's timing (a swing ends "
                       'when its time is up: [controller] touchdown = "time", `rocker-along-static-time`) the same '
                       f"walk {_ours_climb(timed)}: that timing is what differs.")
        elif timed_up:
            remark += (" It climbs with the paper's touchdown timing too (`rocker-along-static-time`), so the timing "
                       "is not what differs.")
    return Comparison("Static gait climbs along the axis", "III-C, static gait", "no", _ours_climb(s),
                      _verdict(not up), f"stood >= {_cm(CLIMB_HEIGHT_M)} high without falling", remark)


def _ours_climb(s: Summary) -> str:
    h = round(_num(s, "max_terrain_height_reached") or 0.0, 4) + 0.0  # + 0.0: no "-0.00 cm"
    if climbed(s):
        return f"yes: stood {_cm(h)} high, no fall"
    t = _num(s, "fall_time")
    fell = f", fell at t = {t:.1f} s" if s.get("fell") and t is not None else (", fell" if s.get("fell") else "")
    return f"no: highest ground stood on {_cm(h)}{fell}"


def _timed_climb_row(s: Summary | None) -> Comparison:
    up = climbed(s)
    where = "III-C, static gait, touchdown by time"
    if up is None or _num(s, "max_terrain_height_reached") is None:
        return Comparison("Static gait climbs along the axis", where, "no", "n/a", "n/a", "")
    remark = "" if not up else ("With the paper's touchdown timing our static gait still climbs the board, "
                                "so something other than the timing keeps the paper's from climbing.")
    return Comparison("Static gait climbs along the axis", where, "no", _ours_climb(s), _verdict(not up),
                      f"stood >= {_cm(CLIMB_HEIGHT_M)} high without falling", remark)


def _corner_row(s: Summary | None) -> Comparison:
    rms = _num(s, "corner_force_error_rms")
    ok = None if rms is None else rms <= CORNER_FORCE_RMS_N
    remark = "" if ok is not False else (f"Our corner forces miss their desired values by {rms:.0f} N RMS, more than "
                                         f"the {CORNER_FORCE_RMS_N:.0f} N we count as tracking.")
    return Comparison("Corner force tracking", "III-A (simulation)", "tracks (Fig. 10)",
                      "n/a" if rms is None else f"RMS error {rms:.1f} N", _verdict(ok),
                      f"RMS desired - simulated, supporting corners in contact, <= {CORNER_FORCE_RMS_N:.0f} N", remark)


def compare(summaries: Mapping[str, Summary | None]) -> list[Comparison]:
    """The paper-vs-ours rows, from summaries by scenario name (missing or None: not run)."""
    get = summaries.get
    return [_com_row(get("level")), _fall_row("III-A", get("level")), _fall_row("III-B", get("rocker-across")),
            _fall_row("III-C", get("rocker-along")), _static_fall_row(get("rocker-along-static")),
            _board_row(get("rocker-across")), _drift_row(get("rocker-across"), get("level")),
            _climb_row(get("rocker-along-static"), get("rocker-along-static-time")),
            _timed_climb_row(get("rocker-along-static-time")), _corner_row(get("level"))]


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    cell = lambda x: str(x).replace("|", "/")  # noqa: E731
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + \
        ["| " + " | ".join(cell(x) for x in r) + " |" for r in rows]


def _fmt(s: Summary | None, key: str, scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    v = _num(s, key)
    return "n/a" if v is None else f"{round(v * scale, digits) + 0.0:.{digits}f}{unit}"  # + 0.0: no "-0.0"


def _runs_table(outcomes: Sequence[Any]) -> list[str]:
    rows = []
    for o in outcomes:
        s = o.summary
        tips = _num(s, "board_tip_count")
        board = "-" if tips is None else (f"tipped {_times(int(tips)) if tips else 'never'}, "
                                          f"{_fmt(s, 'board_angle_min_deg', digits=1)} to "
                                          f"{_fmt(s, 'board_angle_max_deg', digits=1)} deg")
        rows.append([o.experiment.section, f"`{o.experiment.scenario}`", "FAILED: " + o.error if o.error else
                     ("n/a" if s is None else _walk(s)), _fmt(s, "distance_forward", unit=" m"),
                     f"{_fmt(s, 'com_error_rms', 100)} / {_fmt(s, 'com_error_max', 100)} cm",
                     _fmt(s, "corner_force_error_rms", digits=1, unit=" N"), _fmt(s, "lateral_drift", 100, unit=" cm"),
                     _fmt(s, "max_terrain_height_reached", 100, 1, " cm"), board,
                     _fmt(s, "trunk_tilt_max_deg", digits=1, unit=" deg"), f"{o.wall_s:.0f} s"])
    return _table(["Experiment", "Scenario", "Outcome", "Forward", "CoM error RMS / max", "Corner force RMS",
                   "Lateral drift", "Highest ground", "Board", "Trunk tilt max", "Wall time"], rows)


def _figures(out_dir: Path, run_dir: Path) -> list[Path]:
    """PNG files of one run, relative to ``out_dir``: the sequence first, then the usual order, then the rest."""
    found = sorted((run_dir / FIGURES_DIR).glob("*.png"))
    rank = {name: k for k, name in enumerate(FIGURE_ORDER)}
    found.sort(key=lambda p: (rank.get(p.name, len(FIGURE_ORDER)), p.name))
    return [p.relative_to(out_dir) for p in found]


def _versions() -> str:
    from importlib.metadata import PackageNotFoundError, version

    import mujoco

    try:
        ours = version("compliant-walk")
    except PackageNotFoundError:
        ours = "unknown"
    return f"compliant-walk {ours}, MuJoCo {mujoco.__version__}"


def write_report(out_dir: Path, outcomes: Sequence[Any], *, quick: bool = False,
                 complete: bool = True, now: datetime | None = None) -> Path:
    """Write ``out_dir/report.md`` for ``outcomes`` (:class:`compliant_walk.experiments.reproduce.Outcome`); return its path."""
    out_dir = Path(out_dir)
    rows = compare({o.experiment.scenario: o.summary for o in outcomes})
    stamp = (now or datetime.now()).strftime("%Y-%m-%d %H:%M")
    lines = ["# The paper's experiments, reproduced", "",
             f"Written {stamp} by `compliant-walk reproduce{' --quick' if quick else ''}` ({_versions()}). "
             "Blind walks: the controller assumes flat ground and its gait is set offline, as in the paper.", ""]
    if quick:
        steps = sorted({o.steps_planned for o in outcomes if o.steps_planned is not None})
        walked = "a few" if not steps else str(steps[0]) if len(steps) == 1 else f"{steps[0]} to {steps[-1]}"
        lines += [f"> **Reduced run (`--quick`).** Each experiment walked only {walked} steps (the paper's walks "
                  "are 10 to 12), enough to reach the board, and the pictures are smaller: the verdicts below are "
                  "not a comparison with the paper. Run `compliant-walk reproduce` for that.", ""]
    if not complete:
        lines += ["> **Incomplete.** The command was interrupted; experiments that did not run show n/a.", ""]
    lines += ["## Paper vs ours", ""]
    lines += _table(["Quantity", "Experiment", "Paper", "Ours", "Verdict", "Judged by"],
                    [[r.quantity, r.experiment, r.paper, r.ours, r.verdict, r.judged_by] for r in rows])
    differ = [r for r in rows if r.verdict == "differs"]
    lines += ["", "**Where we differ.** " + ("Nowhere: every row with a result agrees." if not differ else ""), ""]
    lines += [f"- {r.quantity} ({r.experiment}): {r.remark}" for r in differ]
    notes = [r for r in rows if r.verdict != "differs" and r.remark]
    if notes:
        lines += ["", "**Notes.**", ""] + [f"- {r.quantity} ({r.experiment}): {r.remark}" for r in notes]
    lines += ["", "## The runs", ""] + _runs_table(outcomes)
    lines += ["", "CoM error: horizontal distance of the estimated CoM from the desired one. The quasi-dynamic gait "
              "(III-C) switches the desired CoM to the next foot in one jump, by design, so its error is large "
              "without being a tracking failure. Lateral drift: true CoM, end minus start (+: left). Highest ground: "
              "the highest sole height stood on. Board: limit-to-limit tips and the range of its tilt."]
    for o in outcomes:
        e, rel = o.experiment, o.out_dir.relative_to(out_dir) if o.out_dir.is_relative_to(out_dir) else o.out_dir
        lines += ["", f"## {e.section}: {e.title} (`{e.scenario}`)", "",
                  f"Outputs in [`{rel}/`]({rel}/); alone: `compliant-walk run {e.scenario}"
                  f"{f' --steps {o.steps_planned}' if quick and o.steps_planned else ''}`."]
        if o.error:
            lines += ["", f"**The run failed:** {o.error}"]
        if (o.out_dir / VIDEO_FILE).is_file():
            lines += ["", f"Video: [{rel}/{VIDEO_FILE}]({rel}/{VIDEO_FILE})"]
        for fig in _figures(out_dir, o.out_dir):
            lines += ["", f"![{e.scenario}: {fig.stem.replace('_', ' ')}]({fig.as_posix()})"]
    path = out_dir / REPORT_FILE
    path.write_text("\n".join(lines) + "\n")
    return path
