"""Ticks from Python against the command line's trace and actions, tick by
tick, on every example recording; many agents against `run --agents`."""

import json

import pytest

import appraise
from conftest import EXAMPLES, ROOT


def cli_trace(run_cli, *args):
    status, out, err = run_cli("run", *args, "--trace", "-", "-q")
    assert status == 0, err
    return [json.loads(line) for line in out.splitlines()]


def cli_actions(run_cli, *args):
    status, out, err = run_cli("run", *args, "-q")
    assert status == 0, err
    return out.splitlines()


@pytest.mark.parametrize("recording", EXAMPLES, ids=lambda p: p.stem)
def test_run_equals_the_cli_trace(run_cli, recording):
    ticks = appraise.Agent(appraise.Profile(), seed=0).run(recording)
    want = cli_trace(run_cli, recording)
    assert len(ticks) == len(want)
    for tick, line in zip(ticks, want):
        assert tick.to_dict() == line
        assert (tick.t, tick.emotion, tick.winner) == (line["t"], line["emotion"], line["winner"])
        assert (tick.valence, tick.arousal, tick.zone) == (line["valence"], line["arousal"], line["zone"])
        assert tick.motives == line["motives"]
        assert tick.action == line["action"]


@pytest.mark.parametrize("recording", EXAMPLES, ids=lambda p: p.stem)
def test_feeding_dicts_equals_the_cli_trace(run_cli, recording):
    agent = appraise.Agent(seed=0)
    frames = [json.loads(line) for line in recording.read_text().splitlines() if line.strip()]
    ticks = [agent.feed(frame) for frame in frames]
    assert [t.to_dict() for t in ticks] == cli_trace(run_cli, recording)


@pytest.mark.parametrize("dialect", ["bml", "robin"])
@pytest.mark.parametrize("recording", EXAMPLES, ids=lambda p: p.stem)
def test_actions_equal_the_cli_actions(run_cli, recording, dialect):
    ticks = appraise.Agent(seed=7, dialect=dialect).run(str(recording))
    got = [xml for t in ticks for xml in t.actions]
    assert got == cli_actions(run_cli, recording, "--seed", "7", "--dialect", dialect)


def test_a_list_of_lines_and_a_list_of_dicts_run_as_the_file(run_cli):
    recording = ROOT / "examples" / "too_close.jsonl"
    lines = recording.read_text().splitlines()
    by_path = [t.to_dict() for t in appraise.Agent().run(recording)]
    assert [t.to_dict() for t in appraise.Agent().run(lines)] == by_path
    assert [t.to_dict() for t in appraise.Agent().run(map(json.loads, lines))] == by_path
    with open(recording) as f:
        assert [t.to_dict() for t in appraise.Agent().run(f)] == by_path


def interleaved():
    """Three agents on three recordings, one line of each in turn, and an end."""
    streams = {
        "npc1": (ROOT / "examples" / "first_encounter.jsonl").read_text().splitlines(),
        "npc2": (ROOT / "examples" / "too_close.jsonl").read_text().splitlines(),
        "npc3": (ROOT / "examples" / "command.jsonl").read_text().splitlines(),
    }
    out = []
    for i in range(max(map(len, streams.values()))):
        for agent, lines in streams.items():
            if i < len(lines):
                out.append(json.dumps({"agent": agent, **json.loads(lines[i])}))
        if i == 30:
            out.append(json.dumps({"agent": "npc3", "end": True}))
    return out


def test_a_crowd_equals_run_agents(run_cli, tmp_path):
    stream = tmp_path / "crowd.jsonl"
    stream.write_text("\n".join(interleaved()) + "\n")
    crowd = appraise.Crowd(seed=3)
    ticks = crowd.run(stream)
    want = cli_trace(run_cli, stream, "--agents", "--seed", "3")
    assert [t.to_dict() for t in ticks] == want
    assert {t.agent for t in ticks} == {"npc1", "npc2", "npc3"}
    assert sorted(crowd.agents_alive) == ["npc1", "npc2", "npc3"]  # npc3 started again after its end
    status, actions, _ = run_cli("run", stream, "--agents", "--seed", "3", "-q")
    assert [x for t in ticks for x in t.actions] == actions.splitlines()


def test_a_crowd_fed_dicts_equals_run_agents(run_cli, tmp_path):
    lines = interleaved()
    stream = tmp_path / "crowd.jsonl"
    stream.write_text("\n".join(lines) + "\n")
    crowd = appraise.Crowd(seed=3)
    ticks = [crowd.feed(json.loads(line)) for line in lines]
    assert [t.to_dict() for t in ticks if t is not None] == cli_trace(run_cli, stream, "--agents", "--seed", "3")
    assert sum(t is None for t in ticks) == 1  # the end
    _, actions, _ = run_cli("run", stream, "--agents", "--seed", "3", "-q")
    assert [x for t in ticks if t is not None for x in t.actions] == actions.splitlines()


@pytest.mark.parametrize("key", ["t", "", "human_present"])
def test_a_crowd_refuses_the_keys_run_agents_refuses(run_cli, key, tmp_path):
    stream = tmp_path / "crowd.jsonl"
    stream.write_text("\n".join(interleaved()) + "\n")
    status, _, err = run_cli("run", stream, "--agents", "--agent-key", key)
    assert status == 2, err
    with pytest.raises(ValueError) as refused:
        appraise.Crowd(key=key)
    # The same words as the command line's, after the argument's name.
    line = next(x for x in err.splitlines() if x.startswith("error: "))
    words = line.removeprefix("error: ").replace("--agent-key ", "").replace(" (--agent-key)", "")
    assert words in str(refused.value), (str(refused.value), err)


def test_same_profile_frames_and_seed_give_the_same_ticks():
    recording = ROOT / "examples" / "two_partners.jsonl"
    a = [t.to_json() for t in appraise.Agent(seed=11).run(recording)]
    b = [t.to_json() for t in appraise.Agent(seed=11).run(recording)]
    assert a == b


@pytest.mark.parametrize("recording", EXAMPLES[:4], ids=lambda p: p.stem)
def test_the_lively_mood_equals_the_cli_trace(run_cli, recording):
    lively = appraise.Profile(ROOT / "profiles" / "lively")
    ticks = appraise.Agent(lively, seed=2).run(recording)
    want = cli_trace(run_cli, recording, "--profile", ROOT / "profiles" / "lively", "--seed", "2")
    assert [t.to_dict() for t in ticks] == want
    assert [t.mood for t in ticks] == [line["mood"] for line in want]
    assert appraise.Agent().run(recording)[0].mood is None
