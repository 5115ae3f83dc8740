"""A controller's side of `sphflume serve` over zenoh (needs `pip install sphflume[bus]`).

Keys are `sphflume/@v1/<id>/<topic>`: the node takes `paddle/cmd`, publishes `gauges`, `wall/loads` and `status`,
and answers the queries `ctl/step`, `ctl/pause`, `ctl/resume`, `ctl/reset` and `ctl/state`. The node handles
what arrives in arrival order, so a command put before a `ctl/step` is applied before that step. In lockstep mode
time advances only on `ctl/step`, whose reply carries every probe at the new time.

A command is a put: the node says nothing back. It counts each one on `status` (accepted, or rejected by reason
with the reason's text in `last_rejection`), so `Client.command_checked` reads the verdict from the status the
node publishes while answering the next query (statuses are taken from a ring of the latest, in arrival order, so
that status is in hand when the reply is)."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

try:
    import zenoh
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("sphflume.Client needs eclipse-zenoh: pip install 'sphflume[bus]'") from e

from .messages import ControlReply, Gauges, Outputs, PaddleCmd, SceneInfo, Status, StepRequest, WallLoads
from .series import Series

PREFIX = "sphflume/@v1"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


def node_key(node_id: str, suffix: str = "") -> str:
    """The key of topic `suffix` of node `node_id` (its liveliness token when `suffix` is empty)."""
    return f"{PREFIX}/{node_id}/{suffix}" if suffix else f"{PREFIX}/{node_id}"


def open_session(connect: list[str] | tuple[str, ...] = (), listen: list[str] | tuple[str, ...] = ()) -> zenoh.Session:
    """A zenoh peer session that connects to and listens on the given endpoints only (no multicast scouting)."""
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


class BusError(RuntimeError):
    """No reply, or an error reply (e.g. the node's inbound queue is full: ask again)."""


class ControlError(RuntimeError):
    """The node answered a `ctl/*` request with `ok = false`; `reply.error` says why."""

    def __init__(self, reply: ControlReply):
        super().__init__(f"ctl/{reply.action}: {reply.error}")
        self.reply = reply


@dataclass
class CommandResult:
    """What the node did with one paddle command: `accepted`, or the rejection's `code` (`not_after`,
    `beyond_horizon`, `travel`, `speed`, `non_finite`, `queue_full`, `not_commanded`, `malformed`; `dropped` when
    its inbound queue was full) and `reason` in words; `status` is the status that counted it."""

    accepted: bool
    code: str | None
    reason: str | None
    status: Status


class Collector:
    """The `gauges` and `wall/loads` messages node `node_id` publishes from now on, decoded (and validated) as
    they arrive; `series()` pairs them into arrays. Messages that do not validate are kept in `invalid`."""

    def __init__(self, session: zenoh.Session, node_id: str, validate: bool = True):
        self.gauges: list[Gauges] = []
        self.loads: list[WallLoads] = []
        self.invalid: list[tuple[str, bytes, str]] = []
        self._subs = [
            session.declare_subscriber(node_key(node_id, "gauges"), self._taker(Gauges, self.gauges, validate)),
            session.declare_subscriber(node_key(node_id, "wall/loads"), self._taker(WallLoads, self.loads, validate)),
        ]

    def _taker(self, cls, into: list, validate: bool) -> Callable:
        def take(sample):
            payload = sample.payload.to_bytes()
            try:
                into.append(cls.from_json(payload, validate))
            except Exception as e:  # noqa: BLE001 - a bad message is kept, never raised in zenoh's thread
                self.invalid.append((str(sample.key_expr), payload, str(e)))

        return take

    def wait(self, count: int, timeout_s: float = 20.0) -> bool:
        """Wait (bounded) until `count` of each have arrived; whether they did."""
        deadline = time.monotonic() + timeout_s
        while min(len(self.gauges), len(self.loads)) < count:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.01)
        return True

    def series(self) -> Series:
        return Series.from_messages(list(self.gauges), list(self.loads))

    def close(self) -> None:
        for s in self._subs:
            s.undeclare()
        self._subs = []


class Client:
    """A zenoh session talking to node `node_id` at `endpoint`: lockstep steps, paddle commands, status.

    Waits (up to `timeout_s`) for the node's liveliness token and for its `paddle/cmd` subscriber, so the first
    command is not lost. Every message received is validated against the shipped schemas unless
    `validate=False`. Use as a context manager, or call `close()`."""

    STATUS_RING = 1024

    def __init__(self, endpoint: str | list[str] = DEFAULT_ENDPOINT, node_id: str = "flume", *,
                 timeout_s: float = 20.0, validate: bool = True):
        self.id = node_id
        self.timeout_s = timeout_s
        self.validate = validate
        self.session = open_session(connect=[endpoint] if isinstance(endpoint, str) else endpoint)
        try:
            self._cmd = self.session.declare_publisher(self.key("paddle/cmd"),
                                                       congestion_control=zenoh.CongestionControl.BLOCK)
            self._status_sub = self.session.declare_subscriber(self.key("status"),
                                                               zenoh.handlers.RingChannel(self.STATUS_RING))
            self._statuses: list[Status] = []  # drained from the ring, oldest first
            self.invalid: list[tuple[str, bytes, str]] = []
            self._mark = 0
            self._scene: SceneInfo | None = None
            self._wait_for_node()
        except BaseException:
            self.session.close()
            raise

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.session.close()

    def key(self, suffix: str = "") -> str:
        return node_key(self.id, suffix)

    def _wait_for_node(self) -> None:
        deadline = time.monotonic() + self.timeout_s
        while True:
            alive = [r for r in self.session.liveliness().get(self.key(), timeout=1.0) if r.ok is not None]
            if alive and self._cmd.matching_status.matching:
                return
            if time.monotonic() >= deadline:
                raise BusError(f"node {self.id!r} not found on the bus within {self.timeout_s} s "
                               f"(alive: {bool(alive)}, paddle/cmd subscriber: {self._cmd.matching_status.matching})")
            time.sleep(0.05)

    # ---- control ----

    def control(self, action: str, payload: bytes | None = None) -> ControlReply:
        """Ask `ctl/<action>` with a raw payload and return the reply, `ok` or not. Raises `BusError` when no
        reply comes within `timeout_s` or the reply is an error."""
        key = self.key(f"ctl/{action}")
        self._drain()
        self._mark = len(self._statuses)
        replies = list(self.session.get(key, payload=payload, timeout=self.timeout_s))
        if len(replies) != 1:
            raise BusError(f"{key}: {len(replies)} replies")
        r = replies[0]
        if r.ok is None:
            raise BusError(f"{key}: {r.err.payload.to_string()}")
        return ControlReply.from_json(r.ok.payload.to_bytes(), self.validate)

    def _checked(self, action: str, payload: bytes | None = None) -> ControlReply:
        reply = self.control(action, payload)
        if not reply.ok:
            raise ControlError(reply)
        return reply

    def state(self) -> ControlReply:
        """`ctl/state`: time, mode, paused, and the scene the node runs."""
        reply = self._checked("state")
        self._scene = reply.scene
        return reply

    @property
    def scene(self) -> SceneInfo:
        """The scene the node runs (asked once)."""
        if self._scene is None:
            self.state()
        return self._scene

    def step(self, h_s: float | None = None) -> Outputs:
        """Lockstep: advance by `h_s` (s; the node's publication interval if `None`) and return every probe at the
        new time. Raises `ControlError` if the node refuses (not lockstep, bad `h_s`, the simulation failed)."""
        return self._checked("step", StepRequest(h_s).to_json()).outputs

    def steps(self, count: int, h_s: float | None = None) -> Iterator[Outputs]:
        """`count` lockstep steps, yielding each step's outputs (send the next command between them)."""
        for _ in range(count):
            yield self.step(h_s)

    def run_until(self, until_s: float, paddle: Callable[[float, Outputs | None], tuple[float, float] | None] = None,
                  h_s: float | None = None) -> Series:
        """Lockstep from the node's present time to `until_s` (s) in steps of `h_s` (the publication interval if
        `None`); before each step, `paddle(t_next, last_outputs)` may return `(x_m, u_m_s)`, sent as the command
        for the step's end. Returns every step's outputs as arrays."""
        h = h_s if h_s is not None else self.scene.interval_s
        t, last, rows = self.state().t_s, None, []
        while t + 1e-9 * h < until_s:
            cmd = paddle(t + h, last) if paddle is not None else None
            if cmd is not None:
                self.command(t + h, *cmd)
            last = self.step(h_s)
            rows.append(last)
            t = last.t_s
        return Series.from_outputs(rows)

    def pause(self) -> ControlReply:
        return self._checked("pause")

    def resume(self) -> ControlReply:
        return self._checked("resume")

    def reset(self) -> ControlReply:
        """Back to t = 0 with the scene's initial state (the command counters go on)."""
        return self._checked("reset")

    # ---- paddle commands ----

    def command(self, t_s: float, x_m: float, u_m_s: float) -> None:
        """Put a paddle command: reach displacement `x_m` (m) with velocity `u_m_s` (m/s) at time `t_s` (s).
        Non-finite values raise `ValueError` here (JSON cannot carry them)."""
        self._cmd.put(PaddleCmd(t_s, x_m, u_m_s).to_json())

    def put_raw(self, payload: bytes) -> None:
        """Put any bytes on `paddle/cmd` (the node counts what does not parse as `malformed`)."""
        self._cmd.put(payload)

    def command_checked(self, t_s: float, x_m: float, u_m_s: float) -> CommandResult:
        """Put a command and wait for the node's verdict on it. Assumes this client is the node's only commander:
        the verdict is the change of the node's counters across the command."""
        return self._verdict(lambda: self.command(t_s, x_m, u_m_s))

    def put_raw_checked(self, payload: bytes) -> CommandResult:
        """`put_raw`, then the node's verdict as for `command_checked`."""
        return self._verdict(lambda: self.put_raw(payload))

    def _verdict(self, put: Callable[[], None]) -> CommandResult:
        before = self._settled()
        put()
        after = self._settled(lambda s: s.commands_counted() > before.commands_counted())
        if after.accepted_commands > before.accepted_commands:
            return CommandResult(True, None, None, after)
        for code, n in after.rejected_commands.items():
            if n > before.rejected_commands.get(code, 0):
                return CommandResult(False, code, after.last_rejection, after)
        return CommandResult(False, "dropped", "the node's inbound queue was full", after)

    def _settled(self, predicate: Callable[[Status], bool] = lambda s: True) -> Status:
        """The node's status once it has handled everything this client sent: a `ctl/state` is handled after it,
        and the status the node publishes while answering arrives before the reply."""
        self.control("state")
        return self.wait_status(predicate)

    # ---- status ----

    def _drain(self) -> None:
        if len(self._statuses) > 2 * self.STATUS_RING:  # keep the latest, so a long session stays small
            cut = len(self._statuses) - self.STATUS_RING
            del self._statuses[:cut]
            self._mark = max(0, self._mark - cut)
        while (sample := self._status_sub.try_recv()) is not None:
            payload = sample.payload.to_bytes()
            try:
                self._statuses.append(Status.from_json(payload, self.validate))
            except Exception as e:  # noqa: BLE001 - kept, as the Collector keeps them
                self.invalid.append((str(sample.key_expr), payload, str(e)))

    @property
    def statuses(self) -> list[Status]:
        """The statuses received so far (the latest few thousand), oldest first."""
        self._drain()
        return list(self._statuses)

    def wait_status(self, predicate: Callable[[Status], bool] = lambda s: True,
                    timeout_s: float | None = None) -> Status:
        """The latest status that satisfies `predicate` among those received since this client's last `ctl/*`
        request, waiting (bounded) for one. The node publishes one while answering each request, and at least once
        a second otherwise."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + timeout_s
        while True:
            self._drain()
            for s in reversed(self._statuses[self._mark:]):
                if predicate(s):
                    return s
            if time.monotonic() >= deadline:
                last = self._statuses[-1:] or None
                raise TimeoutError(f"no matching status within {timeout_s} s (last: {last})")
            time.sleep(0.01)

    def collect(self) -> Collector:
        """Collect the `gauges` and `wall/loads` this node publishes from now on."""
        return Collector(self.session, self.id, self.validate)


__all__ = ["BusError", "Client", "Collector", "CommandResult", "ControlError", "node_key", "open_session"]
