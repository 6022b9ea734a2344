"""The installed package: abi3, typed, its stubs in step with the module,
and the engine running with the GIL released."""

import ast
import importlib.metadata
import inspect
import json
import pathlib
import sys
import threading
import time

import appraise
from conftest import ROOT


def test_the_installed_wheel_is_abi3_and_typed():
    package = pathlib.Path(appraise.__file__).parent
    assert package != ROOT / "python" / "appraise", "testing the source folder, not the installed package"
    assert (package / "py.typed").is_file()
    assert (package / "__init__.pyi").is_file()
    assert appraise._appraise.__file__.endswith(".abi3.so")
    wheel = importlib.metadata.distribution("appraise").read_text("WHEEL")
    assert "Tag: cp39-abi3-" in wheel, wheel


def stubbed():
    """Names the stubs define: module level, and each class's members."""
    tree = ast.parse((pathlib.Path(appraise.__file__).parent / "__init__.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)
            }
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, members


def test_the_stubs_cover_the_module():
    top, members = stubbed()
    assert set(appraise.__all__) <= top
    for name in ("Profile", "Agent", "Crowd", "Tick", "Diagnostic"):
        cls = getattr(appraise, name)
        public = {m for m in dir(cls) if not m.startswith("_")}
        assert public <= members[name], (name, public - members[name])
        assert cls.__doc__, name
        for m in public:
            assert inspect.getdoc(getattr(cls, m)), f"{name}.{m} has no docstring"
    for fn in (appraise.check, appraise.classify):
        assert fn.__doc__


def test_run_releases_the_gil(tmp_path):
    """While one thread runs a recording, another runs Python. The switch
    interval is set so long that, if `run` held the GIL, the other thread
    could not run before it returned."""
    line = json.dumps({"human_present": True, "distance": 1.5, "looking": "forward"})
    path = tmp_path / "long.jsonl"
    path.write_text((line + "\n") * 300_000)
    agent = appraise.Agent()
    state = {"inside": False, "seen": 0, "ticks": 0}

    def work():
        state["inside"] = True
        state["ticks"] = len(agent.run(path))
        state["inside"] = False

    before = sys.getswitchinterval()
    sys.setswitchinterval(1000)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            if state["inside"]:
                state["seen"] += 1
            time.sleep(0.0005)
        worker.join()
    finally:
        sys.setswitchinterval(before)
    assert state["ticks"] == 300_000
    assert state["seen"] > 0, "no Python ran while the recording ran"
