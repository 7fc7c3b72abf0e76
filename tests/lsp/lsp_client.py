"""A small synchronous LSP client for the tests: JSON-RPC messages with Content-Length
headers over a server subprocess's stdin and stdout, read by a thread into a queue, so
that a test can wait for a reply or a notification with a timeout."""

from __future__ import annotations

import json
import queue
import subprocess
import threading
import time
from typing import Any


class Client:
    def __init__(self, cmd: list[str], cwd: str | None = None, timeout: float = 30.0):
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, cwd=cwd)
        self.timeout = timeout
        self.inbox: queue.Queue[dict | None] = queue.Queue()
        self.notifications: list[dict] = []
        self.requests_from_server: list[dict] = []
        self._next_id = 0
        self._stderr: list[bytes] = []
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=lambda: self._stderr.extend(self.proc.stderr), daemon=True).start()

    # ---- the wire -----------------------------------------------------------------------
    def _read(self) -> None:
        out = self.proc.stdout
        while True:
            headers = {}
            while True:
                line = out.readline()
                if not line:
                    self.inbox.put(None)
                    return
                line = line.strip()
                if not line:
                    break
                key, _, value = line.decode("ascii").partition(":")
                headers[key.strip().lower()] = value.strip()
            body = out.read(int(headers["content-length"]))
            self.inbox.put(json.loads(body))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def _take(self, deadline: float) -> dict:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError(f"no message from the server; its stderr: {self.stderr()}")
        try:
            msg = self.inbox.get(timeout=left)
        except queue.Empty:
            raise TimeoutError(f"no message from the server; its stderr: {self.stderr()}") from None
        if msg is None:
            self.inbox.put(None)
            raise EOFError(f"the server closed its stdout; its stderr: {self.stderr()}")
        return msg

    def _file(self, msg: dict) -> None:
        """Keep a message that is not the one waited for."""
        if "id" in msg and "method" in msg:  # a request of the server's: answer it
            self.requests_from_server.append(msg)
            self.send({"id": msg["id"], "result": None})
        else:
            self.notifications.append(msg)

    def stderr(self) -> str:
        return b"".join(self._stderr).decode(errors="replace")

    # ---- what the tests call ----------------------------------------------------------
    def request(self, method: str, params: Any = None) -> Any:
        """Send a request and return its result (an error reply raises RuntimeError)."""
        self._next_id += 1
        rid = self._next_id
        self.send({"id": rid, "method": method, **({"params": params} if params is not None else {})})
        deadline = time.monotonic() + self.timeout
        while True:
            msg = self._take(deadline)
            if msg.get("id") == rid and "method" not in msg:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result")
            self._file(msg)

    def notify(self, method: str, params: Any = None) -> None:
        self.send({"method": method, **({"params": params} if params is not None else {})})

    def wait_for(self, method: str, match=lambda params: True) -> dict:
        """The params of the first notification of method (kept or to come) that match."""
        deadline = time.monotonic() + self.timeout
        while True:
            for i, n in enumerate(self.notifications):
                if n.get("method") == method and match(n.get("params")):
                    return self.notifications.pop(i)["params"]
            self._file(self._take(deadline))

    def close(self) -> int:
        """shutdown, exit, and the server's exit code."""
        self.request("shutdown")
        self.notify("exit")
        try:
            return self.proc.wait(timeout=self.timeout)
        finally:
            for f in (self.proc.stdin, self.proc.stdout):
                f.close()

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
