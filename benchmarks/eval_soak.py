"""Soak test of evaluation integrity: interrupt an evaluation at random, resume until done.

Runs one uninterrupted reference evaluation, then the same evaluation into another folder,
killed again and again after a random delay by SIGINT, SIGTERM or SIGKILL and resumed each
time, until a run finishes on its own. Prints how often each signal struck, the exit codes seen,
the wall time against the reference's, and whether every metric of ``summary.csv`` agrees
(wall time aside). Exit status 1 when the summaries differ.

    python benchmarks/eval_soak.py --agents all --suite paper          # 231 episodes
    python benchmarks/eval_soak.py --agents brainnav,random --workers 2
"""

from __future__ import annotations

import argparse
import csv
import random
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)
#: columns that measure the machine, not the agent
UNCOMPARED = frozenset({"wall_time"})


def eval_command(args: argparse.Namespace, out: Path) -> list[str]:
    return [sys.executable, "-m", "brainnav", "eval", "--suite", args.suite, "--agents",
            args.agents, "--workers", str(args.workers), "--seed", str(args.seed), "--width",
            str(args.width), "--height", str(args.height), "--no-plots", "--out", str(out)]


def summary_rows(out: Path) -> dict[tuple[str, str], dict[str, str]]:
    with (out / "summary.csv").open(encoding="utf-8", newline="") as table:
        return {(row["agent"], row["category"]): {k: v for k, v in row.items()
                                                  if k not in UNCOMPARED}
                for row in csv.DictReader(table)}


def soak(args: argparse.Namespace, out: Path, rng: random.Random) -> tuple[Counter[str], float]:
    """Interrupt and resume until a run ends by itself; (what happened, wall seconds)."""
    seen: Counter[str] = Counter()
    begin = time.perf_counter()
    while True:
        process = subprocess.Popen(eval_command(args, out), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        delay = rng.uniform(args.min_delay, args.max_delay)
        try:
            code = process.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            sent = rng.choice(SIGNALS)
            process.send_signal(sent)
            code = process.wait()
            seen[f"{sent.name} -> exit {code}"] += 1
            print(f"  {sent.name:<8} after {delay:4.1f} s: exit {code}", flush=True)
            continue
        if code != 0:
            raise SystemExit(f"the resumed evaluation failed by itself with exit {code}")
        seen["finished"] += 1
        return seen, time.perf_counter() - begin


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="paper")
    parser.add_argument("--agents", default="all")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--width", type=int, default=160)
    parser.add_argument("--height", type=int, default=120)
    parser.add_argument("--min-delay", type=float, default=3.0, help="seconds before a signal")
    parser.add_argument("--max-delay", type=float, default=15.0)
    parser.add_argument("--rng-seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("runs/eval-soak"))
    args = parser.parse_args()
    if args.out.exists():
        parser.error(f"{args.out} exists; give a fresh --out")

    print("reference (uninterrupted) ...", flush=True)
    begin = time.perf_counter()
    subprocess.run(eval_command(args, args.out / "reference"), check=True,
                   stdout=subprocess.DEVNULL)
    reference_time = time.perf_counter() - begin
    print("soak (interrupted at random, resumed until done) ...", flush=True)
    seen, soak_time = soak(args, args.out / "soak", random.Random(args.rng_seed))

    reference, soaked = summary_rows(args.out / "reference"), summary_rows(args.out / "soak")
    differing = sorted(key for key in reference.keys() | soaked.keys()
                       if reference.get(key) != soaked.get(key))
    episodes = sum(int(row["episodes"]) for (_, category), row in reference.items()
                   if category == "all")
    interruptions = sum(n for what, n in seen.items() if what != "finished")
    print(f"episodes:             {episodes} ({len({k[0] for k in reference})} agents)")
    print(f"interruptions:        {interruptions}")
    for what, count in sorted(seen.items()):
        print(f"  {what:<22} {count}")
    print(f"wall time:            reference {reference_time:.0f} s, soak {soak_time:.0f} s "
          f"({soak_time / reference_time:.2f}x)")
    print(f"summary rows agreeing: {len(reference) - len(differing)} of {len(reference)}")
    for key in differing:
        print(f"  differs: {key}: {reference.get(key)} vs {soaked.get(key)}")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
