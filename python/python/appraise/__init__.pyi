"""Type stubs of the appraise package (the Rust extension `appraise._appraise`)."""

import os
from typing import Any, Iterable, Literal, Mapping, Optional, TypedDict, Union, final, overload

__version__: str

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

Frame = Union[Mapping[Any, Any], str]
"""A percept frame: a mapping of channel values (with `t`, seconds), or a JSON line."""

Source = Union[str, "os.PathLike[str]", Iterable[Frame]]
"""A recording: the path of a JSON Lines file, or an iterable of frames."""

class MotiveDict(TypedDict):
    state: Literal["idle", "engaged"]
    satisfaction: Optional[float]
    active: bool
    inhibited: bool
    event: Literal[
        "none", "engaged", "released", "blocked", "inhibited",
        "satisfying", "dissatisfying", "steady", "completed",
    ]

class MoodDict(TypedDict):
    valence: float
    arousal: float
    word: str

class AppraiseError(Exception):
    """The base of appraise's own exceptions."""

class ProfileError(AppraiseError):
    """A profile that does not load."""
    diagnostics: list[Diagnostic]
    """Every problem of the profile (errors and warnings), by position."""

class FrameError(AppraiseError):
    """A frame that was refused; the agent is as it was, its clock included."""
    field: Optional[str]
    """The field at fault (`distance`, `t`, an unknown channel's key), or None."""
    message: str
    """What is wrong, in the words `appraise run` prints."""
    line: Optional[int]
    """The line of the recording (from 1), or None for a frame fed alone."""
    column: Optional[int]
    """The column in the line (from 1, in characters) of the value at fault, or None."""
    ticks: list[Tick]
    """Set by a strict run: the ticks before the bad line."""

class FrameWarning(UserWarning):
    """A frame skipped by a run that is not strict (`line N: ...`), or passed over by `feed`."""

@final
class Diagnostic:
    """One problem of a profile, as `appraise check --json` reports it."""
    @property
    def code(self) -> str: """The stable code (`E0100`)."""
    @property
    def severity(self) -> Literal["error", "warning"]: ...
    @property
    def message(self) -> str: ...
    @property
    def file(self) -> Optional[str]: """The file, as the user can open it (None: the profile as a whole)."""
    @property
    def line(self) -> Optional[int]: """First line, from 1."""
    @property
    def column(self) -> Optional[int]: """First column, from 1, in characters."""
    @property
    def end_line(self) -> Optional[int]: ...
    @property
    def end_column(self) -> Optional[int]: """The column after the last character."""
    @property
    def label(self) -> Optional[str]: """The text under the caret."""
    @property
    def help(self) -> Optional[str]: """How to fix it."""
    @property
    def rendered(self) -> str: """As `appraise check` prints it, with the source line."""

@final
class Profile:
    """A profile, loaded and checked once; any number of agents share it."""
    def __new__(cls, path: Union[str, "os.PathLike[str]", None] = None) -> Profile:
        """The profile directory at `path`, or the embedded default (ROBIN).
        Raises ProfileError when it has errors."""
    @property
    def origin(self) -> str: ...
    @property
    def warnings(self) -> list[Diagnostic]: ...
    @property
    def channels(self) -> list[str]: ...
    @property
    def motives(self) -> list[str]: ...
    @property
    def emotions(self) -> list[str]: ...
    def classify(self, valence: float, arousal: float) -> str:
        """The emotion word at (valence, arousal), each in [-1, 1]."""

@final
class Tick:
    """What one tick did; `to_dict()` is its line of `appraise run --trace`."""
    @property
    def tick(self) -> int: ...
    @property
    def t(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def emotion(self) -> str: ...
    @property
    def valence(self) -> float: ...
    @property
    def arousal(self) -> float: ...
    @property
    def arousal_event(self) -> Literal["set", "decayed"]: ...
    @property
    def angle_deg(self) -> float: """Degrees."""
    @property
    def angle(self) -> float: """`angle_deg`."""
    @property
    def radius(self) -> float: ...
    @property
    def blend(self) -> dict[str, float]: """The two words around (V, A) and their weights."""
    @property
    def winner(self) -> Optional[str]: ...
    @property
    def zone(self) -> str: ...
    @property
    def intensity(self) -> float: ...
    @property
    def stimulus(self) -> float: ...
    @property
    def motives(self) -> dict[str, MotiveDict]: ...
    @property
    def mood(self) -> Optional[MoodDict]: """The mood after this tick (a profile with `[mood]`), else None."""
    @property
    def action(self) -> Optional[str]: """The id of this tick's action (`a3`)."""
    @property
    def actions(self) -> list[str]: """The XML documents of this tick's actions."""
    @property
    def agent(self) -> Optional[str]: """A Crowd's agent; None for an Agent's tick."""
    @property
    def resync(self) -> bool: ...
    @property
    def why(self) -> Optional[dict[str, Any]]: """The explanation (`run --why`), from an Agent(why=True)."""
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...

@final
class Agent:
    """One agent on a profile, ticking as `appraise run` ticks."""
    def __new__(
        cls,
        profile: Optional[Profile] = None,
        seed: int = 0,
        *,
        rate: float = 10.0,
        max_gap: Optional[float] = None,
        dialect: Literal["bml", "robin"] = "bml",
        pretty: bool = False,
        why: bool = False,
        tick_rate: Optional[float] = None,
        clock: Literal["frames", "wall"] = "frames",
    ) -> Agent: ...
    @property
    def profile(self) -> Profile: ...
    @property
    def seed(self) -> int: ...
    @property
    def rate(self) -> float: ...
    @property
    def max_gap(self) -> float: ...
    @property
    def dialect(self) -> Literal["bml", "robin"]: ...
    @property
    def pretty(self) -> bool: ...
    @property
    def why(self) -> bool: ...
    @property
    def tick_rate(self) -> Optional[float]: ...
    @property
    def clock(self) -> Literal["frames", "wall"]: ...
    def update(self, frame: Frame) -> list[Tick]:
        """At a tick rate: merge a frame into the held percepts; the ticks due before it."""
    def advance(self, now: Optional[float] = None) -> list[Tick]:
        """At a tick rate: the ticks due up to `now` (the wall clock's, with clock="wall")."""
    def finish(self) -> list[Tick]:
        """At a tick rate, at a recording's end: one last tick if updates came after the last."""
    @property
    def last(self) -> Optional[Tick]: """The last tick, without feeding; None before the first."""
    @property
    def mood(self) -> Optional[MoodDict]: """The mood after the last tick, or None."""
    def feed(self, frame: Frame) -> Optional[Tick]:
        """Tick on one frame; None for a blank line or a frame the clock
        passes over (the first of a run warns). Raises FrameError."""
    @overload
    def run(self, source: Source, *, strict: bool = False, columns: Literal[False] = False) -> list[Tick]:
        """Tick on a whole recording, in Rust with the GIL released."""
    @overload
    def run(self, source: Source, *, strict: bool = False, columns: Literal[True]) -> dict[str, Any]:
        """Tick on a whole recording: the dict of `to_columns` of its ticks."""
    def iter_run(self, source: Source, *, strict: bool = False) -> Run:
        """Tick on a recording a chunk at a time: an iterator of its ticks."""
    def reset(self) -> None:
        """Start the session over, as the agent was made."""
    def copy(self) -> Agent:
        """A copy of the agent as it is now (a what-if branch)."""
    def __copy__(self) -> Agent: ...
    def __deepcopy__(self, memo: Any, /) -> Agent: ...

@final
class Run:
    """A run in progress (`Agent.iter_run`): iterate it for the ticks."""
    def __iter__(self) -> Run: ...
    def __next__(self) -> Tick: ...

@final
class Crowd:
    """Many agents in one stream, as `appraise run --agents` runs them."""
    def __new__(
        cls,
        profile: Optional[Profile] = None,
        seed: int = 0,
        *,
        key: str = "agent",
        rate: float = 10.0,
        max_gap: Optional[float] = None,
        dialect: Literal["bml", "robin"] = "bml",
        pretty: bool = False,
    ) -> Crowd: ...
    @property
    def agents_alive(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def feed(self, frame: Frame) -> Optional[Tick]: ...
    @overload
    def run(self, source: Source, *, strict: bool = False, columns: Literal[False] = False) -> list[Tick]: ...
    @overload
    def run(self, source: Source, *, strict: bool = False, columns: Literal[True]) -> dict[str, Any]: ...

def check(path: Union[str, "os.PathLike[str]", None] = None) -> list[Diagnostic]:
    """Every diagnostic of the profile at `path` (the embedded default when None)."""

def classify(valence: float, arousal: float) -> str:
    """The emotion word of the default profile at (valence, arousal)."""

def to_columns(ticks: Iterable[Tick]) -> dict[str, Any]:
    """The ticks as columns: one per key of the flattened trace line."""

def to_pandas(ticks: Iterable[Tick]) -> Any:
    """The ticks as a pandas DataFrame of `to_columns(ticks)`."""
