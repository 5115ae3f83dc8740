"""The load test (scripts/load_test.py) for 5 s: two publishers at 10,000 commands/s together, a slow subscriber
and a lockstep controller. The 60 s run is the documented command in RELIABILITY.md."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts"))
import load_test  # noqa: E402


def test_serve_under_load_accounts_for_every_command_and_keeps_stepping_right():
    r = load_test.run(seconds=5.0, rate=10_000)
    assert all(r["checks"].values()), r
