"""Probe time series as numpy arrays: one column per probe, in scene order, with each probe's kind and unit.

The same type comes from the bus (`Client.collect().series()`, or `Series.from_outputs` of lockstep replies), from a
run directory (`read_run`) and from an MCAP recording (`read_recording`), so a controller, a batch run and a
replayed log are compared with the same code."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from .messages import Gauges, Outputs, ProbeValue, WallLoads


@dataclass(frozen=True)
class Probe:
    """What a probe is: its name (the `series.csv` column), kind, the unit of its values, and where it is."""

    name: str
    kind: str | None
    unit: str | None
    x_m: float | None = None
    y_m: float | None = None
    wall: str | None = None
    sampling: str | None = None

    @staticmethod
    def of(p: ProbeValue) -> Probe:
        return Probe(p.name, p.kind, p.unit, p.x_m, p.y_m, p.wall, p.sampling)


@dataclass
class Series:
    """`values[i, k]` is probe `probes[k]` at time `t_s[i]` (s). `step` and the paddle's displacement (m) and
    velocity (m/s) are there when the source carries them (the bus and recordings do; `series.csv` does not)."""

    t_s: np.ndarray
    probes: list[Probe]
    values: np.ndarray
    step: np.ndarray | None = None
    paddle_x_m: np.ndarray | None = None
    paddle_u_m_s: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.probes]

    def probe(self, name: str) -> Probe:
        for p in self.probes:
            if p.name == name:
                return p
        raise KeyError(f"no probe {name!r}; the probes are {self.names}")

    def __getitem__(self, name: str) -> np.ndarray:
        """The values of probe `name` (in its `unit`)."""
        return self.values[:, self.probes.index(self.probe(name))]

    def unit(self, name: str) -> str | None:
        return self.probe(name).unit

    def of_kind(self, kind: str) -> dict[str, np.ndarray]:
        """Every probe of one kind (e.g. `surface_elevation`), name -> values."""
        return {p.name: self[p.name] for p in self.probes if p.kind == kind}

    @staticmethod
    def from_outputs(outputs: Iterable[Outputs]) -> Series:
        """The outputs of consecutive steps (e.g. the lockstep replies of `Client.step`)."""
        rows = list(outputs)
        return _build(
            [(o.t_s, o.step, o.paddle_x_m, o.paddle_u_m_s, o.probes) for o in rows],
            [Probe.of(p) for p in rows[0].probes] if rows else [],
        )

    @staticmethod
    def from_messages(gauges: Iterable[Gauges], loads: Iterable[WallLoads]) -> Series:
        """Published or recorded `gauges` and `wall/loads` messages, paired by time and step in the order the
        `gauges` came (a `gauges` without its `wall/loads` yet is left out)."""
        by_time: dict[tuple[float, int], list[WallLoads]] = {}
        for w in loads:
            by_time.setdefault((w.t_s, w.step), []).append(w)
        rows = []
        for g in gauges:
            ws = by_time.get((g.t_s, g.step))
            if ws:
                w = ws.pop(0)
                rows.append((g.t_s, g.step, g.paddle_x_m, g.paddle_u_m_s, g.gauges + w.loads))
        return _build(rows, [Probe.of(p) for p in rows[0][4]] if rows else [])

    def episodes(self) -> Iterator[Series]:
        """The series split where time goes back (a `ctl/reset` starts again from t = 0)."""
        cuts = [0, *(np.flatnonzero(np.diff(self.t_s) < 0) + 1), len(self)]
        for a, b in zip(cuts, cuts[1:]):
            yield self._slice(slice(a, b))

    def _slice(self, s: slice) -> Series:
        cut = lambda a: None if a is None else a[s]  # noqa: E731
        return Series(self.t_s[s], self.probes, self.values[s], cut(self.step), cut(self.paddle_x_m),
                      cut(self.paddle_u_m_s))


def _build(rows: list, probes: list[Probe]) -> Series:
    names = [p.name for p in probes]
    values = np.empty((len(rows), len(names)))
    for i, (*_, ps) in enumerate(rows):
        if [p.name for p in ps] != names:
            raise ValueError(f"row {i}: probes {[p.name for p in ps]} differ from the first row's {names}")
        values[i] = [p.value for p in ps]
    col = lambda k, dt=float: np.array([r[k] for r in rows], dtype=dt)  # noqa: E731
    return Series(col(0), probes, values, col(1, np.int64), col(2), col(3))
