"""An MCAP recording (`sphflume run --record`, `sphflume serve --record`) read with the `mcap` package (needs
`pip install sphflume[mcap]`) into typed messages and arrays.

Messages are read as a stream, in file order: a recording cut short (a killed process leaves no footer) is read up
to its last finished chunk, and what stopped the reader is kept in `error`. Each channel is taken by its schema
name, not its topic, so the reader does not depend on how topics are spelt (`/gauges`, or `gauges` in recordings
made before the `/`). Log time is simulated time in ns, and never goes back: after a `ctl/reset` it goes on from
the last log time (a new episode, counted in `Status.episode`), while the messages' `t_s` starts again from 0
(`Series.episodes` splits there)."""

from __future__ import annotations

import base64
import json
import os
import pathlib
from dataclasses import dataclass, field

import numpy as np

try:
    from mcap.exceptions import McapError
    from mcap.records import Channel, Metadata, Schema
    from mcap.records import Message as McapMessage
    from mcap.stream_reader import StreamReader
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("sphflume.read_recording needs mcap: pip install 'sphflume[mcap]'") from e

from .messages import MESSAGES, ControlEvent, Gauges, Message, PaddleCmd, PointCloud, Rejected, Status, WallLoads
from .series import Series

SCENE_METADATA = "sphflume.scene"
# Foxglove's numeric types (foxglove.PackedElementField.type) as numpy types, little-endian.
FOXGLOVE_TYPES = {1: "u1", 2: "i1", 3: "<u2", 4: "<i2", 5: "<u4", 6: "<i4", 7: "<f4", 8: "<f8"}


@dataclass
class Record:
    """One message as recorded: its channel's topic and schema name, log and publish times (ns), the bytes, and
    the message decoded (`None` for a schema this package does not know)."""

    topic: str
    schema: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    message: Message | None


@dataclass
class Recording:
    """Everything in a recording, in file order."""

    path: pathlib.Path
    records: list[Record]
    # Metadata records by name; the scene (text, overrides, fingerprint, interval_s, id, mode, version) is
    # `metadata["sphflume.scene"]`.
    metadata: dict[str, dict[str, str]]
    # The JSON Schema each channel carries, by schema name.
    schemas: dict[str, bytes]
    error: Exception | None = None
    _by_schema: dict[str, list] = field(default_factory=dict, repr=False)

    def of(self, cls: type) -> list:
        """The messages of one type (e.g. `Gauges`), in file order."""
        if cls.SCHEMA not in self._by_schema:
            self._by_schema[cls.SCHEMA] = [r.message for r in self.records if r.schema == cls.SCHEMA]
        return self._by_schema[cls.SCHEMA]

    @property
    def scene(self) -> dict[str, str]:
        return self.metadata.get(SCENE_METADATA, {})

    @property
    def gauges(self) -> list[Gauges]:
        return self.of(Gauges)

    @property
    def loads(self) -> list[WallLoads]:
        return self.of(WallLoads)

    @property
    def status(self) -> list[Status]:
        return self.of(Status)

    @property
    def commands(self) -> list[PaddleCmd]:
        return self.of(PaddleCmd)

    @property
    def rejected(self) -> list[Rejected]:
        return self.of(Rejected)

    @property
    def events(self) -> list[ControlEvent]:
        return self.of(ControlEvent)

    def series(self) -> Series:
        """Every recorded output (`gauges` with its `wall/loads`) as arrays, in file order."""
        return Series.from_messages(self.gauges, self.loads)

    def command_arrays(self) -> dict[str, np.ndarray]:
        """The recorded paddle commands: `applied_s` (the log time each arrived, in s: the simulated
        time in the first episode), `t_s`, `x_m`, `u_m_s`."""
        rs = [r for r in self.records if r.schema == PaddleCmd.SCHEMA]
        return {
            "applied_s": np.array([r.log_time_ns * 1e-9 for r in rs]),
            "t_s": np.array([r.message.t_s for r in rs]),
            "x_m": np.array([r.message.x_m for r in rs]),
            "u_m_s": np.array([r.message.u_m_s for r in rs]),
        }

    def particles(self) -> list[tuple[float, np.ndarray]]:
        """Every recorded particle snapshot: (time in s, a structured array with one field per point field, e.g.
        `x`, `y` (0), `z` (the flume's height, Foxglove's z up), `vx`, `vz`, `pressure`, `fluid`)."""
        return [((c.timestamp.sec * 1_000_000_000 + c.timestamp.nsec) / 1e9, points(c)) for c in self.of(PointCloud)]


def points(cloud: PointCloud) -> np.ndarray:
    """A point cloud's points as a structured array, laid out as its `fields` and `point_stride` say."""
    dtype = np.dtype({
        "names": [f.name for f in cloud.fields],
        "formats": [FOXGLOVE_TYPES[f.type] for f in cloud.fields],
        "offsets": [f.offset for f in cloud.fields],
        "itemsize": cloud.point_stride,
    })
    return np.frombuffer(base64.b64decode(cloud.data), dtype=dtype)


def read_recording(path: str | os.PathLike, validate: bool = True) -> Recording:
    """Read every message of an MCAP file in file order, decoded into the package's messages (validated against
    the shipped schemas unless `validate=False`; a message that does not validate raises)."""
    p = pathlib.Path(path)
    records, metadata, schemas, error = [], {}, {}, None
    schema_of: dict[int, Schema] = {}
    channel_of: dict[int, Channel] = {}
    with open(p, "rb") as f:
        stream = StreamReader(f).records  # records over 4 GiB are damage: the placeholder length of a killed chunk
        while True:
            try:
                r = next(stream)
            except StopIteration:
                break
            except (McapError, EOFError, ValueError, OverflowError) as e:  # cut short: a killed writer's last chunk
                error = e
                break
            if isinstance(r, Schema):
                schema_of[r.id] = r
                schemas.setdefault(r.name, r.data)
            elif isinstance(r, Channel):
                channel_of[r.id] = r
            elif isinstance(r, Metadata):
                metadata[r.name] = dict(r.metadata)
            elif isinstance(r, McapMessage):
                ch = channel_of[r.channel_id]
                name = schema_of[ch.schema_id].name if ch.schema_id in schema_of else ""
                cls = MESSAGES.get(name)
                decoded = cls.from_dict(json.loads(r.data), validate) if cls is not None else None
                records.append(Record(ch.topic, name, r.log_time, r.publish_time, r.data, decoded))
    return Recording(p, records, metadata, schemas, error)
