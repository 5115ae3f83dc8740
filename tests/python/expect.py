"""What the Python tests expect, independently of the `sphflume` package they test: where the binary and the
scenes are, the unit of each probe kind, and the probes a scene file names. (The package itself is installed with
`pip install ./python`, as scripts/test.sh does; nothing here is a copy of it.)"""

import math
import os
import pathlib
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SPHFLUME_BIN", str(ROOT / "target" / "debug" / "sphflume"))
SCENE = ROOT / "examples" / "scenes" / "cosim_flume.toml"
# A dam break onto a beach with run-up, a gauge, the surge front, the column height and back-wall loads.
BEACH = ROOT / "tests" / "scenes" / "beach_probes.toml"
SCHEMAS = ROOT / "schemas"
TIMEOUT = 20.0

# The unit of each probe kind's value, as every probe on the wire states it.
UNITS = {
    "surface_elevation": "m",
    "runup": "m",
    "surge_front": "m",
    "column_height": "m",
    "pressure": "Pa",
    "wall_force": "N/m",
    "paddle_force": "N/m",
}


def scene_probes(path):
    """The probes a scene file names: name -> kind, in scene order."""
    return {p["name"]: p["kind"] for p in tomllib.loads(pathlib.Path(path).read_text())["probes"]}


def every_probe(gauges, loads, probes):
    """Check that one time's `gauges` and `wall/loads` messages (sphflume.Gauges, sphflume.WallLoads) carry every
    probe of `probes` (scene_probes) once, with its kind, unit and a finite value, each in scene order; return
    name -> value."""
    assert gauges.t_s == loads.t_s and gauges.step == loads.step
    got = gauges.gauges + loads.loads
    names = list(probes)
    assert sorted(p.name for p in got) == sorted(names), got
    for part in (gauges.gauges, loads.loads):
        assert [p.name for p in part] == [n for n in names if n in {p.name for p in part}]
    for p in got:
        assert p.kind == probes[p.name] and p.unit == UNITS[p.kind], p
        assert math.isfinite(p.value), p
    return {p.name: p.value for p in got}
