#!/usr/bin/env python3
"""Load test of `sphflume serve`: N commands/s for S seconds from two publishers (separate processes), a slow
subscriber (sleeps in its callback), and a lockstep controller stepping all along. Measures the node's resident
memory, checks that every command sent is accounted for on `status` (accepted + rejected by reason + dropped by
the inbound queue = sent), and that every lockstep reply is right (ok, time advanced by exactly the step, finite
outputs that match the published gauges).

    .venv/bin/python scripts/load_test.py --seconds 60 --rate 10000      # the documented run (RELIABILITY.md)

tests/python/test_load.py runs it for 5 s. Prints one JSON object with the figures; exit code 1 if a check fails."""

import argparse
import json
import math
import multiprocessing as mp
import os
import pathlib
import sys
import time

import sphflume

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "cosim_flume.toml"
BIN = os.environ.get("SPHFLUME_BIN", str(ROOT / "target" / "debug" / "sphflume"))
CMD = b'{"schema":"sphflume.paddle_cmd.v1","t_s":%r,"x_m":%r,"u_m_s":0.0}'


def publisher(endpoint, key, rate, seconds, seed, sent_q, start_ev):
    """Put `rate` payloads/s for `seconds`: future commands (two in three), malformed ones, and some over the
    travel limit; report how many were put."""
    import zenoh

    s = sphflume.open_session(connect=[endpoint])
    pub = s.declare_publisher(key, congestion_control=zenoh.CongestionControl.BLOCK)
    deadline = time.monotonic() + 10
    while not pub.matching_status.matching and time.monotonic() < deadline:
        time.sleep(0.01)
    start_ev.wait(30)
    sent, k, t0 = 0, 0, time.monotonic()
    put = pub.put
    while True:
        el = time.monotonic() - t0
        if el >= seconds:
            break
        due = int(el * rate)
        while sent < due:
            m = k % 6
            if m == 5:
                put(b'{"schema":"sphflume.paddle_cmd.v1","t_s":1e400}' if seed else b"not json")
            elif m == 4:
                put(CMD % (1.0 + 1e-4 * k, 10.0))  # far over the travel limit
            else:
                put(CMD % (1.0 + 1e-4 * k + 1e-5 * seed, 0.0))
            k += 1
            sent += 1
        time.sleep(0.0005)
    s.close()
    sent_q.put(sent)


def stepper(ctl, refused):
    """ctl/step, retried while the node answers that its inbound queue is full (a refusal it counts in
    `dropped_inbound`, as it does commands); `refused[0]` counts those answers. The reply, ok or not."""
    while True:
        try:
            return ctl.control("step", b'{"schema":"sphflume.step_request.v1"}')
        except sphflume.BusError as e:
            assert "inbound queue is full" in str(e), e
            refused[0] += 1
            time.sleep(0.005)


def run(seconds=60.0, rate=10_000, step_every=0.02, slow_s=0.05, verbose=True):
    node = sphflume.Node(SCENE, "--set", "sph.dx_m=0.025", "--set", "paddle.motion.max_travel_m=0.04", "--interval",
                         "0.01", binary=BIN)
    ctl = node.client()
    result = {"seconds": seconds, "rate_target": rate}
    procs = []
    try:
        # The slow subscriber: its own session, 50 ms per sample.
        slow = sphflume.open_session(connect=[node.endpoint])
        slow_seen = [0]

        def sleepy(sample):
            slow_seen[0] += 1
            time.sleep(slow_s)

        subs = [slow.declare_subscriber(sphflume.node_key(node.id, t), sleepy)
                for t in ("gauges", "wall/loads", "status")]
        published = ctl.collect()
        refused = [0]
        step = lambda: stepper(ctl, refused)  # noqa: E731
        assert step().ok
        ctx = mp.get_context("spawn")
        sent_q, start_ev = ctx.Queue(), ctx.Event()
        for seed in (0, 1):
            p = ctx.Process(target=publisher,
                            args=(node.endpoint, sphflume.node_key(node.id, "paddle/cmd"), rate / 2, seconds, seed,
                                  sent_q, start_ev))
            p.start()
            procs.append(p)
        time.sleep(3.0)  # the publishers' sessions are up
        rss0 = node.resident_kib()
        rss_peak, rss_samples = rss0, []
        start_ev.set()
        t0 = time.monotonic()
        steps, bad_replies, t_prev, h = 0, [], None, 0.01
        replies = {}
        last_rss = t0
        while time.monotonic() - t0 < seconds + 0.5:
            r = step()
            steps += 1
            t = r.t_s
            probes = r.outputs.values() if r.outputs else {}
            ok = r.ok and bool(probes) and all(math.isfinite(v) for v in probes.values())
            if t_prev is not None and abs(t - (t_prev + h)) > 1e-9:
                ok = False
            if not ok:
                bad_replies.append(r)
            t_prev = t
            replies[round(t, 9)] = probes
            now = time.monotonic()
            if now - last_rss >= 0.5:
                rss = node.resident_kib()
                rss_peak = max(rss_peak, rss)
                rss_samples.append(rss)
                last_rss = now
            time.sleep(step_every)
        sent = sum(sent_q.get(timeout=60) for _ in procs)
        elapsed = time.monotonic() - t0
        for p in procs:
            p.join(30)
        time.sleep(1.0)
        assert step().ok
        # Status carries the counters; wait until the node has taken everything that arrived.
        deadline = time.monotonic() + 30
        while True:
            assert step().ok
            time.sleep(0.2)
            st = ctl.wait_status()  # the latest, since that step
            total = st.commands_counted()
            if total >= sent + refused[0] or time.monotonic() > deadline:
                break
        # Lockstep replies agree with what was published for the same time.
        published = {round(g.t_s, 9): {v.name: v.value for v in g.gauges} for g in list(published.gauges)}
        mismatched = sum(1 for t, v in replies.items()
                         if t in published and any(v.get(n) != x for n, x in published[t].items()))
        compared = sum(1 for t in replies if t in published)
        result.update(
            commands_sent=sent,
            commands_per_s=round(sent / seconds),  # the publishers put for exactly `seconds`
            accepted=st.accepted_commands,
            rejected=st.rejected_commands,
            dropped_inbound=st.dropped_inbound,
            accounted=total,
            step_requests_refused_queue_full=refused[0],
            lockstep_steps=steps,
            bad_replies=len(bad_replies),
            replies_compared_with_published=compared,
            replies_mismatched=mismatched,
            slow_subscriber_samples=slow_seen[0],
            rss_kib_start=rss0,
            rss_kib_peak=rss_peak,
            rss_kib_end=node.resident_kib(),
            node_alive=node.proc.poll() is None,
        )
        for s_ in subs:
            s_.undeclare()
        slow.close()
    finally:
        for p in procs:
            if p.is_alive():
                p.kill()
        ctl.close()
        node.stop()
    checks = {
        # dropped_inbound also counts the step requests refused with "queue full" (answered, then retried).
        "every command accounted for": result["accounted"]
        == result["commands_sent"] + result["step_requests_refused_queue_full"],
        "rate reached (95 %)": result["commands_per_s"] >= 0.95 * rate,
        "no bad lockstep reply": result["bad_replies"] == 0 and result["replies_mismatched"] == 0,
        "replies compared": result["replies_compared_with_published"] > 0,
        "memory bounded (< 32 MiB growth)": result["rss_kib_peak"] - result["rss_kib_start"] < 32 * 1024,
        "node alive": result["node_alive"],
    }
    result["checks"] = checks
    if verbose:
        print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--seconds", type=float, default=60.0)
    a.add_argument("--rate", type=int, default=10_000, help="commands/s over both publishers")
    args = a.parse_args()
    r = run(args.seconds, args.rate)
    sys.exit(0 if all(r["checks"].values()) else 1)
