"""Blow-ups as data: every failure the core detects (src/sph/error.rs: non-finite value, a particle crossing a
wall or the bed, density out of bounds, time-step collapse, too much fluid splashed out) provoked by a scene
override through each interface:
- CLI: exit code 3, the typed error on stderr, failure.json of that kind, no finished series.csv/summary.json;
- node: `status` carries the failure, ctl/step answers ok = false with the reason, the node keeps answering
  ctl/state and ctl/reset;
- FMU (FMI 2 through fmpy): doStep answers Discard, `status` output 2, the last successful time on the grid.
No output anywhere holds a NaN or an infinity."""

import dataclasses
import json
import math
import os
import pathlib
import subprocess

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

import sphflume
from expect import BIN, ROOT, SCENE

FMU = pathlib.Path(os.environ.get("SPHFLUME_FMU_DIR", ROOT / "target" / "fmu")) / "sphflume.fmu"
COARSE = ["sph.dx_m=0.025", "paddle.motion.max_travel_m=0.04"]
# One override per failure kind, each a setting a user can write (not a state poked from inside).
# `non_finite` has no such setting: the one that reached it (an equation of state that overflows, e.g.
# c0 = 1e200 m/s, NaN pressures from t = 0) is refused by validation since (test below); the core's unit tests
# provoke it from inside (src/sph/flume.rs).
# Gravity upwards throws the water out through the open top: each particle is a splash (removed, counted) until
# more than sph.max_lost_fraction (1 %) is gone. A time step far beyond stability, with the density check widened,
# drives fluid through the bed: that is a blow-up.
KINDS = {
    "left_domain": ['sph.time_step={method="fixed",dt_s=0.01}', "sph.density_bounds=[0.01, 100.0]"],
    "fluid_lost": ["sph.gravity_m_s2=[0.0, 400.0]"],
    "density_out_of_bounds": ["sph.density_bounds=[0.999, 1.001]"],
    "time_step_collapse": ["sph.dt_min_s=1.0"],
}


def finite(x):
    if dataclasses.is_dataclass(x):
        return finite(dataclasses.asdict(x))
    if isinstance(x, dict):
        return all(finite(v) for v in x.values())
    if isinstance(x, list):
        return all(finite(v) for v in x)
    return not isinstance(x, float) or math.isfinite(x)


def sets(kind):
    return [a for o in [*COARSE, *KINDS[kind]] for a in ("--set", o)]


@pytest.mark.parametrize("kind", KINDS)
def test_cli_blow_up_is_exit_3_with_failure_json(kind, tmp_path):
    out = tmp_path / "o"
    r = subprocess.run([BIN, "run", str(SCENE), "--out", str(out), "--quiet", *sets(kind)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 3, (r.returncode, r.stderr)
    assert "simulation failed at t =" in r.stderr, r.stderr
    f = json.loads((out / "failure.json").read_text())
    assert f["failure"]["kind"] == kind, f
    assert not (out / "series.csv").exists() and not (out / "summary.json").exists()
    rows = (out / "series.csv.partial").read_text().splitlines()[1:]
    assert all(math.isfinite(float(v)) for row in rows for v in row.split(",")), "a NaN reached series.csv"


@pytest.mark.parametrize("kind", KINDS)
def test_node_blow_up_is_reported_and_the_node_keeps_serving(kind):
    with sphflume.Node(SCENE, *sets(kind), binary=BIN) as node, node.client() as ctl:
        published = ctl.collect()
        replies = []
        with pytest.raises(sphflume.ControlError) as failed:
            for _ in range(200):
                replies.append(ctl.step(0.01))
        reply = failed.value.reply
        assert not reply.ok and "simulation failed" in reply.error, reply
        assert finite(reply) and finite(replies), reply
        with pytest.raises(sphflume.ControlError, match="has failed"):
            ctl.step(0.01)
        st = ctl.wait_status(lambda s: s.failure is not None)
        assert st.failure.failure["kind"] == kind, st
        assert ctl.state().ok, "the node answers after the blow-up"
        ctl.reset()
        assert ctl.wait_status(lambda s: s.failure is None and s.t_s == 0.0)
        assert finite(ctl.statuses) and finite(published.gauges) and finite(published.loads), "a NaN reached the bus"
        assert not ctl.invalid and not published.invalid
        assert node.proc.poll() is None
    assert node.proc.returncode == 0


@pytest.mark.parametrize("kind", KINDS)
def test_fmu_blow_up_is_a_discard_with_finite_outputs(kind, tmp_path):
    md = read_model_description(str(FMU))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    d = extract(str(FMU), str(tmp_path / "fmu"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="blowup")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setString([vrs["scene_overrides"]], [";".join([*COARSE, *KINDS[kind]])])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t, h, status = 0.0, 0.02, None
    while t < 2.0:
        try:
            status = fmu.fmi2DoStep(fmu.component, t, h, 1)
        except FMICallException as e:
            status = e.status
        if status != 0:
            break
        assert all(math.isfinite(v) for v in fmu.getReal(outs))
        t += h
    assert status == 2, f"doStep answered {status}, not fmi2Discard"
    assert fmu.getInteger([vrs["status"]]) == [2]
    assert all(math.isfinite(v) for v in fmu.getReal(outs)), "a NaN reached an FMU output"
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("override", ["sph.c0_m_s=1e200", "sph.gamma=1e6"])
def test_an_equation_of_state_that_overflows_is_refused_before_anything_runs(override, tmp_path):
    r = subprocess.run([BIN, "run", str(SCENE), "--out", str(tmp_path / "o"), "--quiet",
                        *[a for o in [*COARSE, override] for a in ("--set", o)]],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "overflows" in r.stderr, r.stderr
    assert not (tmp_path / "o" / "series.csv.partial").exists()
