"""The installed package: abi3, typed, its stubs in step with the module,
and the engine running with the GIL released."""

import ast
import importlib.metadata
import inspect
import json
import pathlib
import subprocess
import sys
import threading
import time

import appraise
from conftest import ROOT


def test_the_installed_wheel_is_abi3_and_typed():
    package = pathlib.Path(appraise.__file__).parent
    assert package != ROOT / "python" / "python" / "appraise", "testing the source folder, not the installed package"
    assert (package / "py.typed").is_file()
    assert (package / "__init__.pyi").is_file()
    assert appraise._appraise.__file__.endswith(".abi3.so")
    wheel = importlib.metadata.distribution("appraise").read_text("WHEEL")
    assert "Tag: cp39-abi3-" in wheel, wheel


def sections(path):
    """The section names of an ELF file (64-bit, little-endian)."""
    data = pathlib.Path(path).read_bytes()
    assert data[:6] == b"\x7fELF\x02\x01", "not a 64-bit little-endian ELF file"
    shoff = int.from_bytes(data[0x28:0x30], "little")
    size, count, names = (int.from_bytes(data[o : o + 2], "little") for o in (0x3A, 0x3C, 0x3E))
    headers = [data[shoff + i * size : shoff + (i + 1) * size] for i in range(count)]
    table = int.from_bytes(headers[names][0x18:0x20], "little")
    out = []
    for h in headers:
        at = table + int.from_bytes(h[0:4], "little")
        out.append(data[at : data.index(b"\0", at)].decode())
    return out


def test_the_installed_extension_is_stripped():
    """No symbol table and no debug sections: the wheel is the size of
    the code (about 2.5 MB, not 17)."""
    names = sections(appraise._appraise.__file__)
    assert ".text" in names
    assert [n for n in names if n == ".symtab" or n.startswith(".debug")] == []


def test_import_works_from_inside_the_python_folder():
    """The source folder is one level down, so it does not shadow the
    installed package when Python runs in `python/`."""
    p = subprocess.run(
        [sys.executable, "-c", "import appraise; print(appraise.classify(0.5, 0.5))"],
        cwd=ROOT / "python", capture_output=True, text=True,
    )
    assert p.returncode == 0 and p.stdout.strip(), p.stderr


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
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets if isinstance(t, ast.Name))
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
