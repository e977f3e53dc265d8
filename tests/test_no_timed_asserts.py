"""Speed belongs in benchmarks/: no test asserts on a measured duration, since a loaded machine
fails it. Deadlines (a timeout must fire, a wait must end) are measured with
``time.monotonic`` and stay allowed; ``perf_counter``, ``process_time``, ``thread_time`` and
``time.time`` are for measuring speed, and an assert that uses one, directly or through a
name computed from one, is reported here."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SPEED_CLOCKS = {"perf_counter", "perf_counter_ns", "process_time", "process_time_ns",
                "thread_time", "thread_time_ns", "time", "time_ns"}
TESTS = Path(__file__).parent


def _clock_call(node: ast.AST) -> bool:
    if not isinstance(node, ast.Call):
        return False
    func = node.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
    if name in ("time", "time_ns"):  # time.time(), not any function called time
        return isinstance(func, ast.Attribute) and getattr(func.value, "id", "") == "time"
    return name in SPEED_CLOCKS


def timed_asserts(source: str) -> list[int]:
    """Lines of asserts that use a speed clock, directly or through a name assigned from it."""
    lines: list[int] = []
    for function in ast.walk(ast.parse(source)):
        if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        timed: set[str] = set()
        for node in ast.walk(function):
            if isinstance(node, ast.Assign) and any(
                    _clock_call(n) or (isinstance(n, ast.Name) and n.id in timed)
                    for n in ast.walk(node.value)):
                timed.update(t.id for t in node.targets if isinstance(t, ast.Name))
        for node in ast.walk(function):
            if isinstance(node, ast.Assert) and any(
                    _clock_call(n) or (isinstance(n, ast.Name) and n.id in timed)
                    for n in ast.walk(node.test)):
                lines.append(node.lineno)
    return sorted(lines)


def test_the_check_finds_timed_asserts() -> None:
    timed = '''
def test_fast():
    began = time.perf_counter()
    work()
    assert time.perf_counter() - began < 0.05
    start = time.perf_counter()
    work()
    per_call = (time.perf_counter() - start) / 10
    assert per_call < 0.005
'''
    deadline = '''
def test_timeout_fires():
    begin = time.monotonic()
    with pytest.raises(TimeoutError):
        wait()
    assert time.monotonic() - begin < 3.0
'''
    assert timed_asserts(timed) == [5, 9]
    assert timed_asserts(deadline) == []


@pytest.mark.parametrize("path", sorted(TESTS.glob("**/test_*.py")),
                         ids=lambda p: str(p.relative_to(TESTS)))
def test_no_test_asserts_on_a_measured_duration(path: Path) -> None:
    if path == Path(__file__):
        return
    lines = timed_asserts(path.read_text(encoding="utf-8"))
    assert not lines, (f"{path.name} asserts on a duration at lines {lines}: measure it in "
                       "benchmarks/ instead")
