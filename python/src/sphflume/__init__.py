"""sphflume from Python: the wire messages as dataclasses validated against the shipped JSON Schemas, a lockstep
client of `sphflume serve` over zenoh, and readers of run directories and MCAP recordings into numpy arrays.

    import sphflume
    with sphflume.Node("examples/scenes/cosim_flume.toml") as node, node.client() as c:
        c.command(0.02, 0.001, 0.05)
        out = c.step()                      # every probe at t = 0.02 s
        print(out.values(), [p.unit for p in out.probes])

`Client`, `Collector` and `open_session` need the `bus` extra (eclipse-zenoh); `read_recording` the `mcap` extra;
both are imported when first used."""

from .messages import (
    MESSAGES,
    ControlEvent,
    ControlReply,
    Gauges,
    Message,
    Outputs,
    PaddleCmd,
    PointCloud,
    PointResult,
    PointSpec,
    ProbeValue,
    Rejected,
    SceneInfo,
    SimError,
    Status,
    StepRequest,
    WallLoads,
    WorkReply,
    WorkRequest,
    decode,
)
from .node import Node, find_binary, free_port
from .rundir import Run, read_run
from .schema import schema, schema_names, schema_text, validate
from .series import Probe, Series

__version__ = "0.1.0"

_LAZY = {
    "Client": "client", "Collector": "client", "CommandResult": "client", "ControlError": "client",
    "BusError": "client", "open_session": "client", "node_key": "client",
    "Recording": "recording", "Record": "recording", "read_recording": "recording", "points": "recording",
}


def __getattr__(name: str):
    """The zenoh client and the MCAP reader, imported on first use (each needs its extra)."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'sphflume' has no attribute {name!r}")


__all__ = [
    "MESSAGES", "ControlEvent", "ControlReply", "Gauges", "Message", "Outputs", "PaddleCmd", "PointCloud",
    "PointResult", "PointSpec", "ProbeValue", "Rejected", "SceneInfo", "SimError", "Status", "StepRequest",
    "WallLoads", "WorkReply", "WorkRequest", "decode", "Node", "find_binary", "free_port", "Run", "read_run",
    "schema", "schema_names", "schema_text", "validate", "Probe", "Series", *_LAZY,
]
