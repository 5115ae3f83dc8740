"""ParaView output (`run --snapshots S`, `serve --snapshots S`, the FMU's snapshots_dir / snapshots_interval_s)
read back with VTK's own XML reader (the `vtk` wheel; ParaView's pvd reader is not in it, so the pvd is parsed
with xml.etree and every file it names is read with vtkXMLUnstructuredGridReader)."""

import json
import os
import pathlib
import signal
import subprocess
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

import sphflume
from expect import BEACH, BIN, ROOT, SCENE, TIMEOUT

FMU_SCENE = ROOT / "examples" / "scenes" / "fmu_flume.toml"
GORING = 'paddle.motion={method="solitary_goring1978",wave_height_m=0.03}'
FIELDS = {"velocity", "pressure", "density", "id", "kind", "wall"}
FLUID, WALL, MIRROR, PADDLE = 0, 1, 2, 3
BEACH_WALL = 4


def read_vtu(path):
    """Points, point arrays and TimeValue of a .vtu, through VTK; any error VTK reports fails the test."""
    errors = []
    r = vtkXMLUnstructuredGridReader()
    r.AddObserver(vtkCommand.ErrorEvent, lambda obj, ev: errors.append(ev))
    r.SetFileName(str(path))
    r.Update()
    g = r.GetOutput()
    assert not errors and g.GetNumberOfPoints() > 0, (path, errors)
    pd = g.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    tv = g.GetFieldData().GetArray("TimeValue")
    assert g.GetNumberOfCells() == g.GetNumberOfPoints()
    return vtk_to_numpy(g.GetPoints().GetData()), arrays, tv.GetValue(0)


def read_series(out):
    """The pvd's datasets: [(timestep, part, file path)] in file order."""
    root = ET.parse(out / "particles.pvd").getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("part"), out / d.get("file")) for d in root.find("Collection")]


def snapshots(out):
    """Each timestep's snapshot (part 0) read, after checking that part 1 is the boundary at the same time."""
    sets = read_series(out)
    assert len(sets) % 2 == 0 and sets
    got = []
    for (t, part, f), (t1, part1, f1) in zip(sets[::2], sets[1::2]):
        assert (part, part1, t1, f1.name) == ("0", "1", t, "boundary.vtu")
        points, arrays, tv = read_vtu(f)
        assert tv == t
        got.append((t, points, arrays))
    return got


def run(scene, out, *args, timeout=300):
    return subprocess.run([BIN, "run", str(scene), "--out", str(out), "--quiet", *args],
                          capture_output=True, text=True, timeout=timeout)


def check_particles(series, boundary, n_particles):
    """What every snapshot must hold, whatever the scene."""
    ids0 = None
    for t, points, a in series:
        assert FIELDS <= set(a), set(a)
        n = len(points)
        assert all(len(v) == n for v in a.values())
        assert a["velocity"].shape == (n, 3) and np.all(a["velocity"][:, 1] == 0)
        # The flume's plane is x–z: y is 0, the vertical is z (inside the tank, above the bed's particles).
        assert np.all(points[:, 1] == 0) and points[:, 2].min() > -0.1
        assert np.all(np.isfinite(a["pressure"])) and np.all(np.isfinite(a["density"]))
        assert 900 < a["density"].min() and a["density"].max() < 1100, (a["density"].min(), a["density"].max())
        assert np.abs(a["pressure"]).max() < 1e5
        assert set(np.unique(a["kind"])) <= {FLUID, PADDLE}
        assert np.all(a["wall"][a["kind"] == FLUID] == -1)
        ids = set(a["id"].tolist())
        assert len(ids) == n
        ids0 = ids0 or ids
        assert ids == ids0, f"t = {t}: the particle ids changed"
    bpoints, b, _ = read_vtu(boundary)
    assert {"id", "kind", "wall"} <= set(b) and "pressure" not in b
    assert set(np.unique(b["kind"])) <= {WALL, MIRROR}
    assert np.all(bpoints[:, 1] == 0)
    # Each particle is in the snapshots or the boundary, once.
    assert ids0.isdisjoint(b["id"].tolist()) and len(ids0) + len(b["id"]) == n_particles
    return b


def test_run_snapshots_open_in_vtk_with_every_field_at_every_interval(tmp_path):
    out = tmp_path / "out"
    r = run(BEACH, out, "--snapshots", "0.04")
    assert r.returncode == 0, r.stderr
    assert "particles.pvd" in r.stdout
    series = snapshots(out)
    # end 0.16 s, rows every 0.02 s, a snapshot every 0.04 s: 0, 0.04, ..., 0.16.
    assert [t for t, _, _ in series] == pytest.approx([0.0, 0.04, 0.08, 0.12, 0.16], abs=1e-12)
    assert sorted(p.name for p in (out / "particles").iterdir()) == [
        "000000.vtu", "000001.vtu", "000002.vtu", "000003.vtu", "000004.vtu", "boundary.vtu"]
    summary = json.loads((out / "summary.json").read_text())
    b = check_particles(series, out / "particles" / "boundary.vtu", summary["particles"])
    assert BEACH_WALL in set(b["wall"].tolist()), "the beach's particles are in the boundary"
    # The column collapses: fluid moves and the water pressure is hydrostatic-like at the start.
    (_, p0, a0), (_, p4, a4) = series[0], series[-1]
    assert len(p0) == summary["fluid_particles"]
    assert a0["pressure"].max() > 0.5 * 1000 * 9.81 * 0.2 and np.abs(a4["velocity"]).max() > 0.1
    # The snapshots do not change the run: series.csv is identical to one without them.
    plain = tmp_path / "plain"
    assert run(BEACH, plain).returncode == 0
    assert (plain / "series.csv").read_bytes() == (out / "series.csv").read_bytes()



def test_a_resumed_run_continues_the_series_byte_for_byte(tmp_path):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert run(BEACH, whole, "--snapshots", "0.04").returncode == 0
    ck = tmp_path / "run.ck"
    r = run(BEACH, parts, "--snapshots", "0.04", "--checkpoint", str(ck), "--stop-at", "0.09")
    assert r.returncode == 0, r.stderr
    assert [t for t, _, _ in snapshots(parts)] == pytest.approx([0.0, 0.04, 0.08], abs=1e-12)
    r = run(BEACH, parts, "--snapshots", "0.04", "--resume", str(ck))
    assert r.returncode == 0, r.stderr
    assert (parts / "particles.pvd").read_bytes() == (whole / "particles.pvd").read_bytes()
    for f in (whole / "particles").iterdir():
        assert (parts / "particles" / f.name).read_bytes() == f.read_bytes(), f.name

def test_paddle_particles_move_in_the_snapshots(tmp_path):
    out = tmp_path / "out"
    r = run(FMU_SCENE, out, "--set", GORING, "--set", "sph.dx_m=0.02", "--set", "run.end_time_s=0.5",
            "--snapshots", "0.25")
    assert r.returncode == 0, r.stderr
    series = snapshots(out)
    assert [t for t, _, _ in series] == pytest.approx([0.0, 0.25, 0.5], abs=1e-12)
    check_particles(series, out / "particles" / "boundary.vtu",
                    json.loads((out / "summary.json").read_text())["particles"])
    x = [points[a["kind"] == PADDLE, 0].mean() for _, points, a in series]
    assert all(np.all(a["wall"][a["kind"] == PADDLE] == 3) for _, _, a in series)
    assert x[2] > x[0] + 0.005, f"the paddle moved into the flume: {x}"


@pytest.mark.parametrize("bad", ["0", "-0.1", "nan", "inf"])
def test_a_bad_snapshot_interval_is_refused_naming_the_option(tmp_path, bad):
    r = run(BEACH, tmp_path / "out", f"--snapshots={bad}")
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--snapshots" in r.stderr and "panicked" not in r.stderr
    assert not (tmp_path / "out" / "series.csv").exists()


def test_an_unwritable_snapshot_folder_is_refused_naming_the_option(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    r = run(BEACH, blocker / "out", "--snapshots", "0.04")
    assert r.returncode == 2 and "--out" in r.stderr and "panicked" not in r.stderr, r.stderr
    node = subprocess.run([BIN, "serve", str(BEACH), "--snapshots", "0.1", "--out", str(blocker / "out"),
                           "--listen", "tcp/127.0.0.1:0"], capture_output=True, text=True, timeout=TIMEOUT)
    assert node.returncode == 2 and "--out" in node.stderr and "panicked" not in node.stderr, node.stderr


def test_a_killed_run_leaves_a_valid_series(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen([BIN, "run", str(FMU_SCENE), "--set", GORING, "--out", str(out), "--quiet",
                             "--snapshots", "0.01"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            pvd = out / "particles.pvd"
            if pvd.exists() and pvd.read_text().count('part="0"') >= 4:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait(TIMEOUT)
    series = snapshots(out)
    assert len(series) >= 4
    assert [t for t, _, _ in series] == pytest.approx([0.01 * k for k in range(len(series))], abs=1e-12)


def test_serve_writes_snapshots_and_a_reset_continues_the_series(tmp_path):
    out = tmp_path / "out"
    node = sphflume.Node(SCENE, "--snapshots", "0.04", "--out", str(out), binary=BIN)
    try:
        # A refused step or reset raises sphflume.ControlError with the node's reason.
        with node.client() as ctl:
            for _ in range(4):
                ctl.step(0.02)
            ctl.reset()
            ctl.step(0.02)
    finally:
        assert node.stop() == 0
    times = [t for t, _, _ in snapshots(out)]
    # 0, 0.04, 0.08 in the first episode; after the reset its t = 0 takes the next time due, 0.12.
    assert times == pytest.approx([0.0, 0.04, 0.08, 0.12], abs=1e-12)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_the_fmu_writes_snapshots_when_a_folder_is_named(version, tmp_path):
    from fmpy import simulate_fmu
    from test_fmu import fmu_path
    out = tmp_path / "fmu-out"
    r = simulate_fmu(fmu_path(version), stop_time=0.2, output_interval=0.02, output=["status"],
                     start_values={"snapshots_dir": str(out), "snapshots_interval_s": 0.05,
                                   "scene_overrides": GORING, "dx_m": 0.02})
    assert (r["status"] == 0).all()
    series = snapshots(out)
    # Taken on the scene's 0.01 s output grid inside the 0.02 s communication steps.
    assert [t for t, _, _ in series] == pytest.approx([0.0, 0.05, 0.1, 0.15, 0.2], abs=1e-9)
    n = len(series[0][1]) + len(read_vtu(out / "particles" / "boundary.vtu")[1]["id"])
    check_particles(series, out / "particles" / "boundary.vtu", n)
    # Off by default: no folder named, nothing written.
    before = set(tmp_path.iterdir())
    simulate_fmu(fmu_path(version), stop_time=0.02, output_interval=0.02, output=["status"],
                 start_values={"scene_overrides": GORING, "dx_m": 0.02})
    assert set(tmp_path.iterdir()) == before


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_the_fmu_refuses_bad_snapshot_parameters_naming_them(version, tmp_path, capfd):
    import fmpy
    from fmpy import simulate_fmu
    from test_fmu import fmu_path
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    for values, name in [({"snapshots_interval_s": -0.1}, "snapshots_interval_s"),
                         ({"snapshots_dir": str(blocker / "out")}, "snapshots_dir")]:
        with pytest.raises(fmpy.fmi1.FMICallException):
            simulate_fmu(fmu_path(version), stop_time=0.02, output_interval=0.02, output=["status"],
                         start_values={"scene_overrides": GORING, "dx_m": 0.02, **values})
        logged = capfd.readouterr().out
        assert name in logged and "panicked" not in logged, logged
