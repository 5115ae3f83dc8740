"""`sphflume serve` as a child process on a free loopback port: what an example or a test starts, talks to
through `Client`, and ends by its process id."""

from __future__ import annotations

import os
import pathlib
import shutil
import signal
import socket
import subprocess
import threading

TIMEOUT_S = 20.0


def find_binary(binary: str | os.PathLike | None = None) -> str:
    """`binary`, else `$SPHFLUME_BIN`, else `sphflume` on the `PATH`."""
    found = binary or os.environ.get("SPHFLUME_BIN") or shutil.which("sphflume")
    if not found:
        raise FileNotFoundError("no sphflume binary: pass binary=, set SPHFLUME_BIN or put sphflume on the PATH")
    return str(found)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Node:
    """`sphflume serve SCENE --id ID --mode MODE --listen tcp/127.0.0.1:PORT ARGS...`, started and up (its first
    stdout line says so) when the constructor returns. `args` are further `serve` arguments (`--set k=v`,
    `--record FILE`, `--interval S`, ...). Its stdout and stderr are read into `lines` and `errors` as they come."""

    def __init__(self, scene: str | os.PathLike, *args: str, node_id: str = "flume", mode: str = "lockstep",
                 binary: str | os.PathLike | None = None, timeout_s: float = TIMEOUT_S):
        self.id = node_id
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.timeout_s = timeout_s
        cmd = [find_binary(binary), "serve", str(scene), "--id", node_id, "--mode", mode, "--listen", self.endpoint,
               *map(str, args)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines: list[str] = []
        self.errors: list[str] = []
        ready = threading.Event()

        def read(stream, into, first_line):
            for line in stream:
                into.append(line)
                first_line and ready.set()
            ready.set()  # ended: it exited

        threading.Thread(target=read, args=(self.proc.stdout, self.lines, True), daemon=True).start()
        threading.Thread(target=read, args=(self.proc.stderr, self.errors, False), daemon=True).start()
        ready.wait(timeout_s)
        if not (self.lines and self.lines[0].startswith("sphflume serve:")):
            self.kill()
            raise RuntimeError(f"sphflume serve did not start: {''.join(self.lines + self.errors)}")

    def __enter__(self) -> Node:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def client(self, **kw):
        """A `Client` connected to this node."""
        from .client import Client

        return Client(self.endpoint, self.id, **kw)

    def resident_kib(self) -> int:
        """The node's resident memory (KiB), from /proc (Linux)."""
        for line in pathlib.Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
        raise RuntimeError("no VmRSS")

    def stop(self) -> int:
        """SIGTERM, and wait: the node publishes a last status, finishes its recording and exits 0."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGTERM)
        try:
            return self.proc.wait(self.timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            raise

    def kill(self) -> None:
        """SIGKILL (no last status, the recording left as it is)."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.wait(self.timeout_s)
