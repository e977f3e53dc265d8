"""The ``brainnav`` command. Thin: it parses arguments and calls the library.

Exit codes: 0 success, 1 a known runtime failure (simulator, robot), 2 bad input (unknown
scene, invalid file, bad argument), 130 interrupted.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from brainnav import __version__
from brainnav.errors import BrainNavError

log = logging.getLogger("brainnav")

Handler = Callable[[argparse.Namespace], int]


def _cmd_scenes(args: argparse.Namespace) -> int:
    from brainnav.sim.loader import builtin_scenes, load_scene

    for name in builtin_scenes():
        spec = load_scene(name)
        print(f"{name:<14} {spec.description}")
    print(f"{'random:<seed>':<14} a seeded procedural scene of rooms, corridors and furniture")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from PIL import Image

    from brainnav.sim.config import SimConfig
    from brainnav.sim.topdown import save_topdown
    from brainnav.sim.world import SimWorld

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    config = SimConfig(width=args.width, height=args.height, capture_mode=args.capture_mode)
    with SimWorld(args.scene, config) as world:
        observation = world.capture()
        for view in observation.views:
            Image.fromarray(view.rgb).save(out / f"{view.direction.label}.png")
            seen = ", ".join(f"{s.object_id} {s.distance:.1f} m" for s in view.objects[:6])
            free = view.free_distance
            print(f"{view.direction.label:<6} free {free:4.1f} m  sees: {seen or '-'}")
        save_topdown(world.layout, out / "topdown.png")
    print(f"wrote front.png right.png back.png left.png topdown.png to {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="brainnav",
        description="BrainNav: zero-shot vision-and-language navigation, in the embedded "
        "simulator or on a real robot.",
    )
    parser.add_argument("--version", action="version", version=f"brainnav {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    scenes = commands.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(handler=_cmd_scenes)

    render = commands.add_parser(
        "render", help="write the four views from the start pose and a top-down map")
    render.add_argument("scene", help="built-in name, random:<seed>, or a scene .yaml file")
    render.add_argument("--out", required=True, help="folder for the PNG files")
    render.add_argument("--width", type=int, default=640)
    render.add_argument("--height", type=int, default=480)
    render.add_argument("--capture-mode", choices=["rig", "turn"], default="rig",
                        help="four fixed cameras (default) or turning in place")
    render.set_defaults(handler=_cmd_render)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    handler: Handler | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help()
        return 2
    try:
        return handler(args)
    except BrainNavError as error:
        print(f"brainnav: error: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("brainnav: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
