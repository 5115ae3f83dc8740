"""Fault injection: `sphflume run --record` and `sphflume serve --record` killed with SIGKILL at random (seeded)
moments, 20 trials each. Every file must open in the mcap stream reader and hold a prefix of the uninterrupted
run's messages, losing at most what was written since the last finished chunk (chunks are finished at least every
0.5 s); `run` must never leave a series.csv or summary.json that looks finished when it is not, and its last
checkpoint (`--checkpoint-every`) must resume to the same series.csv as the run never killed.

The figures (bytes and messages lost) are printed; RELIABILITY.md has them."""

import json
import os
import random
import signal
import struct
import subprocess
import threading
import time

import sphflume
from expect import BIN, SCENE, TIMEOUT

TRIALS = 20
SEED = 20261213
# A small, prescribed-paddle run of about two seconds: deterministic, so every trial's messages are a prefix of
# the uninterrupted run's.
RUN_SET = ["--set", "sph.dx_m=0.02", "--set", "run.end_time_s=1.2", "--set", "run.output_interval_s=0.005",
           "--set", 'paddle.motion={method="solitary_goring1978",wave_height_m=0.02}', "--quiet"]
SERVE_SET = ["--set", "sph.dx_m=0.025", "--set", "paddle.motion.max_travel_m=0.04", "--interval", "0.005"]
# Outputs only: status is published on a wall-clock schedule, so it is not the same run to run.
DETERMINISTIC = ("/gauges", "/wall/loads")
FLUSH_S = 0.5


def complete_prefix_bytes(path):
    """Bytes of the file that are whole MCAP records (magic, then opcode u8, length u64 LE, body): what any
    reader can use. The rest is the unfinished tail that a kill cut off (the chunk being written, whose length
    is still the writer's placeholder)."""
    data = open(path, "rb").read()
    pos = 8 if data[:8] == b"\x89MCAP0\r\n" else 0
    while pos + 9 <= len(data):
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if pos + 9 + length > len(data):
            break
        pos += 9 + length
    # What is left is at most one record: the unfinished chunk (opcode 0x06), or a record cut mid-header.
    assert pos == len(data) or len(data) - pos < 9 or data[pos] == 0x06, f"tail record opcode {data[pos]:#x}"
    return pos, len(data)


def outputs(path):
    # A killed file ends inside a chunk (the writer streams a chunk with a placeholder length and fills it in when
    # the chunk is finished): the reader stops there with an McapError or EOFError (read_messages catches only
    # those), after every finished chunk. Not validated here (≈ 0.5 ms a message, 10 s over the trials): the bytes
    # are compared with the uninterrupted run's, whose messages test_record validates.
    rec = sphflume.read_recording(path, validate=False)
    return [(r.topic, r.data) for r in rec.records if r.topic in DETERMINISTIC], rec.error


def run_cmd(out, rec, *extra):
    return [BIN, "run", str(SCENE), "--out", str(out), "--record", str(rec), *RUN_SET, *extra]


def test_run_record_killed_at_random_moments(tmp_path):
    ref_dir = tmp_path / "ref"
    t0 = time.monotonic()
    r = subprocess.run(run_cmd(ref_dir, tmp_path / "ref.mcap"), capture_output=True, text=True, timeout=300)
    full_s = time.monotonic() - t0
    assert r.returncode == 0, r.stderr
    ref, err = outputs(tmp_path / "ref.mcap")
    assert err is None and len(ref) > 100
    ref_series = (ref_dir / "series.csv").read_bytes()
    rng = random.Random(SEED)
    killed, finished, lost_bytes, kept, resumed = 0, 0, [], [], 0
    for k in range(TRIALS):
        out, rec, ck = tmp_path / f"o{k}", tmp_path / f"k{k}.mcap", tmp_path / f"k{k}.ck"
        p = subprocess.Popen(run_cmd(out, rec, "--checkpoint", str(ck), "--checkpoint-every", "0.1"),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.05, 0.9 * full_s))
        os.kill(p.pid, signal.SIGKILL)
        rc = p.wait(TIMEOUT)
        series, summary = out / "series.csv", out / "summary.json"
        if rc == -signal.SIGKILL and not summary.exists():
            killed += 1
            assert not series.exists() or series.read_bytes() == ref_series, "an unfinished series.csv"
        else:
            finished += 1
            assert series.read_bytes() == ref_series
            json.loads(summary.read_text())
        if rec.exists():
            got, _ = outputs(rec)
            assert got == ref[: len(got)], f"trial {k}: not a prefix of the uninterrupted run"
            whole, size = complete_prefix_bytes(rec)
            lost_bytes.append(size - whole)
            kept.append(len(got))
        # One trial in three, if killed, resumes from its last checkpoint (written atomically: always whole).
        if rc == -signal.SIGKILL and ck.exists() and k % 3 == 0:
            r = subprocess.run([BIN, "run", str(SCENE), "--out", str(out), *RUN_SET, "--resume", str(ck)],
                               capture_output=True, text=True, timeout=300)
            assert r.returncode == 0, r.stderr
            assert series.read_bytes() == ref_series, f"trial {k}: resumed series.csv differs"
            resumed += 1
    print(f"run --record: {TRIALS} kills ({killed} mid-run, {finished} after the end), full run {full_s:.2f} s, "
          f"{len(ref)} output messages; recovered {min(kept)}..{max(kept)}; unfinished tail bytes: "
          f"max {max(lost_bytes)}, total {sum(lost_bytes)}; {resumed} resumed from checkpoints bit-identically")
    assert killed >= TRIALS // 2
    assert resumed >= 3


def test_serve_record_killed_at_random_moments(tmp_path):
    """Lockstep: the client counts the steps the node replied to before the kill, so the messages lost are
    exactly the replied steps missing from the file; they must be at most those of the last FLUSH_S."""
    ref_rec = tmp_path / "ref.mcap"
    with sphflume.Node(SCENE, "--record", str(ref_rec), *SERVE_SET, binary=BIN) as node, node.client() as ctl:
        list(ctl.steps(400))
    assert node.proc.returncode == 0
    ref, err = outputs(ref_rec)
    assert err is None and len(ref) == 802  # the outputs at t = 0, then two per step
    rng = random.Random(SEED + 1)
    lost_msgs, lost_bytes, kept = [], [], []
    for k in range(TRIALS):
        rec = tmp_path / f"n{k}.mcap"
        node = sphflume.Node(SCENE, "--record", str(rec), *SERVE_SET, binary=BIN)
        ctl = node.client()
        ctl.timeout_s = 2.0  # a request in flight when the node dies gets no reply
        replied, stop = [], threading.Event()

        def stepper():
            while not stop.is_set() and len(replied) < 400:
                try:
                    ctl.step()
                except (sphflume.BusError, sphflume.ControlError):
                    break
                replied.append(time.monotonic())

        th = threading.Thread(target=stepper, daemon=True)
        th.start()
        time.sleep(rng.uniform(0.1, 2.0))
        t_kill = time.monotonic()
        n_replied = len(replied)
        node.kill()
        stop.set()
        th.join(TIMEOUT)
        ctl.close()
        assert node.proc.returncode == -signal.SIGKILL
        got, err = outputs(rec)
        assert got == ref[: len(got)], f"trial {k}: not a prefix"
        steps_recorded = max(0, len(got) - 2) // 2
        lost = n_replied - steps_recorded
        # The unfinished chunk holds what was written since the last finished one (one at least every FLUSH_S of
        # wall time, busy or idle); 0.25 s of margin for a loaded machine.
        recent = sum(1 for t in replied[:n_replied] if t > t_kill - FLUSH_S - 0.25)
        assert lost <= recent + 1, f"trial {k}: {lost} steps lost, {recent} replied in the last {FLUSH_S} s"
        whole, size = complete_prefix_bytes(rec)
        print(f"trial {k}: replied {n_replied}, recorded {steps_recorded}, reader stopped by {err!r}"[:160])
        lost_msgs.append(max(lost, 0) * 2)
        lost_bytes.append(size - whole)
        kept.append(steps_recorded)
    print(f"serve --record: {TRIALS} kills; steps recorded {min(kept)}..{max(kept)}; output messages lost per "
          f"kill (replied but not in the file): max {max(lost_msgs)}, mean {sum(lost_msgs) / TRIALS:.1f}; "
          f"unfinished tail bytes: max {max(lost_bytes)}, total {sum(lost_bytes)}")
    assert max(kept) > 0
