"""Write a task file of the relation template's wall, corner and "between the two" kinds alone.

One task per kind per scene, built as the ``language`` suite's relation template builds them
(the goal told apart on the true geometry, one out of sight from the start where there is one,
the oracle able to finish it), so that these kinds can be measured without waiting for the
template to draw them (docs/results.md, "Walls, corners, under, between the two"):

    .venv/bin/python tools/place_tasks.py 127000 60 place127.jsonl [corner,wall,two]
"""

from __future__ import annotations

import sys

import numpy as np

from brainnav.errors import SceneError
from brainnav.scene.building_sight import hidden_from_start
from brainnav.tasks import generate
from brainnav.tasks.lattice import oracle_can_finish
from brainnav.tasks.task import Task
from brainnav.tasks.task_file import write_tasks


def main(first: int, count: int, out: str, kinds: list[str]) -> None:
    tasks = []
    for seed in range(first, first + count):
        scene = f"random:{seed}"
        try:
            layout = generate._layout(scene)
        except SceneError:
            continue
        options = generate._relation_options(layout)
        rng = np.random.default_rng([seed, 99])
        for kind in kinds:
            found = options.get(kind)
            if not found:
                continue
            hidden = set(map(id, hidden_from_start(layout, [t.obj for t in found])))
            found = [t for t in found if id(t.obj) in hidden] or found
            told = found[int(rng.integers(len(found)))]
            task = Task(f"place-{kind}-{seed}", scene, "relation",
                        generate._relation_words(told, rng), ({"object": told.obj.id},))
            if oracle_can_finish(task, layout):
                tasks.append(task)
    write_tasks(tasks, out)
    print(f"{out}: {len(tasks)} tasks")


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]), sys.argv[3],
         sys.argv[4].split(",") if len(sys.argv) > 4 else ["corner", "wall", "two"])
