"""Active wave absorption over zenoh: a Python controller closes the loop around `sphflume serve`.

The paddle makes one long-wave pulse, which runs down the flume, reflects from the far wall and comes back. Then
either the paddle holds still (a rigid wall: the pulse reflects again), or it absorbs: its velocity follows the
gauge in front of it, u(t) = -(c/d) η_g(t - Δ), with c = √(g d), Δ the travel time from the gauge to the
paddle and η_g taken relative to the mean level that the paddle's displacement x sets up (x d / L) (linear shallow-water absorption: moving with the incoming wave's water so that it reflects nothing).
The absorber engages once the generated pulse has passed the gauge. The re-reflected pulse is measured at the
mid-flume gauge in both runs:

    K = H(re-reflected) / H(returning)    and    absorbed = 1 - K_absorbing / K_rigid

    python examples/python/absorber.py [--bin target/debug/sphflume] [--set sph.dx_m=0.01] [--json]

It starts its own node in lockstep mode on a free loopback port (`sphflume.Node`) and stops it by PID; the
controller talks to it through `sphflume.Client` (`pip install './python[bus]'`).
"""

import argparse
import json
import math
import os
import pathlib
import sys
import time
import tomllib

import sphflume

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENE = ROOT / "examples" / "scenes" / "cosim_flume.toml"
G = 9.81


def experiment(binary, sets, absorb, amplitude=0.015, pulse_s=1.0, end_s=7.0):
    args = [a for s in sets for a in ("--set", s)]
    with sphflume.Node(SCENE, *args, node_id="absorber" if absorb else "rigid", binary=binary) as node, \
            node.client(timeout_s=60.0) as f:
        scene = f.scene
        h = scene.interval_s
        first = f.step()  # t = h: the still state, to read the probes' positions
        gauges = {g.name: g.x_m for g in first.probes if g.kind == "surface_elevation"}
        x_gauge, x_mid = gauges["eta_paddle"], gauges["eta_mid"]
        spec = tomllib.loads(scene.text)
        x_paddle, length = spec["paddle"]["x_rest_m"], spec["tank"]["length_m"]
        depth = max(b.get("y_m", 0.0) + b["height_m"] for b in spec["fluid"])
        c = math.sqrt(G * depth)
        delay = (x_gauge - x_paddle) / c
        # Generation: a raised-cosine pulse of elevation, made by u = c η / d (shallow-water piston).
        def eta_gen(t):
            return amplitude * 0.5 * (1 - math.cos(2 * math.pi * t / pulse_s)) if 0 <= t <= pulse_s else 0.0

        t, x = first.t_s, first.paddle_x_m
        history = []  # (t, eta at the paddle gauge)
        mid = []
        series = []
        late = []
        slow = None
        late_from = pulse_s / 2 + (2 * (length - x_paddle) + 0.5) / c  # after the returning pulse met the paddle
        smooth = 0.0
        while t < end_s - 1e-9:
            tn = t + h
            if tn <= pulse_s:
                u = c * eta_gen(tn) / depth
            elif absorb and tn >= pulse_s + 2 * delay:
                # Once the generated pulse has passed the gauge, what the gauge read Δ ago is the wave reaching
                # the paddle now.
                past = [e for (te, e) in history if te <= tn - delay]
                u = -(c / depth) * (past[-1] if past else 0.0)
                u = max(-0.45, min(0.45, u))
            else:
                u = 0.0
            x += u * h
            f.command(tn, x, u)
            out = f.step()
            t = out.t_s
            x = out.paddle_x_m
            eta = out.values()
            # A 60 ms low-pass against particle noise, less a 2 s mean: the paddle's displacement raises the mean
            # level (x d / L) and the gauges drift slowly; neither is a wave.
            smooth += (eta["eta_paddle"] - smooth) * min(1.0, h / 0.06)
            slow = smooth if slow is None else slow + (smooth - slow) * min(1.0, h / 2.0)
            history.append((t, smooth - slow if t > pulse_s + 2 * delay else 0.0))
            if t <= pulse_s + 2 * delay:
                slow = None
            mid.append((t, eta["eta_mid"]))
            late.append([eta["eta_paddle"], eta["eta_mid"], eta["eta_far"]] if t >= late_from else None)
            series.append((t, eta["eta_paddle"], eta["eta_mid"], eta["eta_far"], x, u))
        # Windows at mid-flume: the pulse returning from the far wall, then re-reflected from the paddle.
        L = length - x_paddle
        t_return = pulse_s / 2 + (L + (length - x_mid)) / c
        t_rerefl = pulse_s / 2 + (2 * L + (x_mid - x_paddle)) / c
        t_incident = pulse_s / 2 + (x_mid - x_paddle) / c
        win = 0.75 * pulse_s
        def height(tc):
            w = sorted(e for (te, e) in mid if abs(te - tc) <= win)
            base = w[len(w) // 2]
            return max(abs(e - base) for e in w)

        h_incident, h_return, h_rerefl = height(t_incident), height(t_return), height(t_rerefl)
        # Residual waves: the RMS about its own mean of each gauge after the returning pulse met the paddle.
        rows = [r for r in late if r is not None]
        rms = []
        for k in range(3):
            col = [r[k] for r in rows]
            m = sum(col) / len(col)
            rms.append(math.sqrt(sum((v - m) ** 2 for v in col) / len(col)))
        status = f.state()
        return {
            "absorbing": absorb,
            "incident_height_m": h_incident,
            "returning_height_m": h_return,
            "rereflected_height_m": h_rerefl,
            "reflection_coefficient": h_rerefl / h_return,
            "late_from_s": late_from,
            "late_rms_m": rms,
            "late_rms_mean_m": sum(rms) / 3,
            "t_return_s": t_return,
            "t_rereflected_s": t_rerefl,
            "final_paddle_x_m": x,
            "steps": len(mid),
            "end_t_s": status.t_s,
            "series": series,
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.environ.get("SPHFLUME_BIN", str(ROOT / "target" / "debug" / "sphflume")))
    ap.add_argument("--set", action="append", default=[], help="scene override, as for sphflume serve")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--series", help="write both runs' gauge and paddle series to this CSV")
    a = ap.parse_args()
    t0 = time.monotonic()
    rigid = experiment(a.bin, a.set, absorb=False)
    absorbing = experiment(a.bin, a.set, absorb=True)
    result = {
        "rigid": rigid,
        "absorbing": absorbing,
        "absorbed_fraction_of_reflection": 1 - absorbing["reflection_coefficient"] / rigid["reflection_coefficient"],
        "late_wave_energy_ratio": (absorbing["late_rms_mean_m"] / rigid["late_rms_mean_m"]) ** 2,
        "wall_s": time.monotonic() - t0,
        "overrides": a.set,
    }
    if a.series:
        with open(a.series, "w") as f:
            f.write("run,t_s,eta_paddle_m,eta_mid_m,eta_far_m,paddle_x_m,paddle_u_m_s\n")
            for r in (rigid, absorbing):
                for row in r["series"]:
                    f.write(",".join([("absorbing" if r["absorbing"] else "rigid")] + [f"{v:.6g}" for v in row]) + "\n")
    for r in (rigid, absorbing):
        del r["series"]
    if a.json:
        print(json.dumps(result, indent=2))
    else:
        for r in (rigid, absorbing):
            name = "absorbing" if r["absorbing"] else "rigid    "
            print(f"{name}: returning pulse {1e3 * r['returning_height_m']:.2f} mm, re-reflected "
                  f"{1e3 * r['rereflected_height_m']:.2f} mm, K = {r['reflection_coefficient']:.3f}")
        print(f"absorber removes {100 * result['absorbed_fraction_of_reflection']:.0f} % of the reflection; "
              f"wave energy left after the return: {100 * result['late_wave_energy_ratio']:.0f} % of the rigid "
              f"paddle's ({result['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
