"""The real `sphflume worker` asked by the real eclipse-zenoh client: requests and replies validated against
schemas/, a run's series equal to `sphflume run`'s, malformed requests refused with the reason."""

import dataclasses
import json
import os
import signal
import subprocess
import threading

import sphflume
from expect import BIN, ROOT, TIMEOUT

SCENE = ROOT / "examples" / "scenes" / "dam_break_zheng2012.toml"
SETS = ["sph.dx_m=0.02", "run.end_time_s=0.05"]


def ask(s, key, payload):
    """A work request's reply (validated, typed), and whether it was an ok reply rather than an error reply."""
    replies = list(s.get(key, payload=payload, timeout=TIMEOUT))
    assert len(replies) == 1, f"{key}: {len(replies)} replies"
    r = replies[0]
    if r.ok is not None:
        return True, sphflume.WorkReply.from_json(r.ok.payload.to_bytes())
    return False, sphflume.WorkReply.from_json(r.err.payload.to_bytes())


def test_worker_runs_a_scene_sent_as_text_and_refuses_malformed_requests(tmp_path):
    endpoint = f"tcp/127.0.0.1:{sphflume.free_port()}"
    proc = subprocess.Popen(
        [BIN, "worker", "--id", "py", "--threads", "1", "--listen", endpoint],
        stdout=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    lines = []
    ready = threading.Event()

    def read():
        for line in proc.stdout:
            lines.append(line)
            ready.set()
        ready.set()

    threading.Thread(target=read, daemon=True).start()
    try:
        assert ready.wait(TIMEOUT) and lines[0].startswith("sphflume worker: ready"), lines
        s = sphflume.open_session(connect=[endpoint])
        key = "sphflume/@v1/worker/py/run"
        alive = [r.ok.key_expr for r in s.liveliness().get("sphflume/@v1/worker/*", timeout=TIMEOUT) if r.ok]
        assert [str(k) for k in alive] == ["sphflume/@v1/worker/py"]

        ok, r = ask(s, key, b"{not json")
        assert not ok and not r.ok and "sphflume.work_request.v1" in r.error and r.refused == 1

        req = sphflume.WorkRequest("py-1", SCENE.name, SCENE.read_text(), overrides=SETS)
        sphflume.validate(req.to_dict())
        ok, r = ask(s, key, req.to_json())
        assert ok and r.ok and r.id == "py-1" and r.worker == "py", r.error
        assert (r.served, r.refused) == (1, 1)
        out = tmp_path / "local"
        cmd = [BIN, "run", str(SCENE), "--threads", "1", "--quiet", "--out", str(out)]
        for x in SETS:
            cmd += ["--set", x]
        subprocess.run(cmd, check=True, capture_output=True, timeout=TIMEOUT)
        assert r.series_csv == (out / "series.csv").read_text()
        assert r.summary["steps"] == json.loads((out / "summary.json").read_text())["steps"]

        # A point of a sweep: the case's error, here.
        point = dataclasses.replace(req, id="py-2", point=sphflume.PointSpec("dam-break", 0.02, "defaults"))
        sphflume.validate(point.to_dict())  # what is sent is valid too
        ok, r = ask(s, key, point.to_json())
        assert ok and r.point.particles == 266 and r.point.status == "ok", r
        s.close()
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGTERM)
        assert proc.wait(TIMEOUT) == 0
