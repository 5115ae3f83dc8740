"""What `sphflume run SCENE --out DIR` leaves in DIR, read into arrays.

A finished run has `series.csv` (a `t` column, then one column per probe in scene order) and `summary.json` (the
run's figures, and each probe's kind, unit and place); a run that failed has `series.csv.partial` (the rows up to
the failure) and `failure.json` (the typed error) instead."""

from __future__ import annotations

import csv
import json
import os
import pathlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from .series import Probe, Series


@dataclass
class Run:
    """A run directory: its probe series, `summary.json` (finished runs) or `failure.json` (failed runs)."""

    path: pathlib.Path
    series: Series
    summary: dict[str, Any] | None
    failure: dict[str, Any] | None

    @property
    def finished(self) -> bool:
        return self.summary is not None


def read_run(path: str | os.PathLike) -> Run:
    """Read a run directory. Probe units and places come from `summary.json`; a failed run has none (its probes
    carry only their names)."""
    d = pathlib.Path(path)
    summary = _json(d / "summary.json")
    failure = _json(d / "failure.json")
    series_file = d / "series.csv"
    if not series_file.exists():
        series_file = d / "series.csv.partial"
    if not series_file.exists():
        raise FileNotFoundError(f"{d}: neither series.csv nor series.csv.partial: not a run directory")
    with open(series_file, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:1] != ["t"]:
        raise ValueError(f"{series_file}: the header does not start with `t`")
    names = rows[0][1:]
    data = np.array([[float(v) for v in r] for r in rows[1:]], dtype=float).reshape(len(rows) - 1, len(names) + 1)
    described = {p["name"]: p for p in (summary or {}).get("probes", [])}
    probes = []
    for n in names:
        p = described.get(n, {})
        probes.append(Probe(n, p.get("kind"), p.get("unit"), p.get("x"), p.get("y")))
    return Run(d, Series(data[:, 0].copy(), probes, data[:, 1:].copy()), summary, failure)


def _json(p: pathlib.Path) -> dict[str, Any] | None:
    return json.loads(p.read_text()) if p.exists() else None
