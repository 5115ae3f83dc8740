"""The real `sphflume serve` driven through the `sphflume` package's Client over the real eclipse-zenoh; every
message validated against the schemas the package ships (which equal schemas/, test_package.py)."""

import json
import math
import time

import numpy as np
import pytest

import sphflume
from expect import BEACH, BIN, SCENE, TIMEOUT, UNITS, every_probe, scene_probes


@pytest.fixture
def lockstep():
    node = sphflume.Node(SCENE, "--set", "run.end_time_s=1000", binary=BIN)
    ctl = node.client()
    yield node, ctl
    ctl.close()
    assert node.stop() == 0


def test_lockstep_steps_commands_and_publishes_valid_messages(lockstep):
    node, ctl = lockstep
    published = ctl.collect()
    state = ctl.state()
    assert state.ok and state.scene.takes_commands and state.t_s == 0.0
    assert state.scene.interval_s == 0.02
    w = 2 * math.pi
    for k in range(1, 6):
        t = 0.02 * k
        ctl.command(t, 0.01 * math.sin(w * t), 0.01 * w * math.cos(w * t))
        out = ctl.step()
        assert abs(out.t_s - t) < 1e-9
    # The same loop, by the client: a command for the end of each step, then the step.
    series = ctl.run_until(0.2, lambda t, last: (0.01 * math.sin(w * t), 0.01 * w * math.cos(w * t)))
    assert np.allclose(series.t_s, 0.02 * np.arange(6, 11), rtol=0, atol=1e-9) and len(series) == 5
    # The last command was for this time: the paddle is exactly there.
    assert abs(series.paddle_x_m[-1] - 0.01 * math.sin(w * 0.2)) < 1e-9
    assert series.names == ["eta_paddle", "eta_mid", "eta_far", "p_far_bed", "force_right", "force_paddle"]
    assert [series.unit(n) for n in series.names] == ["m", "m", "m", "Pa", "N/m", "N/m"]
    assert published.wait(10, TIMEOUT) and not published.invalid
    for g in published.gauges:
        assert [p.x_m for p in g.gauges] == [0.4, 1.15, 1.9]
    for l in published.loads:
        assert {p.kind for p in l.loads} == {"pressure", "wall_force", "paddle_force"}
    assert any(l.loads[1].wall == "right" for l in published.loads)
    st = ctl.wait_status(lambda s: s.accepted_commands == 10)
    assert st.mode == "lockstep" and st.particles > 2000 and st.dt_s > 0
    assert not ctl.invalid


def test_a_command_is_accepted_and_a_bad_one_refused_with_its_reason(lockstep):
    node, ctl = lockstep
    ok = ctl.command_checked(0.04, 0.002, 0.05)
    assert ok.accepted and ok.code is None and ok.status.accepted_commands == 1, ok
    far = ctl.command_checked(0.06, 0.5, 0.0)  # over the scene's 0.1 m travel
    assert not far.accepted and far.code == "travel" and "0.1" in far.reason, far
    late = ctl.command_checked(0.04, 0.002, 0.05)  # not after the last accepted command
    assert not late.accepted and late.code == "not_after", late
    junk = ctl.put_raw_checked(b'{"schema":"sphflume.paddle_cmd.v1","t_s":0.1}')
    assert not junk.accepted and junk.code == "malformed" and "missing field `x_m`" in junk.reason, junk
    assert junk.status.rejected_commands == {"travel": 1, "not_after": 1, "malformed": 1}
    with pytest.raises(ValueError):
        ctl.command(0.1, math.nan, 0.0)  # JSON cannot carry it: refused before it is sent
    # The accepted command is the paddle's motion: it is there at 0.04 s.
    out = ctl.step(0.04)
    assert abs(out.paddle_x_m - 0.002) < 1e-12 and abs(out.paddle_u_m_s - 0.05) < 1e-12
    with pytest.raises(sphflume.ControlError, match="h_s"):
        ctl.step(-1.0)
    assert node.proc.poll() is None


def test_every_probe_of_a_served_beach_scene_arrives_with_its_value_unit_and_name():
    with sphflume.Node(BEACH, node_id="beach", binary=BIN) as node, node.client() as ctl:
        probes = scene_probes(BEACH)
        assert set(probes.values()) >= {"runup", "surface_elevation", "surge_front", "column_height"}
        published = ctl.collect()
        assert ctl.state().ok  # the subscriptions are in place before the first step
        steps = 8
        outputs = list(ctl.steps(steps))
        # The step's reply lists every probe too, with its unit.
        for out in outputs:
            assert [(p.name, p.unit) for p in out.probes] == [(n, UNITS[k]) for n, k in probes.items()]
        assert published.wait(steps, TIMEOUT) and not published.invalid
        by_t = {l.t_s: l for l in published.loads}
        rows = [every_probe(g, by_t[g.t_s], probes) for g in published.gauges]
        assert len(rows) == steps
        first, last = rows[0], rows[-1]
        # The column (0.2 m, dx = 0.02 m) falls, its front runs out past the beach's toe and the water climbs it.
        assert 0.2 > first["column"] > last["column"]
        assert first["front"] < 0.4 < last["front"]
        assert first["runup"] == -0.2 and last["runup"] > -0.17
        assert last["eta_toe"] > -0.17
        assert first["p_back"] > 0 and last["force_back"] > 0
        # As arrays: the replies and the published messages are the same numbers, per probe, with units.
        replied, pub = sphflume.Series.from_outputs(outputs), published.series()
        assert replied.names == pub.names == list(probes)
        assert [replied.unit(n) for n in probes] == [UNITS[k] for k in probes.values()]
        assert np.array_equal(replied.t_s, pub.t_s) and np.array_equal(replied.values, pub.values)
        assert np.allclose(replied.t_s, 0.02 * np.arange(1, steps + 1), rtol=0, atol=1e-9)
        assert replied["runup"][0] == first["runup"] and replied["force_back"][-1] == last["force_back"]
        assert replied.of_kind("surface_elevation").keys() == {"eta_toe"}
        assert np.array_equal(replied.step, pub.step) and np.all(np.diff(replied.step) > 0)


def test_bad_input_is_rejected_counted_and_reported(lockstep):
    node, ctl = lockstep
    ctl.command(0.1, 0.001, 0.0)
    ctl.step(0.05)
    bad = [
        b"",  # empty
        b"{not json",  # malformed
        b"\xff\xfe\x00",  # not UTF-8
        json.dumps({"schema": "sphflume.paddle_cmd.v2", "t_s": 1, "x_m": 0, "u_m_s": 0}).encode(),  # other version
        json.dumps({"schema": "sphflume.paddle_cmd.v1", "t_s": "soon", "x_m": 0, "u_m_s": 0}).encode(),  # mistyped
        json.dumps({"schema": "sphflume.paddle_cmd.v1", "t_s": 1}).encode(),  # missing fields
        json.dumps({"schema": "sphflume.paddle_cmd.v1", "t_s": 1, "x_m": 0, "u_m_s": 0, "z": 1}).encode(),  # unknown
        b'{"schema":"sphflume.paddle_cmd.v1","t_s":1e999,"x_m":0,"u_m_s":0}',  # infinite
        b"[" * 100_000,  # huge
    ]
    for p in bad:
        ctl.put_raw(p)
    ctl.command(0.02, 0.0, 0.0)  # late: before the present
    ctl.command(0.1, 0.001, 0.0)  # duplicate of the last accepted command
    ctl.command(0.5, 0.5, 0.0)  # over the 0.1 m travel
    ctl.command(0.5, 0.0, 0.6)  # over the 0.5 m/s speed
    ctl.command(0.2, -0.04, 0.0)  # reachable only by moving too fast (0.04 m in 0.1 s, Hermite peak)
    r = ctl.control("step", b'{"schema":"sphflume.step_request.v1","h_s":-1}')
    assert not r.ok and "h_s" in r.error
    r = ctl.control("step", b"garbage")
    assert not r.ok and r.error.startswith("ctl/step")
    ctl.step()  # still serving
    want = {"malformed": len(bad), "not_after": 2, "travel": 1, "speed": 2}
    st = ctl.wait_status(lambda s: sum(s.rejected_commands.values()) >= sum(want.values()))
    assert st.rejected_commands == want, st
    assert st.accepted_commands == 1
    assert st.last_error
    assert node.proc.poll() is None


def test_an_absurd_command_time_is_refused_beyond_the_horizon_and_the_next_taken(lockstep):
    """Issue 25: t_s = 1e308 used to be accepted and then lock out every later command as `not_after`."""
    node, ctl = lockstep
    ctl.step()
    ctl.command(1e308, 0.0, 0.0)
    ctl.command(0.06, 0.002, 0.0)
    ctl.step()
    out = ctl.step()
    assert abs(out.t_s - 0.06) < 1e-9
    assert abs(out.paddle_x_m - 0.002) < 1e-12, out
    st = ctl.wait_status(lambda s: s.accepted_commands == 1)
    assert st.rejected_commands == {"beyond_horizon": 1}, st
    assert st.last_rejection == (
        "command time 1e308 s is beyond the horizon: more than 10 s ahead of the present, 0.02 s"
    )
    assert node.proc.poll() is None


def test_flood_of_commands_leaves_memory_bounded(lockstep):
    """10,000 commands/s for 10 s: the node keeps serving and its resident memory stays bounded."""
    node, ctl = lockstep
    ctl.step()
    # Warm up the paths the flood takes, then measure.
    for k in range(200):
        ctl.command(1.0 + 0.001 * k, 0.0, 0.0)
        ctl.put_raw(b"{bad")
    time.sleep(0.5)
    before = node.resident_kib()
    sent, t0, peak = 400, time.monotonic(), before
    rate, seconds = 10_000, 10.0
    bad = b'{"schema":"sphflume.paddle_cmd.v1","t_s":"x"}'
    k = 200
    put = ctl.put_raw
    while time.monotonic() - t0 < seconds:
        due = 400 + int((time.monotonic() - t0) * rate)
        while sent < due:
            # Three future commands in four (they fill the 4096-command queue, then pass the 10 s horizon), one
            # malformed.
            if k % 4 == 3:
                put(bad)
            else:
                put(b'{"schema":"sphflume.paddle_cmd.v1","t_s":%r,"x_m":0.0,"u_m_s":0.0}' % (1.0 + 0.001 * k))
            k += 1
            sent += 1
        if k % 20 == 0:
            peak = max(peak, node.resident_kib())
        time.sleep(0.0005)
    elapsed = time.monotonic() - t0
    assert sent - 400 >= 0.95 * rate * seconds and elapsed < seconds + 1, f"sent only {sent} in {elapsed:.1f} s"
    ctl.step()
    st = ctl.wait_status(lambda s: s.commands_counted() >= sent)
    after = node.resident_kib()
    peak = max(peak, after)
    print(
        f"flood: {sent} commands in {elapsed:.1f} s; RSS {before} KiB before, peak {peak} KiB, {after} KiB after; "
        f"accepted {st.accepted_commands}, rejected {st.rejected_commands}, dropped {st.dropped_inbound}"
    )
    assert st.commands_counted() == sent
    assert st.rejected_commands["queue_full"] > 0
    assert st.accepted_commands <= 4096 + 2
    assert peak - before < 64 * 1024, f"RSS grew by {(peak - before) / 1024:.1f} MiB"


def test_realtime_mode_never_runs_ahead_of_the_wall_clock():
    args = ["--set", "sph.dx_m=0.025", "--set", "paddle.motion.max_travel_m=0.04", "--interval", "0.05",
            "--start-paused"]
    with sphflume.Node(SCENE, *args, mode="realtime", binary=BIN) as node, node.client() as ctl:
        assert ctl.state().paused
        t0 = time.monotonic()
        ctl.resume()
        time.sleep(1.5)
        st = ctl.wait_status(lambda s: s.t_s > 0.3)
        wall = time.monotonic() - t0
        assert st.mode == "realtime" and not st.paused
        assert st.t_s <= wall + 0.05 + 1e-9, (st.t_s, wall)
        assert st.lag_s >= 0.0
        with pytest.raises(sphflume.ControlError, match="lockstep"):
            ctl.step()
        p = ctl.pause()
        time.sleep(0.3)
        assert ctl.state().t_s == p.t_s
    assert node.proc.returncode == 0


def test_remote_listen_needs_allow_remote():
    import subprocess

    r = subprocess.run([BIN, "serve", str(SCENE), "--listen", "tcp/0.0.0.0:7999"], capture_output=True, text=True,
                       timeout=TIMEOUT)
    assert r.returncode == 2 and "--allow-remote" in r.stderr
    r = subprocess.run([BIN, "serve", str(SCENE), "--id", "a/b"], capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 2 and "--id" in r.stderr
