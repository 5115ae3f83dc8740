"""The FMUs (target/fmu/sphflume.fmu, FMI 2.0; sphflume-fmi3.fmu, FMI 3.0) driven by the real fmpy.

scripts/test.sh packages them first (`cargo run -p sphflume-fmu --bin package-fmu`) and sets SPHFLUME_FMU_DIR and
SPHFLUME_BIN. The solitary-wave comparison runs the same scene (examples/scenes/fmu_flume.toml) twice: through
the FMU with the Goring paddle stroke as input (tests/fmu/sphflume_in.csv, the core's Goring drive sampled every
0.01 s; a Rust test checks it), and through `sphflume run` with the prescribed Goring paddle.
"""
import datetime
import math
import os
import pathlib
import re
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

import fmpy
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = pathlib.Path(os.environ.get("SPHFLUME_FMU_DIR", ROOT / "target" / "fmu"))
BIN = os.environ.get("SPHFLUME_BIN", str(ROOT / "target" / "debug" / "sphflume"))
SCENE = ROOT / "examples" / "scenes" / "fmu_flume.toml"
INPUT = ROOT / "tests" / "fmu" / "sphflume_in.csv"
REF = ROOT / "tests" / "fmu" / "sphflume_ref.csv"
FMUS = {"fmi2": FMU_DIR / "sphflume.fmu", "fmi3": FMU_DIR / "sphflume-fmi3.fmu"}
GORING = 'paddle.motion={method="solitary_goring1978",wave_height_m=0.03}'
GAUGES = ["eta_1m", "eta_1_5m"]
STEP = 0.01
STOP = 2.2

# Status codes (FMI 2 and 3 alike).
OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3


@pytest.fixture(scope="module", params=["fmi2", "fmi3"])
def version(request):
    return request.param


def fmu_path(version):
    p = FMUS[version]
    assert p.exists(), f"{p} missing: run `cargo run -p sphflume-fmu --bin package-fmu` (scripts/test.sh does)"
    return str(p)


def test_validate_fmu_reports_no_problem(version):
    assert validate_fmu(fmu_path(version)) == []


def unit_of(v):
    """A variable's unit: FMI 2 writes it on the variable, FMI 3 through its declared type."""
    return v.declaredType.unit if v.declaredType is not None else v.unit


def test_model_description_names_version_author_license_tool_and_date(version):
    md = read_model_description(fmu_path(version))
    cargo = (ROOT / "fmu" / "Cargo.toml").read_text()
    crate_version = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    assert md.version == crate_version
    assert md.author == "The sphflume developers"
    assert md.license == re.search(r'^license = "([^"]+)"', cargo, re.M).group(1) == "MIT OR Apache-2.0"
    assert md.generationTool == f"sphflume package-fmu {crate_version}"
    when = datetime.datetime.strptime(md.generationDateAndTime, "%Y-%m-%dT%H:%M:%SZ")
    assert datetime.datetime(2026, 1, 1) <= when <= datetime.datetime.utcnow() + datetime.timedelta(minutes=5)


def test_model_description_declares_the_interface(version):
    md = read_model_description(fmu_path(version))
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    if version == "fmi2":
        assert cs.canInterpolateInputs
    else:
        assert cs.mightReturnEarlyFromDoStep
    v = {x.name: x for x in md.modelVariables}
    assert v["paddle_position"].causality == "input" and unit_of(v["paddle_position"]) == "m"
    assert v["paddle_velocity"].causality == "input" and unit_of(v["paddle_velocity"]) == "m/s"
    if version == "fmi3":
        # Units through TypeDefinitions and declaredType only, the form every FMI 3 importer reads.
        assert all(x.unit is None for x in md.modelVariables)
        assert {t.name: t.unit for t in md.typeDefinitions}["Length"] == "m"
    # The packaged scene's external-paddle limits (examples/scenes/fmu_flume.toml: 0.15 m, 0.6 m/s).
    assert (float(v["paddle_position"].min), float(v["paddle_position"].max)) == (-0.15, 0.15)
    assert (float(v["paddle_velocity"].min), float(v["paddle_velocity"].max)) == (-0.6, 0.6)
    for name in ["scene", "scene_overrides", "dx_m", "output_interval_s", "threads"]:
        assert v[name].causality == "parameter"
    assert v["threads"].type in ("Integer", "Int32") and int(v["threads"].start) == 0
    units = {u.name for u in md.unitDefinitions}
    expected = {"eta_1m": "m", "eta_1_5m": "m", "p_bed_1m": "Pa", "force_right_wall": "N/m",
                "runup_right_wall": "m", "force_paddle": "N/m"}
    for name, unit in expected.items():
        assert v[name].causality == "output" and unit_of(v[name]) == unit, name
        assert unit in units
    assert v["status"].causality == "output" and v["status"].type in ("Integer", "Int32")
    if version == "fmi3":
        assert [d.start for d in v["gauges"].dimensions] == ["2"] or [d.start for d in v["gauges"].dimensions] == [2]
    else:
        assert "gauges" not in v


def test_thread_count_does_not_change_a_bit(version):
    """threads = 1 and threads = 2: each instance in its own pool, the same outputs to the last bit."""
    names = GAUGES + ["p_bed_1m", "force_right_wall", "force_paddle", "paddle_position_actual"]
    runs = [simulate_fmu(fmu_path(version), stop_time=0.4, output_interval=STEP, input=read_input(),
                         start_values={"threads": n}, output=names) for n in (1, 2)]
    for name in names:
        assert runs[0][name].tobytes() == runs[1][name].tobytes(), name
    # The wave has started: the comparison is over a moving flume, not a still one.
    assert np.abs(runs[0]["paddle_position_actual"]).max() > 1e-3


def read_input():
    return np.genfromtxt(INPUT, delimiter=",", names=True)


def arrival_and_height(t, eta):
    """Crest height, and the arrival time: the first up-crossing of half the crest height (interpolated)."""
    i_max = int(np.argmax(eta))
    height = float(eta[i_max])
    half = 0.5 * height
    i = int(np.argmax(eta[: i_max + 1] >= half))
    t0, t1, e0, e1 = t[i - 1], t[i], eta[i - 1], eta[i]
    return float(t0 + (half - e0) / (e1 - e0) * (t1 - t0)), height


@pytest.fixture(scope="module")
def cli_run():
    out = tempfile.mkdtemp(prefix="sphflume-fmu-cli-")
    try:
        subprocess.run([BIN, "run", str(SCENE), "--out", out, "--quiet", "--set", GORING],
                       check=True, capture_output=True, text=True, timeout=600)
        return np.genfromtxt(pathlib.Path(out) / "series.csv", delimiter=",", names=True)
    finally:
        shutil.rmtree(out, ignore_errors=True)


_runs = {}


def fmu_run(version):
    if version not in _runs:
        _runs[version] = simulate_fmu(fmu_path(version), stop_time=STOP, output_interval=STEP, input=read_input(),
                                      output=GAUGES + ["paddle_position_actual", "status", "rejected_commands"])
    return _runs[version]


def test_solitary_wave_through_the_fmu_matches_sphflume_run(version, cli_run):
    r = fmu_run(version)
    assert r["rejected_commands"][-1] == 0 and (r["status"] == 0).all()
    # The paddle follows the input one communication step late (the input sampled at t is the target at t + H).
    inp = read_input()
    lag = np.interp(r["time"] - STEP, inp["time"], inp["paddle_position"])
    assert np.abs(r["paddle_position_actual"] - lag).max() < 1e-9
    for g in GAUGES:
        t_cli, h_cli = arrival_and_height(cli_run["t"], cli_run[g])
        t_fmu, h_fmu = arrival_and_height(r["time"], r[g])
        print(f"{version} {g}: arrival {t_fmu:.4f} s vs sphflume run {t_cli:.4f} s "
              f"({100 * (t_fmu - t_cli) / t_cli:+.2f} %), height {h_fmu:.5f} m vs {h_cli:.5f} m "
              f"({100 * (h_fmu - h_cli) / h_cli:+.2f} %)")
        # A real solitary wave arrived: H = 0.03 m made, at most 20 % lost at this coarse resolution.
        assert 0.024 < h_cli < 0.033
        assert abs(t_fmu - t_cli) <= 0.05 * t_cli
        assert abs(h_fmu - h_cli) <= 0.05 * h_cli


def test_fmu_reproduces_the_reference_results(version):
    """tests/fmu/sphflume_ref.csv: the FMI 2 FMU's gauges for sphflume_in.csv (SPHFLUME_WRITE_FMU_REF=1 rewrites).
    Both versions must reproduce it to 1 mm (a different CPU's vector path may round differently)."""
    r = fmu_run(version)
    if os.environ.get("SPHFLUME_WRITE_FMU_REF") and version == "fmi2":
        header = ",".join(f'"{n}"' for n in ["time"] + GAUGES)
        np.savetxt(REF, np.column_stack([r["time"]] + [r[g] for g in GAUGES]), delimiter=",", header=header,
                   comments="", fmt="%.9g")
    ref = np.genfromtxt(REF, delimiter=",", names=True)
    assert len(ref) == len(r)
    np.testing.assert_allclose(ref["time"], r["time"], atol=1e-9)
    for g in GAUGES:
        assert np.abs(ref[g] - r[g]).max() < 1e-3, g


RUST_FMI = os.environ.get("SPHFLUME_RUST_FMI", str(ROOT / "target" / "debug" / "rust-fmi-drive"))
RUST_OUTPUTS = GAUGES + ["paddle_position_actual", "status", "rejected_commands"]


@pytest.fixture(scope="module")
def rust_runs():
    """The same input through the second importer: the `fmi` crate (tests/fmu/rust_fmi, built by
    scripts/test.sh), which reads the archive and modelDescription.xml and loads the library with its own code."""
    assert pathlib.Path(RUST_FMI).exists(), f"{RUST_FMI} missing: scripts/test.sh builds tests/fmu/rust_fmi"
    runs = {}
    for v in FMUS:
        r = subprocess.run([RUST_FMI, fmu_path(v), str(INPUT), str(STEP), str(STOP), ",".join(RUST_OUTPUTS)],
                           capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, r.stderr
        runs[v] = np.genfromtxt(r.stdout.splitlines(), delimiter=",", names=True)
    return runs


def test_second_importer_loads_both_fmus_and_matches_fmpy_to_the_bit(version, rust_runs):
    """Two importers, one FMU: the same inputs at the same points give the same outputs, bit for bit (the
    FMU is deterministic, so any difference is in how an importer reads the description or calls the FMU)."""
    r, f = rust_runs[version], fmu_run(version)
    assert r["time"].tobytes() == f["time"].tobytes()
    for name in RUST_OUTPUTS:
        assert r[name].tobytes() == f[name].astype(np.float64).tobytes(), name


def test_second_importer_matches_sphflume_run(version, rust_runs, cli_run):
    """The second importer's solitary wave against `sphflume run` on the same scene (the same bounds as
    fmpy's run above), and its paddle one communication step behind the input."""
    r = rust_runs[version]
    assert (r["status"] == 0).all() and r["rejected_commands"][-1] == 0
    inp = read_input()
    assert np.abs(r["paddle_position_actual"] - np.interp(r["time"] - STEP, inp["time"],
                                                          inp["paddle_position"])).max() < 1e-9
    for g in GAUGES:
        t_cli, h_cli = arrival_and_height(cli_run["t"], cli_run[g])
        t_rs, h_rs = arrival_and_height(r["time"], r[g])
        print(f"rust-fmi {version} {g}: arrival {t_rs:.4f} s vs {t_cli:.4f} s, height {h_rs:.5f} vs {h_cli:.5f} m")
        assert abs(t_rs - t_cli) <= 0.05 * t_cli
        assert abs(h_rs - h_cli) <= 0.05 * h_cli


def open_fmu(version, tmp, instance="i"):
    """Extract once and instantiate (CS) with the low-level API."""
    path = fmu_path(version)
    md = read_model_description(path)
    unzip = fmpy.extract(path, unzipdir=str(tmp))
    cls = FMU2Slave if version == "fmi2" else FMU3Slave
    token = md.guid if version == "fmi2" else md.instantiationToken
    fmu = cls(guid=token, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName=instance)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vrs


def init(fmu, version):
    fmu.instantiate()
    if version == "fmi2":
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()


def set_reals(fmu, version, vrs, values):
    (fmu.setReal if version == "fmi2" else fmu.setFloat64)(vrs, values)


def get_reals(fmu, version, vrs):
    return list((fmu.getReal if version == "fmi2" else fmu.getFloat64)(vrs))


def steps(fmu, version, vrs, k0, k1, inp):
    out_vrs = [vrs[n] for n in GAUGES + ["p_bed_1m", "force_right_wall", "runup_right_wall", "force_paddle",
                                         "paddle_position_actual"]]
    rows = []
    for k in range(k0, k1):
        set_reals(fmu, version, [vrs["paddle_position"], vrs["paddle_velocity"]],
                  [inp["paddle_position"][k], inp["paddle_velocity"][k]])
        fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        rows.append(get_reals(fmu, version, out_vrs))
    return np.array(rows)


def test_state_save_and_restore_through_fmpy_is_bit_exact(version, tmp_path):
    inp = read_input()
    fmu, vrs = open_fmu(version, tmp_path / "a")
    init(fmu, version)
    steps(fmu, version, vrs, 0, 40, inp)
    get_state = fmu.getFMUstate if version == "fmi2" else fmu.getFMUState
    set_state = fmu.setFMUstate if version == "fmi2" else fmu.setFMUState
    state = get_state()
    blob = (fmu.serializeFMUstate if version == "fmi2" else fmu.serializeFMUState)(state)
    uninterrupted = steps(fmu, version, vrs, 40, 70, inp)
    # Back to the saved state in the same instance.
    set_state(state)
    again = steps(fmu, version, vrs, 40, 70, inp)
    (fmu.freeFMUstate if version == "fmi2" else fmu.freeFMUState)(state)
    fmu.terminate()
    fmu.freeInstance()
    # A fresh instance restored from the serialised bytes.
    other, vrs2 = open_fmu(version, tmp_path / "b", instance="restored")
    init(other, version)
    restored_state = (other.deSerializeFMUstate if version == "fmi2" else other.deserializeFMUState)(blob)
    (other.setFMUstate if version == "fmi2" else other.setFMUState)(restored_state)
    restored = steps(other, version, vrs2, 40, 70, inp)
    other.terminate()
    other.freeInstance()
    # The window is mid-stroke: the paddle moves several centimetres in it.
    assert np.isfinite(uninterrupted).all() and np.ptp(uninterrupted[:, -1]) > 0.02
    assert uninterrupted.tobytes() == again.tobytes()
    assert uninterrupted.tobytes() == restored.tobytes()


def expect_status(status, fn, *args, **kwargs):
    with pytest.raises(fmpy.fmi1.FMICallException) as e:
        fn(*args, **kwargs)
    assert e.value.status == status, e.value


def test_illegal_call_sequences_return_error_statuses(version, tmp_path, capsys):
    fmu, vrs = open_fmu(version, tmp_path)
    fmu.instantiate()
    # doStep before initialisation.
    if version == "fmi2":
        expect_status(ERROR, fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=STEP)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        expect_status(ERROR, fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=STEP)
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    # NaN input: refused, not applied, the instance goes on.
    expect_status(ERROR, set_reals, fmu, version, [vrs["paddle_position"]], [math.nan])
    assert get_reals(fmu, version, [vrs["paddle_position"]]) == [0.0]
    # Unknown value references, both ways.
    expect_status(ERROR, get_reals, fmu, version, [9999])
    expect_status(ERROR, set_reals, fmu, version, [9999], [1.0])
    # Setting an output or a fixed parameter after initialisation.
    expect_status(ERROR, set_reals, fmu, version, [vrs["eta_1m"]], [1.0])
    expect_status(ERROR, set_reals, fmu, version, [vrs["dx_m"]], [0.02])
    # Still usable after all that.
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    # A wrong communication point.
    expect_status(ERROR, fmu.doStep, currentCommunicationPoint=0.5, communicationStepSize=STEP)
    # A step of zero or a NaN step.
    expect_status(ERROR, fmu.doStep, currentCommunicationPoint=STEP, communicationStepSize=0.0)
    expect_status(ERROR, fmu.doStep, currentCommunicationPoint=STEP, communicationStepSize=math.nan)
    # Refused calls change nothing: the right point still steps.
    fmu.doStep(currentCommunicationPoint=STEP, communicationStepSize=STEP)
    fmu.terminate()
    # doStep after terminate.
    expect_status(ERROR, fmu.doStep, currentCommunicationPoint=2 * STEP, communicationStepSize=STEP)
    fmu.freeInstance()
    log = capsys.readouterr().out
    for reason in ["not allowed in phase Instantiated", "not a finite number", "unknown value reference 9999",
                   "cannot be set", "fixed parameter", "but the FMU is at 0.01 s"]:
        assert reason in log, (reason, log)


def test_bad_instantiation_returns_null_and_never_crashes(version, tmp_path, capsys):
    path = fmu_path(version)
    md = read_model_description(path)
    unzip = fmpy.extract(path, unzipdir=str(tmp_path))
    cls = FMU2Slave if version == "fmi2" else FMU3Slave
    fmu = cls(guid="{not-the-token}", unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="bad")
    with pytest.raises(Exception, match="[Ff]ailed to instantiate"):
        fmu.instantiate()
    assert "does not match" in capsys.readouterr().out
    fmu.freeLibrary()
    if version == "fmi2":
        # Model Exchange is refused: this is a Co-Simulation FMU.
        from fmpy.fmi2 import FMU2Model
        me = FMU2Model(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                       instanceName="me")
        with pytest.raises(Exception, match="[Ff]ailed to instantiate"):
            me.instantiate()
        assert "Co-Simulation only" in capsys.readouterr().out
        me.freeLibrary()


def test_the_controller_example_runs(tmp_path):
    """examples/fmu_wave_control.py, short: it couples the FMU with a Python controller between steps."""
    r = subprocess.run([str(pathlib.Path(os.sys.executable)), str(ROOT / "examples" / "fmu_wave_control.py"),
                        "--fmu", fmu_path("fmi2"), "--duration", "3", "--period", "0.7", "--csv", str(tmp_path / "control.csv")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    data = np.genfromtxt(tmp_path / "control.csv", delimiter=",", names=True)
    assert data["time"][-1] == pytest.approx(3.0)
    # The wave reached the gauge, and the controller changed the amplitude from its first guess.
    assert np.abs(data["eta_1m"]).max() > 1e-3
    assert data["amplitude"][-1] != data["amplitude"][0]


def test_fmi3_gauges_array_matches_the_scalar_gauges(tmp_path):
    fmu, vrs = open_fmu("fmi3", tmp_path)
    init(fmu, "fmi3")
    steps(fmu, "fmi3", vrs, 0, 20, read_input())
    array = list(fmu.getFloat64([vrs["gauges"]], nValues=2))
    assert array == list(fmu.getFloat64([vrs["eta_1m"], vrs["eta_1_5m"]]))
    fmu.terminate()
    fmu.freeInstance()


UNSTABLE = 'sph.time_step={method="fixed",dt_s=0.004}'  # 20× the stable step: the flume blows up


def test_fmi2_blow_up_is_a_discard_and_fmpy_stops_at_the_last_successful_time(capsys):
    r = simulate_fmu(fmu_path("fmi2"), stop_time=2.0, output_interval=0.05,
                     start_values={"scene_overrides": UNSTABLE, "output_interval_s": 0.01},
                     output=["eta_1m", "status"])
    t_end = r["time"][-1]
    assert 0.0 < t_end < 2.0, t_end
    assert abs(t_end / 0.01 - round(t_end / 0.01)) < 1e-6, "lastSuccessfulTime is on the output grid"
    assert r["status"][-1] == 2 and np.isfinite(r["eta_1m"]).all()
    assert "blew up" in capsys.readouterr().out


def test_fmi3_blow_up_returns_early_with_the_last_successful_time(tmp_path):
    from ctypes import byref
    from fmpy.fmi3 import fmi3Boolean, fmi3Float64
    fmu, vrs = open_fmu("fmi3", tmp_path)
    fmu.instantiate(earlyReturnAllowed=True)
    fmu.setString([vrs["scene_overrides"]], [UNSTABLE])
    fmu.setFloat64([vrs["output_interval_s"]], [0.01])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    event, terminate, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
    t, h, status = 0.0, 0.05, None
    while t < 2.0:
        try:
            fmu.fmi3DoStep(fmu.component, t, h, fmi3Boolean(True), byref(event), byref(terminate), byref(early),
                           byref(last))
        except fmpy.fmi1.FMICallException as e:
            status = e.status
            break
        t += h
    assert status == DISCARD, "the flume blew up and doStep said so"
    assert terminate.value and early.value
    assert t <= last.value < t + h and abs(last.value / 0.01 - round(last.value / 0.01)) < 1e-6
    assert fmu.getInt32([vrs["status"]]) == [2]
    assert np.isfinite(fmu.getFloat64([vrs["eta_1m"], vrs["force_paddle"]])).all()
    expect_status(ERROR, fmu.doStep, currentCommunicationPoint=t, communicationStepSize=h)
    fmu.terminate()
    fmu.freeInstance()


def test_fmi2_input_derivatives_remove_the_one_step_lag(tmp_path):
    """With fmi2SetRealInputDerivatives (the slope of the input over the coming step), the target at the end of
    each step is x + ẋH: for the piecewise-linear input file that is the next sample itself, so the paddle meets
    the Goring stroke at every communication point instead of one step late."""
    inp = read_input()
    fmu, vrs = open_fmu("fmi2", tmp_path)
    init(fmu, "fmi2")
    pos, vel = vrs["paddle_position"], vrs["paddle_velocity"]
    worst = 0.0
    for k in range(80):
        fmu.setReal([pos, vel], [inp["paddle_position"][k], inp["paddle_velocity"][k]])
        slope = [(inp[n][k + 1] - inp[n][k]) / STEP for n in ("paddle_position", "paddle_velocity")]
        fmu.setRealInputDerivatives([pos, vel], [1, 1], slope)
        fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        x = fmu.getReal([vrs["paddle_position_actual"]])[0]
        worst = max(worst, abs(x - inp["paddle_position"][k + 1]))
    fmu.terminate()
    fmu.freeInstance()
    assert inp["paddle_position"][80] > 0.03, "the window covers the stroke"
    assert worst < 1e-12
