"""Every wire message of sphflume as a dataclass, one field per schema property, named as on the wire.

The Rust types in `src/wire/` are the source; `schemas/` is generated from them and shipped in this package. The
test `tests/python/test_package.py` walks every schema and checks that each property maps to a field of the
same name and type (and that required properties have no default), so a schema change fails it until this file
follows. Decoding validates against the shipped schema first (`validate=False` skips that); encoding writes what
the node writes: `None` is written as `null`, except for the fields the Rust side leaves out when empty
(`omit`).

Units are in the names, as on the wire: `_s` seconds, `_m` metres, `_m_s` metres per second; a probe's `unit`
names the unit of its `value` (`m`, `Pa`, `N/m`).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import types
import typing
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

from .schema import validate as _validate

Mode = Literal["lockstep", "realtime", "free", "batch"]

# Message classes by schema name.
MESSAGES: dict[str, type] = {}


def _omit(empty: Any = None) -> Any:
    """A field the node leaves out of a message when it is `None` (or empty, for `empty=list`/`dict`)."""
    if empty is None:
        return field(default=None, metadata={"omit": "none"})
    return field(default_factory=empty, metadata={"omit": "empty"})


def message(name: str):
    """Make a class a message of schema `name`: a dataclass with a last field `schema` whose value is `name`."""

    def wrap(cls):
        cls.__annotations__["schema"] = "str"
        cls.schema = field(default=name, repr=False)
        cls = dataclass(cls)
        cls.SCHEMA = name
        MESSAGES[name] = cls
        return cls

    return wrap


class Message:
    """What every message can do: decode from JSON (validated), encode back to what the node writes."""

    SCHEMA: ClassVar[str]

    @classmethod
    def from_dict(cls, d: dict[str, Any], validate: bool = True):
        if validate:
            _validate(d, cls.SCHEMA)
        elif d.get("schema") != cls.SCHEMA:
            raise ValueError(f"not a {cls.SCHEMA} message: schema = {d.get('schema')!r}")
        return _decode(cls, d)

    @classmethod
    def from_json(cls, payload: bytes | str, validate: bool = True):
        return cls.from_dict(json.loads(payload), validate)

    def to_dict(self) -> dict[str, Any]:
        return _encode(self)

    def to_json(self) -> bytes:
        return json.dumps(self.to_dict(), allow_nan=False).encode()


def decode(d: dict[str, Any], validate: bool = True) -> Message:
    """A message of whichever schema its `schema` field names."""
    cls = MESSAGES.get(d.get("schema")) if isinstance(d, dict) else None
    if cls is None:
        raise ValueError(f"not a sphflume message: schema = {d.get('schema') if isinstance(d, dict) else d!r}")
    return cls.from_dict(d, validate)


@functools.cache
def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _decode(tp: Any, v: Any) -> Any:
    if v is None:
        return None
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        (inner,) = [a for a in typing.get_args(tp) if a is not type(None)]
        return _decode(inner, v)
    if origin is list:
        (inner,) = typing.get_args(tp)
        return [_decode(inner, x) for x in v]
    if origin is dict:
        _, inner = typing.get_args(tp)
        return {k: _decode(inner, x) for k, x in v.items()}
    if dataclasses.is_dataclass(tp):
        hints = _hints(tp)
        return tp(**{f.name: _decode(hints[f.name], v[f.name]) for f in dataclasses.fields(tp) if f.name in v})
    if tp is float and isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def _encode(v: Any) -> Any:
    if dataclasses.is_dataclass(v):
        out = {}
        for f in dataclasses.fields(v):
            x = getattr(v, f.name)
            omit = f.metadata.get("omit")
            if (omit == "none" and x is None) or (omit == "empty" and not x):
                continue
            out[f.name] = _encode(x)
        return out
    if isinstance(v, list):
        return [_encode(x) for x in v]
    if isinstance(v, dict):
        return {k: _encode(x) for k, x in v.items()}
    return v


# ---- paddle/cmd (in) and what refused it before the component ----


@message("sphflume.paddle_cmd.v1")
class PaddleCmd(Message):
    """`paddle/cmd`: reach displacement `x_m` (m from rest, positive into the flume) with velocity `u_m_s` (m/s)
    at simulated time `t_s` (s)."""

    t_s: float
    x_m: float
    u_m_s: float


@message("sphflume.rejected.v1")
class Rejected(Message):
    """Recorded on `paddle/cmd/rejected`: a command refused before it reached the component (`code` `malformed`)."""

    t_s: float
    code: str
    message: str


# ---- outputs: gauges and wall/loads ----


@dataclass
class ProbeValue:
    """One probe's value at one time, in `unit`, with its kind and place (`x_m`, `y_m`, `wall` where it has one);
    `sampling` (`mean`, `impulse`, `instant`) for load probes."""

    name: str
    kind: str
    unit: str
    value: float
    x_m: float | None = _omit()
    y_m: float | None = _omit()
    wall: str | None = _omit()
    sampling: str | None = _omit()


@message("sphflume.gauges.v2")
class Gauges(Message):
    """`gauges`: the water's probes (surface elevations, run-up, fronts, column heights) and the paddle's state."""

    id: str
    t_s: float
    step: int
    paddle_x_m: float
    paddle_u_m_s: float
    gauges: list[ProbeValue]


@message("sphflume.wall_loads.v2")
class WallLoads(Message):
    """`wall/loads`: pressures (Pa) and forces on walls and paddle (N per metre of width)."""

    id: str
    t_s: float
    step: int
    loads: list[ProbeValue]


@dataclass
class Outputs:
    """Every output at one time (a `ctl/step` reply's `outputs`): every probe of the scene, in scene order."""

    t_s: float
    step: int
    paddle_x_m: float
    paddle_u_m_s: float
    probes: list[ProbeValue]

    def values(self) -> dict[str, float]:
        """Probe name -> value."""
        return {p.name: p.value for p in self.probes}


# ---- control: status, ctl/step, ctl/* replies, recorded events ----


@dataclass
class SimError:
    """A blow-up: when (`time_s`, `step`, `stage`), which particle, and what (`failure`, tagged by `kind`)."""

    time_s: float
    step: int
    stage: str
    failure: dict[str, Any]
    particle: int | None = None


@message("sphflume.status.v2")
class Status(Message):
    """`status`: time, step, particles, mode, command counters by reason, the last error, and the episode (resets
    so far)."""

    id: str
    mode: Mode
    paused: bool
    finished: bool
    lag_s: float
    dropped_inbound: int
    episode: int
    t_s: float
    step: int
    dt_s: float
    particles: int
    accepted_commands: int
    rejected_commands: dict[str, int]
    last_error: str | None = None
    last_rejection: str | None = None
    failure: SimError | None = None
    lost_particles: int = 0

    def commands_counted(self) -> int:
        """Every paddle command the node has taken: accepted, rejected by reason, or dropped by its full queue."""
        return self.accepted_commands + sum(self.rejected_commands.values()) + self.dropped_inbound


@message("sphflume.step_request.v1")
class StepRequest(Message):
    """`ctl/step` payload: advance by `h_s` (s; the node's publication interval if `None`)."""

    h_s: float | None = _omit()


@dataclass
class SceneInfo:
    """The scene a node runs, as `ctl/state` reports it: the file's path and text, `--set` overrides, fingerprint,
    end time and publication interval (s), and whether the paddle takes commands."""

    source: str
    text: str
    overrides: list[str]
    fingerprint: str
    end_time_s: float
    interval_s: float
    takes_commands: bool


@message("sphflume.control_reply.v2")
class ControlReply(Message):
    """The reply to every `ctl/*` query: `ok`, or `error` says why; `outputs` after a step, `scene` for state."""

    id: str
    action: str
    ok: bool
    mode: Mode
    paused: bool
    t_s: float
    error: str | None = None
    outputs: Outputs | None = _omit()
    scene: SceneInfo | None = _omit()


@message("sphflume.control_event.v1")
class ControlEvent(Message):
    """Recorded on `ctl/events`: a `reset`, `pause` or `resume` at simulated time `t_s` (s)."""

    t_s: float
    action: str


# ---- sweep workers ----


@dataclass
class PointSpec:
    """A sweep point: case, particle spacing (m) and method variant."""

    case: str
    dx_m: float
    variant: str


@message("sphflume.work_request.v1")
class WorkRequest(Message):
    """`worker/<id>/run`: a scene as text (with the files it names), overrides, and optionally one sweep point."""

    id: str
    scene_name: str
    scene_text: str
    files: dict[str, str] = _omit(dict)
    overrides: list[str] = _omit(list)
    point: PointSpec | None = _omit()


@dataclass
class PointResult:
    """A sweep point as a worker measured it (the columns of `sweep.csv`)."""

    case: str
    variant: str
    dx_m: float
    scale: str
    per_scale: float
    particles: int
    wall_s: float
    status: str
    error: float | None = None
    steps: int | None = _omit()


@message("sphflume.work_reply.v1")
class WorkReply(Message):
    """A worker's answer: the point, or the run's summary and `series.csv`; otherwise `error` says why."""

    id: str
    worker: str
    ok: bool
    busy: bool
    served: int
    refused: int
    error: str | None = None
    point: PointResult | None = _omit()
    summary: Any = _omit()
    series_csv: str | None = _omit()


# ---- particles (foxglove.PointCloud) ----


@dataclass
class Timestamp:
    sec: int
    nsec: int


@dataclass
class Vector3:
    x: float
    y: float
    z: float


@dataclass
class Quaternion:
    x: float
    y: float
    z: float
    w: float


@dataclass
class Pose:
    position: Vector3
    orientation: Quaternion


@dataclass
class PackedElementField:
    """A field of each point: name, byte offset, and Foxglove's numeric type (7 FLOAT32, 8 FLOAT64, ...)."""

    name: str
    offset: int
    type: int


@dataclass
class PointCloud(Message):
    """Recorded on `particles`: Foxglove's `foxglove.PointCloud` (no `schema` field: Foxglove's own schema).
    `data` is the points, little-endian, base64; `sphflume.recording.points` decodes them into an array."""

    SCHEMA: ClassVar[str] = "foxglove.PointCloud"

    timestamp: Timestamp
    frame_id: str
    pose: Pose
    point_stride: int
    fields: list[PackedElementField]
    data: str

    @classmethod
    def from_dict(cls, d: dict[str, Any], validate: bool = True):
        if validate:
            _validate(d, cls.SCHEMA)
        return _decode(cls, d)


MESSAGES[PointCloud.SCHEMA] = PointCloud
