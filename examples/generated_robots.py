"""Generated bipeds (compliant_walk/robot/generate.py) through `robot check` and a short
static walk on level ground: the rate the README gives.

    python examples/generated_robots.py --seeds 0-59 --steps 6 [--workers 2]
"""

from __future__ import annotations

import argparse
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path


def one(seed: int, steps: int, folder: str) -> tuple[int, str, str]:
    from compliant_walk.errors import ConfigError
    from compliant_walk.robot.description import load_robot
    from compliant_walk.robot.generate import draw, write_biped
    from compliant_walk.scenarios import load_scenario_file
    from compliant_walk.sim.closed_loop import simulate
    from compliant_walk.sim.robot_check import check_robot_walks

    robot = write_biped(seed, Path(folder) / str(seed))
    drawn = draw(seed)
    what = (f"{drawn.fmt} x{drawn.size:.2f} leg, x{drawn.mass:.2f} mass, facing {drawn.yaw_deg} deg, "
            f"foot {drawn.foot_mesh}{', z-down feet' if drawn.foot_down else ''}{', base_link root' if drawn.base_root else ''}")
    try:
        check = check_robot_walks(load_robot(str(robot)))
    except ConfigError as err:
        return seed, "import error", f"{what}: {err}"
    if not check.can_walk:
        return seed, "check says no", f"{what}: {check.reason}"
    scenario = robot.parent / "walk.toml"
    scenario.write_text(f'[robot]\nmodel = "{robot.name}"\n[gait]\nsteps = {steps}\n')
    result = simulate(load_scenario_file(scenario))
    ok = not result.fell and result.error is None and result.steps_completed == steps
    return seed, "walks" if ok else "falls", f"{what}: {result.steps_completed}/{steps} steps, error {result.error}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-19", help="first-last (inclusive)")
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    first, last = (int(x) for x in args.seeds.split("-"))
    seeds = range(first, last + 1)
    with tempfile.TemporaryDirectory() as folder, ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, seeds, [args.steps] * len(seeds), [folder] * len(seeds)))
    for seed, verdict, detail in rows:
        print(f"seed {seed:3d}: {verdict:13s} {detail}")
    walked = sum(verdict == "walks" for _, verdict, _ in rows)
    print(f"{walked}/{len(rows)} generated robots pass robot check and walk {args.steps} static steps on level")


if __name__ == "__main__":
    main()
