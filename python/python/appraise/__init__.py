"""appraise: an emotional state a social robot or a virtual character derives
itself, on the fly, from what it perceives (the ROBIN appraisal model).

    import appraise
    agent = appraise.Agent(appraise.Profile(), seed=0)
    tick = agent.feed({"t": 0.0, "human_present": True, "distance": 1.2})
    if tick is not None:
        print(tick.emotion, tick.valence, tick.arousal, tick.winner)

The engine is Rust (``appraise._appraise``); a frame, a tick and a
diagnostic are those of the ``appraise`` command line.
"""

import os
from typing import Any, Iterable, Literal, Mapping, Optional, TypedDict, Union

from ._appraise import (
    Agent,
    AppraiseError,
    Crowd,
    Diagnostic,
    FrameError,
    FrameWarning,
    Profile,
    ProfileError,
    Run,
    Tick,
    __version__,
    check,
    classify,
    to_columns,
    to_pandas,
)

Frame = Union[Mapping[Any, Any], str]
"""A percept frame: a mapping of channel values (with `t`, seconds; a dict,
a pandas row's `to_dict()`), or a JSON line."""

Source = Union[str, "os.PathLike[str]", Iterable[Frame]]
"""A recording: the path of a JSON Lines file, or an iterable of frames."""


class MotiveDict(TypedDict):
    """One motive of `Tick.motives`, as the trace has it."""

    state: Literal["idle", "engaged"]
    satisfaction: Optional[float]
    active: bool
    inhibited: bool
    event: Literal[
        "none", "engaged", "released", "blocked", "inhibited",
        "satisfying", "dissatisfying", "steady", "completed",
    ]


class MoodDict(TypedDict):
    """`Tick.mood`, as the trace has it."""

    valence: float
    arousal: float
    word: str


__all__ = [
    "Agent",
    "AppraiseError",
    "Crowd",
    "Diagnostic",
    "Frame",
    "FrameError",
    "FrameWarning",
    "MoodDict",
    "MotiveDict",
    "Profile",
    "ProfileError",
    "Run",
    "Source",
    "Tick",
    "__version__",
    "check",
    "classify",
    "to_columns",
    "to_pandas",
]
