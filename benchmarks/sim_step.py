"""Simulator step rate: one four-view capture plus one macro action, per second.

Also times four raw MuJoCo renders (mujoco.Renderer, one per rig camera) of the same scene in
the same run, and prints the ratio of a step's time to them: the overhead BrainNav adds on top
of rendering (collision sub-steps, ground-truth sightings, free-space rays, bookkeeping).

    python benchmarks/sim_step.py [--scene lab] [--steps 60] [--repeats 3]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

from brainnav.sim._mujoco import mujoco
from brainnav.sim.config import SimConfig
from brainnav.sim.world import CAMERA_GROUPS, SimWorld
from brainnav.types import Direction, MacroAction

# a closed square: the robot returns to its start every 8 steps, so no run drifts into a wall
PATTERN = [MacroAction.FORWARD, MacroAction.TURN_RIGHT]


def time_steps(world: SimWorld, steps: int) -> float:
    world.reset(0)
    actions = itertools.cycle(PATTERN)
    begin = time.perf_counter()
    for _ in range(steps):
        world.capture()
        world.execute(next(actions))
    return (time.perf_counter() - begin) / steps


def time_raw_renders(world: SimWorld, steps: int) -> float:
    renderer = mujoco.Renderer(world.model, world.config.height, world.config.width)
    cameras = [f"cam_{d.label}" for d in Direction]
    # draw what the robot's cameras draw (floor and ceiling included), so the ratio compares
    # like with like
    option = mujoco.MjvOption()
    option.geomgroup[:] = CAMERA_GROUPS
    try:
        mujoco.mj_forward(world.model, world.data)
        begin = time.perf_counter()
        for _ in range(steps):
            for camera in cameras:
                renderer.update_scene(world.data, camera, scene_option=option)
                renderer.render()
        return (time.perf_counter() - begin) / steps
    finally:
        renderer.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="lab")
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"scene {args.scene}, {args.steps} steps x {args.repeats} repeats (median reported)")
    print(f"{'size':>9} {'steps/s':>8} {'step ms':>8} {'4 raw ms':>9} {'ratio':>6}")
    for width, height in ((320, 240), (640, 480)):
        with SimWorld(args.scene, SimConfig(width=width, height=height)) as world:
            time_steps(world, 5)  # warm up the GL context and caches
            step_times, raw_times = [], []
            for _ in range(args.repeats):
                # interleave so machine noise hits both measurements alike
                step_times.append(time_steps(world, args.steps))
                raw_times.append(time_raw_renders(world, args.steps))
            step, raw = statistics.median(step_times), statistics.median(raw_times)
            print(f"{width}x{height:<5} {1 / step:8.1f} {step * 1e3:8.2f} {raw * 1e3:9.2f} "
                  f"{step / raw:6.2f}")


if __name__ == "__main__":
    main()
