"""Diagnostics of a broken profile, refused frames, and runs with bad
lines: what Python sees is what the command line says."""

import errno
import json
import shutil
import warnings

import pytest

import appraise
from conftest import ROOT

FRAMES = [
    {"t": 0.0, "human_present": True, "distance": 2.0, "looking": "forward"},
    {"t": 0.1, "human_present": True, "distance": 1.8, "face": True, "skeleton": True},
    {"t": 0.2, "human_present": True, "distance": 1.5, "hand_gesture": "wave_one_hand"},
]


@pytest.fixture
def broken(tmp_path):
    """A copy of the default profile with an unknown channel in a motive
    and an unknown symbol in a table."""
    root = tmp_path / "broken"
    for folder in ("motives", "emotions", "behaviours"):
        shutil.copytree(ROOT / folder, root / folder)
    greeting = root / "motives" / "greeting.motive"
    greeting.write_text(greeting.read_text().replace("hand_gesture", "hand_gestur", 1))
    return root


def test_a_broken_profile_raises_with_the_checks_diagnostics(run_cli, broken):
    with pytest.raises(appraise.ProfileError) as caught:
        appraise.Profile(broken)
    got = caught.value.diagnostics
    status, out, _ = run_cli("check", broken, "--json")
    assert status == 1
    want = [json.loads(line) for line in out.splitlines()]
    assert len(got) == len(want) > 0
    for d, w in zip(got, want):
        for key in ("code", "severity", "message", "file", "line", "column", "end_line", "end_column", "label", "help"):
            assert getattr(d, key) == w[key], key
    first = got[0]
    assert first.severity == "error" and first.line >= 1 and first.column >= 1
    assert first.file.endswith("greeting.motive")
    assert "hand_gestur" in str(caught.value)
    assert "-->" in first.rendered and "did you mean" in (first.help or first.rendered)
    assert [d.code for d in appraise.check(broken)] == [w["code"] for w in want]


def test_check_of_the_default_profile_is_clean():
    assert appraise.check() == []
    assert appraise.check(ROOT) == []


def test_a_missing_profile_folder_is_a_diagnostic(tmp_path):
    with pytest.raises(appraise.ProfileError) as caught:
        appraise.Profile(tmp_path / "nowhere")
    assert {d.code for d in caught.value.diagnostics} == {"E0001"}


@pytest.mark.parametrize(
    "frame, field, words",
    [
        ({"t": 0.3, "distanse": 1.0}, "distanse", "unknown channel `distanse`; did you mean `distance`?"),
        ({"t": 0.3, "distance": -1}, "distance", "-1 is outside the valid range"),
        ({"t": 0.3, "distance": float("nan")}, "distance", "number is not finite"),
        ({"t": 0.3, "looking": "fwd"}, "looking", "unknown symbol `fwd`"),
        ({"t": 0.3, "face": 1}, "face", "expected true, false or null, found the number 1"),
        ({"t": 0.3, "face": [True]}, "face", "found an array"),
        ({"t": 0.3, "partner": {"id": 1}}, "partner", "found an object"),
        ({"t": 1e300}, "t", "is not a plausible time stamp"),
        ({"t": "soon"}, "t", 'found the string "soon"'),
        ({3: True}, None, "a key is a string, not 3"),
    ],
)
def test_a_bad_frame_raises_and_changes_nothing(frame, field, words):
    agent, alone = appraise.Agent(), appraise.Agent()
    for f in FRAMES[:2]:
        agent.feed(f)
        alone.feed(f)
    with pytest.raises(appraise.FrameError) as caught:
        agent.feed(frame)
    e = caught.value
    assert e.field == field
    assert words in e.message, e.message
    # An unknown channel's key is its field, but the words do not call it one.
    unknown = e.message.startswith("unknown channel")
    assert str(e) == (f"field `{field}`: {e.message}" if field and not unknown else e.message)
    assert e.line is None
    assert agent.feed(FRAMES[2]).to_dict() == alone.feed(FRAMES[2]).to_dict()


def test_a_bad_json_line_is_refused_as_run_refuses_it(run_cli, tmp_path):
    line = '{"t": 0.0, "distance": "far"}'
    with pytest.raises(appraise.FrameError) as caught:
        appraise.Agent().feed(line)
    path = tmp_path / "bad.jsonl"
    path.write_text(line + "\n")
    _, _, err = run_cli("run", path, "-q")
    e = caught.value
    assert e.column == 24, e.column  # the value "far", counted from 1
    assert f"{path}:1:{e.column}: {e}" in err.splitlines(), err


def test_a_run_skips_bad_lines_with_the_words_run_prints(run_cli, tmp_path):
    lines = [json.dumps(f) for f in FRAMES]
    lines[1:1] = ['{"t": 0.05, "distance": -5}', "not json", '{"t": 0.06, "face": "maybe"}']
    path = tmp_path / "some_bad.jsonl"
    path.write_text("\n".join(lines) + "\n")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        ticks = appraise.Agent().run(path)
    assert len(ticks) == 3
    _, out, err = run_cli("run", path, "-q", "--trace", "-")
    assert [t.to_dict() for t in ticks] == [json.loads(line) for line in out.splitlines()]
    reported = [line for line in err.splitlines() if line.startswith(f"{path}:")]
    assert len(reported) == 3, err
    assert [str(w.message) for w in seen] == reported
    assert all(w.category is appraise.FrameWarning for w in seen)


def test_a_strict_run_stops_at_the_first_bad_line(tmp_path):
    lines = [json.dumps(f) for f in FRAMES]
    lines.insert(2, '{"t": 0.15, "face": "yes"}')
    with pytest.raises(appraise.FrameError) as caught:
        appraise.Agent().run(lines, strict=True)
    e = caught.value
    assert (e.line, e.field, e.column) == (3, "face", 21)
    assert str(e).startswith("line 3, column 21: field `face`: "), str(e)
    assert [t.t for t in e.ticks] == [0.0, 0.1]


def test_a_missing_recording_is_an_os_error_naming_it(run_cli, tmp_path):
    """D5: the path, the errno and the command line's words."""
    missing = tmp_path / "nothing.jsonl"
    with pytest.raises(FileNotFoundError) as caught:
        appraise.Agent().run(missing)
    e = caught.value
    assert (e.errno, e.filename) == (errno.ENOENT, str(missing))
    assert e.strerror == "cannot open the recording: No such file or directory"
    _, _, err = run_cli("run", missing)
    assert f"cannot open `{missing}`: No such file or directory" in err
    with pytest.raises(IsADirectoryError) as caught:
        appraise.Crowd().run(tmp_path)
    e = caught.value
    assert (e.errno, e.filename) == (errno.EISDIR, str(tmp_path))
    assert "is a directory, not a file of frames" in str(e)
    _, _, err = run_cli("run", tmp_path)
    assert "is a directory, not a file of frames" in err
    with pytest.raises(FileNotFoundError, match="feed a JSON line"):
        appraise.Agent().run('{"t": 0.0}')


def test_wrong_arguments_are_refused():
    with pytest.raises(ValueError, match="dialect"):
        appraise.Agent(dialect="xml")
    with pytest.raises(ValueError, match="rate"):
        appraise.Agent(rate=0)
    with pytest.raises(ValueError, match="max_gap"):
        appraise.Agent(max_gap=1e9)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        appraise.classify(2, 0)
    with pytest.raises(TypeError):
        appraise.Agent().feed(42)
    with pytest.raises(TypeError):
        appraise.Agent().run([1, 2])


def test_a_crowd_refuses_a_frame_without_its_agent():
    crowd = appraise.Crowd()
    with pytest.raises(appraise.FrameError) as caught:
        crowd.feed({"t": 0.0})
    assert caught.value.field == "agent"
    with pytest.raises(appraise.FrameError):
        crowd.feed('{"agent": 7, "t": 0.0}')
    assert len(crowd) == 0
