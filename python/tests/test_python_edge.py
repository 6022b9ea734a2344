"""Where the package meets its users' Python: NumPy and pandas values,
mappings, what `feed` returns None for, refused frames and the clock,
reset and copy, warnings that point at the caller, seeds, threads and
Ctrl-C, columns for pandas, equality."""

import copy
import json
import os
import signal
import sys
import threading
import time
import types
import warnings

import pytest

import appraise
from conftest import ROOT

np = pytest.importorskip("numpy")
pd = pytest.importorskip("pandas")

FIRST = ROOT / "examples" / "first_encounter.jsonl"
FRAMES = [json.loads(line) for line in FIRST.read_text().splitlines() if line.strip()]


def same(a, b, shift=0.0):
    """Two agents in the same state: the same next ticks on more of the
    recording (its `t` shifted by `shift`)."""
    for f in FRAMES[10:20]:
        f = {**f, "t": f["t"] + shift}
        assert a.feed(f).to_json() == b.feed(f).to_json()


# D1: NumPy scalars of every width, 0-d arrays and pandas' missing values.
@pytest.mark.parametrize(
    "value, plain",
    [
        (np.True_, True),
        (np.False_, False),
        (np.bool_(True), True),
        (np.array(True), True),
        (np.array([True]).any(), True),
        (np.float64(0.5) > 0.25, True),
        (pd.NA, None),
    ],
)
def test_numpy_and_pandas_booleans_are_booleans(value, plain):
    got = appraise.Agent().feed({"t": 0.0, "human_present": value, "face": value})
    want = appraise.Agent().feed({"t": 0.0, "human_present": plain, "face": plain})
    assert got.to_json() == want.to_json()


@pytest.mark.parametrize(
    "make",
    [np.float16, np.float32, np.float64, np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint64,
     lambda x: np.array(x, dtype=np.float32), lambda x: np.array(x, dtype=np.int64)],
)
def test_numpy_numbers_of_every_width_are_numbers(make):
    got = appraise.Agent().feed({"t": make(2), "human_present": True, "distance": make(1)})
    want = appraise.Agent().feed({"t": 2.0, "human_present": True, "distance": float(make(1))})
    assert got.to_json() == want.to_json()


def test_numpy_refusals_say_what_the_value_is():
    with pytest.raises(appraise.FrameError, match="found an array"):
        appraise.Agent().feed({"t": 0.0, "distance": np.array([1.0, 2.0])})
    with pytest.raises(appraise.FrameError, match="expected true, false or null, found the number 1"):
        appraise.Agent().feed({"t": 0.0, "face": np.int64(1)})
    with pytest.raises(appraise.FrameError, match="not finite"):
        appraise.Agent().feed({"t": 0.0, "distance": np.float32("nan")})


def test_pandas_rows_run_as_their_frames():
    df = pd.DataFrame(FRAMES[:30])
    rows = df.astype(object).where(df.notna(), None).to_dict("records")
    assert [t.to_json() for t in appraise.Agent().run(rows)] == [t.to_json() for t in appraise.Agent().run(FRAMES[:30])]
    row = df.iloc[3]
    got = appraise.Agent().feed({k: row[k] for k in df.columns if row[k] is not pd.NA and not pd.isna(row[k])})
    assert got.to_json() == appraise.Agent().feed(FRAMES[3]).to_json().replace('"tick":0', '"tick":0')


def test_any_mapping_is_a_frame():
    frame = types.MappingProxyType(FRAMES[0])
    assert appraise.Agent().feed(frame).to_json() == appraise.Agent().feed(FRAMES[0]).to_json()
    assert len(appraise.Agent().run([frame])) == 1


# D7: one frame, or a table, given to run.
def test_run_refuses_a_frame_or_a_table_with_a_hint():
    with pytest.raises(TypeError, match=r"feed\(frame\)"):
        appraise.Agent().run(FRAMES[0])
    with pytest.raises(TypeError, match=r"feed\(frame\)"):
        appraise.Crowd().run(types.MappingProxyType({"agent": "a", "t": 0.0}))
    with pytest.raises(TypeError, match=r'df.to_dict\("records"\)'):
        appraise.Agent().run(pd.DataFrame(FRAMES[:3]))


# D2 and D3: what feed returns None for; a refused frame changes nothing.
def test_feed_returns_none_for_a_blank_line_and_a_frame_the_clock_passes_over():
    agent = appraise.Agent()
    for f in FRAMES[:5]:
        agent.feed(f)
    assert agent.feed("") is None and agent.feed("   ") is None
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert agent.feed({"t": 0.0}) is None  # a perception node restarted
        assert agent.feed({"t": 0.1}) is None
        third = agent.feed({"t": 0.2})
    assert third.resync and third.tick == 5
    assert [w.category for w in seen] == [appraise.FrameWarning]
    assert "is earlier than the previous frame's 0.4" in str(seen[0].message)
    with pytest.warns(appraise.FrameWarning, match=r"more than max_gap 30 s; frame skipped"):
        assert agent.feed({"t": 1000.0}) is None


def test_a_refused_frame_leaves_the_agent_as_it_was_clock_included():
    victim, control = appraise.Agent(), appraise.Agent()
    for f in FRAMES[:5]:
        victim.feed(f)
        control.feed(f)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for agent in (victim, control):
            assert agent.feed({"t": 1000.0}) is None  # off the timeline: counted toward a resync
        for bad in ({"t": 1000.1, "distance": "near"}, {"t": 1e300}, {"t": 1000.1, "nose": 1}, '{"t": 1000.1'):
            with pytest.raises(appraise.FrameError):
                victim.feed(bad)
        for t in (1000.1, 1000.2):
            a, b = victim.feed({"t": t}), control.feed({"t": t})
            assert (a and a.to_json()) == (b and b.to_json())
    same(victim, control, 1000.3 - FRAMES[10]["t"])


def test_reset_starts_over_and_copy_branches():
    agent = appraise.Agent(seed=7)
    first = agent.run(FIRST)
    branch = agent.copy()
    assert copy.copy(agent).last == agent.last == branch.last == first[-1]
    assert copy.deepcopy(agent).last == first[-1]
    more = {"t": 14.0, "human_present": True, "distance": 0.5}
    assert branch.feed(more) == agent.copy().feed(more)
    assert agent.last == first[-1], "feeding the copy changed the original"
    agent.reset()
    assert agent.last is None and agent.seed == 7
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = agent.run(FIRST)
    assert again == first


def test_an_agent_tells_its_settings_and_last_tick_without_feeding():
    agent = appraise.Agent(appraise.Profile(ROOT / "profiles" / "lively"), seed=3, rate=20.0, max_gap=5.0, dialect="robin")
    assert (agent.seed, agent.rate, agent.max_gap, agent.dialect, agent.pretty, agent.why) == (3, 20.0, 5.0, "robin", False, False)
    assert agent.last is None and agent.mood is None
    tick = agent.feed(FRAMES[0])
    assert agent.last == tick and agent.mood == tick.mood is not None


# D4: a FrameWarning points at the line that called.
def test_a_frame_warning_points_at_the_caller(tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text('{"t": 0.0}\nnot json\n')
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        line = sys._getframe().f_lineno + 1
        appraise.Agent().run(path)
        appraise.Agent().run(["", "not json"])
        agent = appraise.Agent()
        agent.feed({"t": 5.0})
        agent.feed({"t": 1.0})
    assert [(w.filename, w.lineno) for w in seen] == [(__file__, line), (__file__, line + 1), (__file__, line + 4)]


# D11: a seed out of range names the argument.
def test_a_seed_out_of_range_names_the_argument():
    for bad in (-1, 2**64):
        with pytest.raises(OverflowError, match=r"seed must be an int in \[0, 2\*\*64\)"):
            appraise.Agent(seed=bad)
        with pytest.raises(OverflowError, match="seed"):
            appraise.Crowd(seed=bad)
    assert appraise.Agent(seed=np.uint64(2**64 - 1)).seed == 2**64 - 1


def test_a_frame_error_made_by_hand_has_the_attributes():
    e = appraise.FrameError("x")
    assert (e.field, e.line, e.column, e.message) == (None, None, None, "")


def big_recording(tmp_path, n):
    line = json.dumps({"human_present": True, "distance": 1.5, "looking": "forward"})
    path = tmp_path / "long.jsonl"
    path.write_text((line + "\n") * n)
    return path


# D6: a call on a running agent waits without the GIL.
@pytest.mark.parametrize("make", [appraise.Agent, appraise.Crowd])
def test_a_call_on_a_running_agent_does_not_freeze_python(tmp_path, make):
    path = big_recording(tmp_path, 400_000)
    if make is appraise.Crowd:
        line = json.dumps({"agent": "a", "human_present": True, "distance": 1.5})
        path.write_text((line + "\n") * 400_000)
    agent = make()
    started = threading.Event()

    def work():
        started.set()
        agent.run(path)

    beats = []

    def heartbeat():
        while worker.is_alive():
            beats.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    time.sleep(0.05)
    beater = threading.Thread(target=heartbeat)
    beater.start()
    repr(agent)  # waits for the run, without the GIL
    worker.join()
    beater.join()
    gaps = [b - a for a, b in zip(beats, beats[1:])]
    assert beats and max(gaps, default=0) < 0.25, max(gaps, default=0)


# D10: Ctrl-C stops a long run soon and keeps the ticks made.
@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="needs setitimer")
def test_a_long_run_stops_on_ctrl_c(tmp_path):
    path = big_recording(tmp_path, 3_000_000)
    agent = appraise.Agent()
    fired = {}

    def interrupt(*_):
        fired["at"] = time.perf_counter()
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, 0.1)
        with pytest.raises(KeyboardInterrupt) as caught:
            agent.run(path)
        stopped = time.perf_counter()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    # From the signal to the exception, the ticks made included.
    assert "at" in fired and stopped - (start + 0.1) < 0.1, stopped - (start + 0.1)
    ticks = caught.value.ticks
    assert 0 < len(ticks) < 3_000_000
    assert [t.tick for t in ticks[:3]] == [0, 1, 2]
    assert agent.last.tick >= ticks[-1].tick


# D9: to_dict is the trace line, attributes and keys agree, columns.
def test_to_dict_keys_are_attributes_of_the_same_value():
    for tick in appraise.Agent().run(FIRST):
        d = tick.to_dict()
        assert d == json.loads(tick.to_json()) and list(d) == list(json.loads(tick.to_json()))
        for key, value in d.items():
            assert getattr(tick, key) == value, key
        assert tick.motives is tick.motives, "motives is built once"


def test_columns_equal_the_flattened_trace(run_cli):
    ticks = appraise.Agent().run(FIRST)
    got = appraise.to_pandas(ticks)
    want = pd.json_normalize([json.loads(line) for line in run_cli("run", FIRST, "-q", "--trace", "-")[1].splitlines()])
    assert set(got.columns) == set(want.columns) | {"dt", "resync"}
    both = lambda df: df[list(want.columns)].astype(object).where(df[list(want.columns)].notna(), None)
    assert both(got).to_dict("records") == both(want).to_dict("records")
    direct = appraise.Agent().run(FIRST, columns=True)
    assert set(direct) == set(got.columns)
    assert all(list(direct[k]) == list(appraise.to_columns(ticks)[k]) or k.startswith(("blend", "motives", "mood")) for k in direct)
    assert isinstance(direct["valence"], np.ndarray) and direct["valence"].dtype == np.float64


def pickled_ticks(path):
    """In a worker process: the ticks of a recording, pickled back."""
    return appraise.Agent(appraise.Profile(ROOT / "profiles" / "lively"), seed=3).run(path)


def test_ticks_pickle_and_travel_between_processes(tmp_path):
    import multiprocessing
    import pickle
    import shutil

    lively = appraise.Profile(ROOT / "profiles" / "lively")
    for ticks in (
        appraise.Agent().run(FIRST),
        appraise.Agent(lively, dialect="robin", pretty=True).run(FIRST),
        appraise.Crowd().run([{**f, "agent": "npc1"} for f in FRAMES]),
    ):
        back = pickle.loads(pickle.dumps(ticks))
        assert back == ticks and [t.to_dict() for t in back] == [t.to_dict() for t in ticks]
        assert [t.actions for t in back] == [t.actions for t in ticks] and [t.agent for t in back] == [t.agent for t in ticks]
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        (got,) = pool.map(pickled_ticks, [FIRST])
    assert got == pickled_ticks(FIRST) and got[-1].mood is not None
    with pytest.raises(TypeError, match="why=True"):
        pickle.dumps(appraise.Agent(why=True).feed(FRAMES[0]))
    with pytest.raises(TypeError, match="copy"):
        pickle.dumps(appraise.Agent())
    # A profile that changed between pickling and unpickling is refused.
    copy_of = tmp_path / "changed"
    for folder in ("motives", "emotions", "behaviours"):
        shutil.copytree(ROOT / folder, copy_of / folder)
    data = pickle.dumps(appraise.Agent(appraise.Profile(copy_of)).feed(FRAMES[0]))
    (copy_of / "motives" / "greeting.motive").unlink()
    with pytest.raises((ValueError, appraise.ProfileError)):
        pickle.loads(data)
    columns = pickle.loads(pickle.dumps(appraise.to_columns(appraise.Agent().run(FIRST))))
    assert len(columns["valence"]) == len(FRAMES)


def test_ticks_compare_by_what_they_are():
    a, b = appraise.Agent().run(FIRST), appraise.Agent().run(FIRST)
    assert a == b and a[3] != a[4] and hash(a[3]) == hash(b[3])
    assert appraise.Agent(seed=1).run(FIRST) != appraise.Agent(seed=2).run(FIRST)


def test_why_is_the_explanation_run_why_writes(run_cli):
    ticks = appraise.Agent(why=True).run(FIRST)
    _, out, _ = run_cli("run", FIRST, "-q", "--why", "--trace", "-")
    assert [t.to_dict() for t in ticks] == [json.loads(line) for line in out.splitlines()]
    assert ticks[0].why == json.loads(out.splitlines()[0])["why"]
    assert appraise.Agent().feed(FRAMES[0]).why is None


def test_iter_run_gives_the_ticks_of_run_a_chunk_at_a_time(tmp_path):
    path = tmp_path / "many.jsonl"
    lines = [json.dumps({**f, "t": round(f["t"] + 14.0 * k, 3)}) for k in range(150) for f in FRAMES]
    lines.insert(20_000, "not json")
    path.write_text("\n".join(lines) + "\n")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        want = [t.to_json() for t in appraise.Agent().run(path)]
        streamed = appraise.Agent().iter_run(path)
        assert iter(streamed) is streamed
        got = [t.to_json() for t in streamed]
        frames = [t.to_json() for t in appraise.Agent().iter_run(json.loads(line) for line in lines if line != "not json")]
    assert got == want == frames and len(got) == len(lines) - 1 > 16_384
    messages = [str(w.message) for w in seen]
    assert len(messages) == 2 and messages[0] == messages[1] and messages[0].startswith(f"{path}:20001:2: not valid JSON")
    with pytest.raises(appraise.FrameError) as caught:
        for tick in appraise.Agent().iter_run(path, strict=True):
            last = tick
    assert caught.value.line == 20_001 and last.tick == 19_999
    with pytest.raises(FileNotFoundError):
        appraise.Agent().iter_run(tmp_path / "none.jsonl")
    with pytest.raises(TypeError, match="feed"):
        appraise.Agent().iter_run(FRAMES[0])


def test_a_tick_rate_ticks_as_run_tick_rate(run_cli):
    """`tick_rate` (held percepts, run --tick-rate): run, and update then
    finish frame by frame, equal the command line's trace."""
    _, out, _ = run_cli("run", FIRST, "-q", "--tick-rate", "4", "--trace", "-")
    want = [json.loads(line) for line in out.splitlines()]
    assert len(want) > 10
    assert [t.to_dict() for t in appraise.Agent(tick_rate=4).run(FIRST)] == want
    agent = appraise.Agent(tick_rate=4)
    got = [t for f in FRAMES for t in agent.update(f)] + agent.finish()
    assert [t.to_dict() for t in got] == want
    more = agent.advance(agent.last.t + 1.0)
    assert [round(t.t - got[-1].t, 6) for t in more] == [0.25, 0.5, 0.75, 1.0]
    with pytest.raises(ValueError, match="update"):
        agent.feed(FRAMES[0])
    with pytest.raises(ValueError, match="tick_rate"):
        appraise.Agent().update(FRAMES[0])
    with pytest.raises(ValueError, match="tick_rate must be"):
        appraise.Agent(tick_rate=0)


def test_the_wall_clock_times_frames_by_itself():
    agent = appraise.Agent(clock="wall")
    assert agent.clock == "wall"
    ticks = [agent.feed({**f, "t": 1000.0 - i}) for i, f in enumerate(FRAMES[:5])]  # `t` ignored
    ts = [t.t for t in ticks]
    assert ts == sorted(ts) and 0 <= ts[0] and ts[-1] < 5
    live = appraise.Agent(tick_rate=100, clock="wall")
    assert live.update(FRAMES[0]) == []
    time.sleep(0.05)
    assert len(live.advance()) >= 3
    with pytest.raises(ValueError, match="real time"):
        live.run(FIRST)
    with pytest.raises(ValueError, match="clock is"):
        appraise.Agent(clock="cpu")
