"""The book's Python examples (docs/src/python.md) run as written: the
rclpy node against a stand-in rclpy (tests/fakes), fed what a robot sends
(blank messages, a perception node that restarts, a bad frame); the
notebook against a stand-in plotting backend. And `mypy --strict` passes
on both."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import types
import warnings

import pytest

import appraise
from conftest import ROOT

FAKES = pathlib.Path(__file__).parent / "fakes"
PAGE = ROOT / "docs" / "src" / "python.md"


def example(marker):
    """The page's ```python block that contains `marker`."""
    blocks = re.findall(r"```python\n(.*?)```", PAGE.read_text(), re.S)
    found = [b for b in blocks if marker in b]
    assert len(found) == 1, marker
    return found[0]


@pytest.fixture
def fake_ros(monkeypatch):
    monkeypatch.syspath_prepend(str(FAKES))
    for name in ("rclpy", "std_msgs", "std_msgs.msg"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    import rclpy
    from std_msgs.msg import String

    return rclpy, String


def test_the_rclpy_example_runs_as_written(fake_ros):
    rclpy, String = fake_ros
    lines = [line for line in (ROOT / "examples" / "first_encounter.jsonl").read_text().splitlines() if line.strip()]
    restart = [json.dumps({"t": 0.1 * i, "human_present": True, "distance": 1.0}) for i in range(3)]
    sent = lines[:40] + [""] + lines[40:60] + restart + ['{"t": 0.3, "distance": "near"}', "   "]
    rclpy.INBOX[:] = [String(data=s) for s in sent]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        exec(compile(example("import appraise, rclpy"), str(PAGE), "exec"), {"__name__": "example"})
    node = rclpy.NODES[0]
    # Every action, as a fresh agent gives it on the frames the clock took.
    alone = appraise.Agent(appraise.Profile(), seed=0)
    want = [xml for line in lines[:60] for xml in alone.feed(line).actions]
    published = [m.data for m in node.publishers["actions"].sent]
    assert published[: len(want)] == want and want
    # The restart: the first frame warns, the third resynchronises.
    assert [str(w.message) for w in seen if w.category is appraise.FrameWarning] == [
        "field `t`: time 0 is earlier than the previous frame's 5.9; frame skipped (3 in a row on a new clock resynchronise the session)"
    ]
    warned = [m for level, m in node.logger.lines if level == "warning"]
    assert warned == ['field `distance`: expected a number or null, found the string "near"']
    assert sum(1 for level, _ in node.logger.lines if level == "debug") == 60 + 1


class Plots(types.ModuleType):
    """A pandas plotting backend that keeps what it was asked to draw."""

    def __init__(self):
        super().__init__("fake_plots")
        self.calls = []

    def plot(self, data, kind, **kwargs):
        self.calls.append((data, kind, kwargs))


def test_the_notebook_example_runs_as_written(monkeypatch):
    pd = pytest.importorskip("pandas")
    plots = Plots()
    monkeypatch.setitem(sys.modules, "fake_plots", plots)
    monkeypatch.chdir(ROOT)
    with pd.option_context("plotting.backend", "fake_plots"):
        scope = {"__name__": "example"}
        exec(compile(example("to_pandas"), str(PAGE), "exec"), scope)
    ((data, kind, kwargs),) = plots.calls
    assert kwargs["x"] == "t" and kwargs["y"] == ["valence", "arousal"]
    ticks = appraise.Agent().run(ROOT / "examples" / "first_encounter.jsonl")
    assert list(data["valence"]) == [t.valence for t in ticks]
    assert list(data["emotion"]) == [t.emotion for t in ticks]


def test_mypy_strict_passes_on_the_examples(tmp_path):
    """D8: the examples type-check against the stubs (mypy is installed
    by .ci/run; without it, this is skipped, and fails under CI)."""
    try:
        import mypy  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            raise
        pytest.skip("mypy is not installed")
    files = []
    for i, marker in enumerate(("import appraise, rclpy", "to_pandas")):
        f = tmp_path / f"example_{i}.py"
        f.write_text(example(marker))
        files.append(str(f))
    env = {**os.environ, "MYPYPATH": str(FAKES)}
    p = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir", os.devnull, *files],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )
    assert p.returncode == 0, p.stdout + p.stderr
