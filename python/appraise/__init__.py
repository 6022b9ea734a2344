"""appraise: an emotional state a social robot or a virtual character derives
itself, on the fly, from what it perceives (the ROBIN appraisal model).

    import appraise
    agent = appraise.Agent(appraise.Profile(), seed=0)
    tick = agent.feed({"t": 0.0, "human_present": True, "distance": 1.2})
    print(tick.emotion, tick.valence, tick.arousal, tick.winner)

The engine is Rust (``appraise._appraise``); a frame, a tick and a
diagnostic are those of the ``appraise`` command line.
"""

from ._appraise import (
    Agent,
    AppraiseError,
    Crowd,
    Diagnostic,
    FrameError,
    FrameWarning,
    Profile,
    ProfileError,
    Tick,
    __version__,
    check,
    classify,
    to_columns,
    to_pandas,
)

__all__ = [
    "Agent",
    "AppraiseError",
    "Crowd",
    "Diagnostic",
    "FrameError",
    "FrameWarning",
    "Profile",
    "ProfileError",
    "Tick",
    "__version__",
    "check",
    "classify",
    "to_columns",
    "to_pandas",
]
