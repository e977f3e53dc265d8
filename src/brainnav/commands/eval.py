"""``brainnav eval``: the paper's tables from one command, at any scale."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from brainnav.sim.config import EVAL_IMAGE_SIZE

if TYPE_CHECKING:
    from brainnav.tasks import Task


def _model(brain: str, agents: list[str]) -> str | None:
    """The model the evaluation asks, when any agent asks one: ``name at url`` per role."""
    if brain == "rule" and "mapgpt" not in agents:
        return None
    try:
        from brainnav.models.config import load_settings

        described = []
        for role in ("perception", "decision"):
            settings = load_settings(role)
            described.append(f"{settings.model} at {settings.base_url}")
    except Exception as error:  # the episodes will say what is wrong with it
        return f"unreadable model settings ({type(error).__name__})"
    return " / ".join(dict.fromkeys(described))


def _settings_record(args: argparse.Namespace, agents: list[str]) -> dict[str, Any]:
    """What ``settings.json`` records; the keys of brainnav.eval.integrity.COMPARED must
    match on a resume, the others are for the reader."""
    return {"seed": args.seed, "hallucination": args.hallucination,
            "max_steps": args.max_steps, "agents": list(agents), "brain": args.brain,
            "model": _model(args.brain, agents), "width": args.width, "height": args.height,
            "suite": args.suite, "trials": args.trials, "limit": args.limit,
            # recorded only when on, so a folder from before the setting still resumes
            **({"reuse_experience": True} if args.reuse_experience else {})}


def _cmd_eval(args: argparse.Namespace) -> int:
    from brainnav.errors import BrainNavError
    from brainnav.eval.agents import resolve_agents
    from brainnav.eval.integrity import EvalLock, check_settings, fresh_out
    from brainnav.eval.suites import check_tasks, load_suite
    from brainnav.folders import make_folder
    from brainnav.signals import stop_on_signals

    if args.trials is None:  # the suite's own count (paper-protocol: the paper's three)
        from brainnav.eval.suites import default_trials

        args.trials = default_trials(args.suite)
    if args.trials < 1:
        from brainnav.errors import UsageError

        raise UsageError("--trials must be at least 1")
    tasks = load_suite(args.suite)
    if args.limit:
        tasks = tasks[:args.limit]
    check_tasks(tasks)
    agents, notes = resolve_agents(args.agents)
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    wanted = _settings_record(args, agents)
    out = Path(args.out)
    if args.new_out:
        out = fresh_out(out, wanted)
        if out != Path(args.out):
            print(f"note: {args.out} holds results of other settings; running into {out}",
                  file=sys.stderr)
    make_folder(out)  # a file in the way or a read-only disk: one line, exit 2
    with stop_on_signals(), EvalLock(out):  # SIGTERM, SIGHUP: stop the workers, as Ctrl-C
        check_settings(out, wanted)
        try:
            return _evaluate(args, tasks, agents, notes, out)
        except (BrainNavError, KeyboardInterrupt):
            # every way out names the folder: what finished is kept and a rerun resumes it
            with contextlib.suppress(OSError, ValueError):  # the terminal may be gone
                print(f"results so far: {out} (the same command resumes)", file=sys.stderr,
                      flush=True)
            raise


def _evaluate(args: argparse.Namespace, tasks: list[Task], agents: list[str],
              notes: list[str], out: Path) -> int:
    from brainnav.eval.report import write_reports
    from brainnav.eval.run import EvalSettings, Progress, evaluate, plan_jobs

    settings = EvalSettings(brain=args.brain, hallucination=args.hallucination,
                            width=args.width, height=args.height, seed=args.seed,
                            reports=args.reports, max_steps=args.max_steps,
                            reuse_experience=args.reuse_experience)
    jobs = plan_jobs(tasks, agents, args.trials, out, settings)
    print(f"{len(tasks)} tasks x {len(agents)} agents x {args.trials} trials = {len(jobs)} "
          f"episodes -> {out}", file=sys.stderr)
    result = evaluate(jobs, workers=args.workers, executor=args.executor,
                      address=args.address, progress=Progress(len(jobs)))
    notes = [*notes, f"suite {args.suite}: {len(tasks)} tasks, {args.trials} trials, "
             f"brain {args.brain}, hallucination {args.hallucination:g}, seed {args.seed}"]
    suite = Path(args.suite).name if Path(args.suite).suffix else args.suite  # a task file
    write_reports(result.rows, agents, out, title=f"BrainNav evaluation: {suite}",
                  notes=notes, plots=not args.no_plots)
    print(f"ran {result.ran} episodes ({result.skipped} already done) in "
          f"{result.seconds:.1f} s", file=sys.stderr)
    _closing(result.rows, agents, out)
    errored = result.errored
    if errored:
        print(f"brainnav: {len(errored)} of {len(result.rows)} episodes errored (model "
              "server, robot link or disk), excluded from the metrics; run the same command "
              "again to retry them", file=sys.stderr)
        return 1
    return 0


def _closing(rows: list[Any], agents: list[str], out: Path) -> None:
    """A compact table and where the page is: the whole markdown is in summary.md."""
    from brainnav.eval.page import compact_table
    from brainnav.eval.table import intervals, tabulate

    print(compact_table(tabulate(rows, agents), intervals(rows, agents), agents))
    page = out / "index.html"
    print(f"\nevaluation page: {page.resolve()}\n"
          f"tables: {out / 'summary.md'}, {out / 'summary.csv'}, {out / 'summary.tex'}")


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "eval", help="evaluate agents on a task suite and write the paper's tables")
    parser.add_argument("--suite", default="paper",
                        help="paper, generated:N[@SEED], val, test, builtin, paper-protocol, "
                        "ablation[:N[@SEED]], or a task file (.yaml/.jsonl)")
    from brainnav.compose import BRAINS
    from brainnav.eval.agents import ABLATIONS, GROUPS, VARIANTS

    others = [v for v in VARIANTS if v != "brainnav" and v not in ABLATIONS]
    parser.add_argument("--agents", default="brainnav,oracle",
                        help=f"comma-separated: brainnav, an ablation ({', '.join(ABLATIONS)}),"
                        f" {', '.join(others)}; or a group: {', '.join(GROUPS)} (default "
                        "brainnav,oracle)")
    parser.add_argument("--trials", type=int, default=None,
                        help="repeats of each task (default the suite's: 3 for "
                        "paper-protocol and ablation, else 1)")
    parser.add_argument("--workers", type=int, default=1, help="parallel episodes")
    parser.add_argument("--reuse-experience", action="store_true",
                        help="the repeat-trial setting: each agent's episodes share that "
                        "agent's own experience store (<out>/experience/<agent>.sqlite), so "
                        "later trials may replay what an earlier one stored; off, no episode "
                        "reuses or stores experience. MapGPT and the baselines never do")
    parser.add_argument("--executor", choices=["serial", "process", "ray"], default=None,
                        help="default: serial for 1 worker, else a process pool")
    parser.add_argument("--address", help="Ray cluster address (with --executor ray)")
    parser.add_argument("--out", default="results",
                        help="output folder (resumable with the same settings)")
    parser.add_argument("--new-out", action="store_true",
                        help="when --out holds results of other settings, run into a fresh "
                        "folder beside it (OUT-2, OUT-3, ...) instead of refusing")
    parser.add_argument("--brain", default="rule",
                        help="BrainNav's brain: " + ", ".join(
                            f"{n} ({p} + {d}{', default, offline' if n == 'rule' else ''})"
                            for n, (p, d) in BRAINS.items()))
    parser.add_argument("--hallucination", type=float, default=0.0,
                        help="perception noise level emulating a vision model's errors")
    parser.add_argument("--seed", type=int, default=0, help="base seed of every episode")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="step budget for every task (default each task's own)")
    parser.add_argument("--limit", type=int, default=None, help="only the first N tasks")
    # downscaled from the default 320x240 for speed; each run's header records the size
    parser.add_argument("--width", type=int, default=EVAL_IMAGE_SIZE[0],
                        help="view width (default %(default)s: downscaled for speed)")
    parser.add_argument("--height", type=int, default=EVAL_IMAGE_SIZE[1],
                        help="view height (default %(default)s)")
    parser.add_argument("--reports", action="store_true",
                        help="also write each episode's map.png and report.html")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.set_defaults(handler=_cmd_eval)
