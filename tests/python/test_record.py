"""MCAP recordings read with the `sphflume` package's reader (over the real mcap reader): `run --record`,
`serve --record` killed with SIGKILL, `replay --drive` (bit-identical, and able to see a difference), and `replay`
republishing onto zenoh."""

import base64
import json
import math
import os
import signal
import subprocess
import time
import tomllib

import numpy as np
from mcap.reader import make_reader
from mcap.writer import Writer, CompressionType

import sphflume
from expect import BEACH, BIN, SCENE, SCHEMAS, TIMEOUT, UNITS, every_probe, scene_probes


def check_channels(rec):
    """Every channel's schema is the committed one; every message was valid against it (the reader validates)
    and encodes back to the bytes' JSON exactly."""
    assert rec.records
    for name, data in rec.schemas.items():
        assert data.decode() == (SCHEMAS / f"{name}.schema.json").read_text(), f"embedded schema {name} differs"
    for r in rec.records:
        assert r.message is not None, r.topic
        assert r.message.to_dict() == json.loads(r.data), r.topic


def drive(path):
    r = subprocess.run([BIN, "replay", str(path), "--drive"], capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 4), r.stderr
    return r.returncode, json.loads(r.stdout)


def run_recorded(tmp_path, end="0.3"):
    rec = tmp_path / "run.mcap"
    r = subprocess.run(
        [BIN, "run", str(SCENE), "--set", f"run.end_time_s={end}", "--out", str(tmp_path / "out"), "--record",
         str(rec), "--record-particles", "0.1", "--quiet"],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return rec


def test_run_record_is_a_valid_mcap_with_the_scene_and_replays_bit_identically(tmp_path):
    rec = run_recorded(tmp_path)
    with open(rec, "rb") as f:
        summary = make_reader(f).get_summary()
        assert summary is not None and len(summary.chunk_indexes) >= 1
        assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    recording = sphflume.read_recording(rec)
    scene = recording.scene
    assert scene["text"] == SCENE.read_text() and json.loads(scene["overrides"]) == ["run.end_time_s=0.3"]
    assert recording.error is None
    check_channels(recording)
    topics = [r.topic for r in recording.records]
    rows = len(open(tmp_path / "out" / "series.csv").read().splitlines()) - 1
    assert topics.count("/gauges") == rows == topics.count("/wall/loads") == topics.count("/status")
    # Log time is simulated time in ns.
    g = [(r.log_time_ns, r.message.t_s) for r in recording.records if r.topic == "/gauges"]
    assert all(lt == round(t * 1e9) for lt, t in g)
    clouds = recording.of(sphflume.PointCloud)
    assert len(clouds) == 4 and clouds[0].point_stride == 28
    # The particles as arrays: every particle of the run, each field where its offset says.
    run = json.loads((tmp_path / "out" / "summary.json").read_text())
    (t0, first), *_, (t_last, last) = recording.particles()
    assert (t0, t_last) == (0.0, 0.3) and len(first) == len(last) == run["particles"]
    # Foxglove's z-up view: the flume's (x, y) stands as (x, 0, y) in frame `flume`, coloured by `pressure`.
    assert first.dtype.names == ("x", "y", "z", "vx", "vz", "pressure", "fluid")
    assert {c.frame_id for c in clouds} == {"flume"} and all(f.type == 7 for f in clouds[0].fields)
    assert [f.offset for f in clouds[0].fields] == [0, 4, 8, 12, 16, 20, 24]
    assert int(first["fluid"].sum()) == run["fluid_particles"] and set(np.unique(first["fluid"])) == {0.0, 1.0}
    fluid = first[first["fluid"] == 1]
    length = tomllib.loads(SCENE.read_text())["tank"]["length_m"]
    height = tomllib.loads(SCENE.read_text())["tank"]["height_m"]
    assert np.all(first["y"] == 0) and 0 < fluid["x"].min() < fluid["x"].max() < length
    assert 0 < fluid["z"].min() < fluid["z"].max() < height and last[last["fluid"] == 1]["pressure"].max() > 0
    x = np.frombuffer(base64.b64decode(clouds[0].data), "<f4").reshape(-1, 7)
    assert np.array_equal(x[:, 5], first["pressure"]) and np.array_equal(x[:, 0], first["x"])
    rc, report = drive(rec)
    assert rc == 0 and report["bit_identical"] and report["max_abs_difference"] == 0.0
    assert report["outputs_compared"] == 2 * rows
    # The shipped Foxglove layout plots what this recording holds: each path's topic, field and probe name, and
    # the point cloud coloured by one of its fields.
    layout = json.loads((SCENE.parents[1] / "foxglove" / "sphflume.json").read_text())
    names = {p.name for g in recording.gauges[:1] + recording.loads[:1] for p in getattr(g, "gauges", None) or g.loads}
    for key, panel in layout["configById"].items():
        for path in panel.get("paths", []):
            topic, _, rest = path["value"].partition(".")
            assert topic in topics and rest.split("[")[0].split(".")[0] in json.loads(
                next(r.data for r in recording.records if r.topic == topic)), path
            if "name==" in rest:
                assert rest.split('"')[1] in names, path
    cloud = layout["configById"]["3D!particles"]["topics"]["/particles"]
    assert cloud["colorField"] == "pressure" in first.dtype.names
    assert layout["configById"]["3D!particles"]["followTf"] == clouds[0].frame_id


def test_every_probe_of_a_beach_scene_is_recorded_written_and_replayed(tmp_path):
    rec, out = tmp_path / "beach.mcap", tmp_path / "out"
    r = subprocess.run([BIN, "run", str(BEACH), "--out", str(out), "--record", str(rec), "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    recording = sphflume.read_recording(rec)
    assert recording.error is None
    check_channels(recording)
    probes = scene_probes(BEACH)
    rows = [every_probe(g, l, probes) for g, l in zip(recording.gauges, recording.loads)]
    # series.csv has the same probes and values (the same numbers, written as text).
    lines = (out / "series.csv").read_text().splitlines()
    assert lines[0].split(",") == ["t", *probes]
    assert len(rows) == len(lines) - 1 == 9
    for row, line in zip(rows, lines[1:]):
        assert [repr(row[n]) for n in probes] == [repr(float(v)) for v in line.split(",")[1:]]
    assert rows[0]["runup"] == -0.2 < rows[-1]["runup"]
    # The package's readers give the same arrays: the run directory's from the text, the recording's from the
    # messages, probe by probe with the units summary.json and the messages name.
    table = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    run = sphflume.read_run(out)
    assert run.finished and run.failure is None and run.summary["steps"] > 0
    assert run.series.names == list(probes) and np.array_equal(run.series.t_s, table[:, 0])
    assert np.array_equal(run.series.values, table[:, 1:])
    assert [run.series.unit(n) for n in probes] == [UNITS[k] for k in probes.values()]
    assert run.series.probe("eta_toe").x_m == 0.4 and run.series.probe("p_back").y_m == 0.02
    series = recording.series()
    assert series.names == list(probes) and [series.unit(n) for n in probes] == [UNITS[k] for k in probes.values()]
    assert np.array_equal(series.t_s, table[:, 0]) and np.array_equal(series.values, table[:, 1:])
    assert np.array_equal(series["front"], run.series["front"]) and series.paddle_x_m.shape == (9,)
    assert [len(e) for e in series.episodes()] == [9]
    rc, report = drive(rec)
    assert rc == 0 and report["bit_identical"], report
    # Each row: the paddle's position and velocity, and every probe.
    assert report["values_compared"] == len(rows) * (2 + len(probes))


def test_run_record_counts_splashes_in_every_status(tmp_path):
    """The seed's dam break in a tank 0.22 m high and 0.25 m long: the surge climbs the far wall and over the
    top. Each particle that leaves is removed and counted: every recorded status carries the count so far, the
    last the summary's."""
    rec, out = tmp_path / "splash.mcap", tmp_path / "out"
    sets = ["sph.dx_m=0.01", "tank.length_m=0.25", "tank.height_m=0.22", "run.end_time_s=0.4",
            "run.output_interval_s=0.02", "sph.max_lost_fraction=0.5"]
    r = subprocess.run([BIN, "run", str(SCENE.parent / "dam_break_zheng2012.toml"), "--out", str(out), "--record",
                        str(rec), "--quiet", *[a for s in sets for a in ("--set", s)]],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    recording = sphflume.read_recording(rec)
    assert recording.error is None
    check_channels(recording)
    lost = [s.lost_particles for s in recording.status]
    summary = json.loads((out / "summary.json").read_text())
    assert lost[0] == 0 and lost == sorted(lost), lost
    assert lost[-1] == summary["lost_fluid_particles"] > 0, (lost, summary)


def rewrite(rec, path, topic=lambda t: t, change=lambda r: None):
    """`rec` written again with the Python mcap writer: each channel's topic mapped by `topic`, each message's
    bytes replaced by `change(record)` where that is not `None`."""
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start()
        w.add_metadata("sphflume.scene", rec.scene)
        ids = {}
        for r in rec.records:
            if r.topic not in ids:
                sid = w.register_schema(r.schema, "jsonschema", rec.schemas[r.schema])
                ids[r.topic] = w.register_channel(topic(r.topic), "json", sid)
            data = change(r)
            w.add_message(ids[r.topic], r.log_time_ns, r.data if data is None else data, r.publish_time_ns)
        w.finish()


def test_replay_drive_sees_a_changed_output_and_reads_topics_without_a_slash(tmp_path):
    rec = sphflume.read_recording(run_recorded(tmp_path, end="0.1"))
    assert {r.topic for r in rec.records} >= {"/gauges", "/wall/loads", "/status", "/particles"}
    assert all(r.topic.startswith("/") for r in rec.records)
    # A recording made before topics had their `/` (`gauges`): replay still maps each topic and compares.
    old = tmp_path / "old.mcap"
    rewrite(rec, old, topic=lambda t: t.removeprefix("/"))
    assert {r.topic for r in sphflume.read_recording(old).records} >= {"gauges", "wall/loads"}
    rc, report = drive(old)
    assert rc == 0 and report["bit_identical"] and report["outputs_compared"] == 2 * len(rec.gauges), report

    tampered, changed = tmp_path / "tampered.mcap", []

    def change(r):
        if r.topic == "/gauges" and not changed and r.message.t_s > 0.05:
            r.message.gauges[1].value += 0.001
            changed.append(r)
            return r.message.to_json()

    rewrite(rec, tampered, change=change)
    assert changed
    rc, report = drive(tampered)
    assert rc == 4 and not report["bit_identical"]
    assert abs(report["max_abs_difference"] - 0.001) < 1e-9, report
    assert "eta_mid" in report["max_difference_at"]


def test_killed_node_leaves_a_recording_readable_to_its_last_chunk(tmp_path):
    rec = tmp_path / "killed.mcap"
    node = sphflume.Node(SCENE, "--record", str(rec), "--record-particles", "0.05", mode="free", binary=BIN)
    try:
        with node.client() as ctl:
            ctl.wait_status(lambda s: s.t_s >= 0.3)
            time.sleep(1.2)  # some finished chunks (one at least every 0.5 s)
            node.kill()  # SIGKILL: no summary, no footer
    finally:
        node.kill()
    assert node.proc.returncode == -signal.SIGKILL
    size = os.path.getsize(rec)
    assert size > 0
    recording = sphflume.read_recording(rec)
    topics = [r.topic for r in recording.records]
    print(f"killed recording: {size} bytes, {len(topics)} messages readable, ended by {recording.error!r}")
    assert topics.count("/gauges") >= 10 and topics.count("/particles") >= 2
    check_channels(recording)
    rc, report = drive(rec)
    assert rc == 0 and report["bit_identical"], report
    assert report["outputs_compared"] == topics.count("/gauges") + topics.count("/wall/loads")


def test_lockstep_recording_with_commands_replays_and_republishes(tmp_path):
    rec = tmp_path / "lock.mcap"
    with sphflume.Node(SCENE, "--record", str(rec), "--record-particles", "0.1", node_id="rec1",
                       binary=BIN) as node, node.client() as ctl:
        for k in range(1, 21):
            t = 0.02 * k
            ctl.command(t, 0.005 * (1 - math.cos(10 * t)), 0.05 * math.sin(10 * t))
            ctl.step()
        ctl.put_raw(b"nonsense")
        ctl.reset()
        ctl.command(0.04, 0.001, 0.0)
        list(ctl.steps(5))
    assert node.proc.returncode == 0
    recording = sphflume.read_recording(rec)
    assert recording.error is None
    check_channels(recording)
    topics = [r.topic for r in recording.records]
    assert topics.count("/paddle/cmd") == 21 and topics.count("/paddle/cmd/rejected") == 1
    assert topics.count("/ctl/events") == 1
    assert [len(e) for e in recording.series().episodes()] == [21, 6]  # t = 0 and 20 steps; reset, 5 steps
    cmds = recording.command_arrays()
    assert np.array_equal(cmds["t_s"][:20], 0.02 * np.arange(1, 21)) and cmds["x_m"][-1] == 0.001
    # Log time never goes back: the episode after the reset starts at the last log time before it (t = 0.4 s),
    # and every status says its episode; each point cloud is stamped with its log time.
    log = [r.log_time_ns for r in recording.records]
    assert log == sorted(log) and log[-1] == round(0.5e9)
    assert round(cmds["applied_s"][-1], 9) == 0.4  # put after the reset, at t = 0 of the second episode
    episodes = [(r.log_time_ns, r.message.episode, r.message.t_s) for r in recording.records if r.topic == "/status"]
    assert [e for _, e, _ in episodes] == sorted(e for _, e, _ in episodes) and episodes[-1][1] == 1
    assert all(lt == round(t * 1e9) + (0 if e == 0 else round(0.4e9)) for lt, e, t in episodes)
    clouds = [(r.log_time_ns, r.message.timestamp) for r in recording.records if r.topic == "/particles"]
    assert len(clouds) >= 6 and all(lt == ts.sec * 10**9 + ts.nsec for lt, ts in clouds)
    rc, report = drive(rec)
    assert rc == 0 and report["bit_identical"] and report["commands"] == 21 and report["resets"] == 1

    # Republish onto zenoh as fast as possible, to a listener of our own.
    port = sphflume.free_port()
    s = sphflume.open_session(listen=[f"tcp/127.0.0.1:{port}"])
    got = sphflume.Collector(s, "rec1")
    encodings = []  # zenoh puts carry their encoding
    raw = s.declare_subscriber(sphflume.node_key("rec1", "**"), lambda sample: encodings.append(str(sample.encoding)))
    try:
        r = subprocess.run([BIN, "replay", str(rec), "--speed", "0", "--connect", f"tcp/127.0.0.1:{port}"],
                           capture_output=True, text=True, timeout=TIMEOUT * 3)
        assert r.returncode == 0, r.stderr
        summary = json.loads(r.stdout)
        assert summary["subscriber_found"] and summary["id"] == "rec1"
        assert got.wait(topics.count("/gauges"), TIMEOUT) and not got.invalid
        assert got.gauges == recording.gauges and got.loads == recording.loads
        assert len(encodings) >= len(recording.records) - 1 and set(encodings) == {"application/json"}, encodings[:3]
    finally:
        raw.undeclare()
        got.close()
        s.close()


def test_the_scene_and_its_paddle_series_are_attachments_so_replay_needs_no_other_file(tmp_path):
    """`run --record` attaches the scene file and the paddle time series it names; `replay --drive` reads them
    from the recording once the originals are gone."""
    scene = SCENE.parent / "time_series_paddle.toml"
    series = SCENE.parent / tomllib.loads(scene.read_text())["paddle"]["motion"]["file"]
    work = tmp_path / "scene"
    work.mkdir()
    for f in (scene, series):
        (work / f.name).write_bytes(f.read_bytes())
    rec = tmp_path / "series.mcap"
    r = subprocess.run([BIN, "run", str(work / scene.name), "--set", "run.end_time_s=0.1", "--set",
                        "run.output_interval_s=0.05", "--out", str(tmp_path / "out"), "--record", str(rec), "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    with open(rec, "rb") as f:
        attached = {a.name: (a.media_type, a.data) for a in make_reader(f).iter_attachments()}
    assert attached == {scene.name: ("application/toml", scene.read_bytes()),
                        series.name: ("text/csv", series.read_bytes())}
    for f in work.iterdir():
        f.unlink()
    work.rmdir()
    rc, report = drive(rec)
    assert rc == 0 and report["bit_identical"] and report["outputs_compared"] == 6, report
