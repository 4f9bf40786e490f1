"""A minimal Chrome DevTools Protocol client over ``--remote-debugging-pipe`` (messages are
JSON terminated by NUL on file descriptors 3 and 4), enough to load a page, read what its
scripts did, click, and collect console messages, exceptions and dialogs."""

from __future__ import annotations

import contextlib
import json
import os
import queue
import shutil
import subprocess
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

BINARIES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The first Chromium binary on PATH, or None."""
    for name in BINARIES:
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with one page, driven over a pipe."""

    def __init__(
        self,
        exe: str,
        user_data_dir: Path,
        timeout_s: float = 600.0,
        stderr: Any = subprocess.DEVNULL,
    ) -> None:
        self.timeout_s = timeout_s
        to_chrome_r, self._to_chrome_w = os.pipe()
        self._from_chrome_r, from_chrome_w = os.pipe()

        def wire() -> None:  # runs in the child: the protocol's fixed descriptors 3 and 4
            # Move both ends out of the way first, so that neither dup2 clobbers the other.
            r, w = os.dup(to_chrome_r) + 100, os.dup(from_chrome_w) + 100
            os.dup2(to_chrome_r, r)
            os.dup2(from_chrome_w, w)
            os.dup2(r, 3)
            os.dup2(w, 4)

        args = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--mute-audio",
            # Any attempt to reach the network fails: pages must work offline.
            "--host-resolver-rules=MAP * ~NOTFOUND",
            f"--user-data-dir={user_data_dir}",
            "--remote-debugging-pipe",
            "about:blank",
        ]
        self._proc = subprocess.Popen(
            args, preexec_fn=wire, close_fds=False, stdout=subprocess.DEVNULL, stderr=stderr
        )
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._replies: dict[int, dict[str, Any]] = {}
        self._inbox: queue.Queue[dict[str, Any]] = queue.Queue()
        self.events: list[dict[str, Any]] = []
        threading.Thread(target=self._read, daemon=True).start()
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"
        ]
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable", session=True)

    def _read(self) -> None:
        buf = b""
        while True:
            chunk = os.read(self._from_chrome_r, 1 << 16)
            if not chunk:
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                self._inbox.put(json.loads(raw))

    def _pump(self, deadline: float) -> dict[str, Any]:
        msg = self._inbox.get(timeout=max(0.01, deadline - time.monotonic()))
        if "id" in msg:
            self._replies[msg["id"]] = msg
        else:
            self.events.append(msg)
            if msg.get("method") == "Page.javascriptDialogOpening":
                # Dismiss so the page goes on; the test sees the event.
                self._send("Page.handleJavaScriptDialog", {"accept": False}, True)
        return msg

    def _send(self, method: str, params: dict[str, Any] | None, session: bool) -> int:
        self._next_id += 1
        msg: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        os.write(self._to_chrome_w, json.dumps(msg).encode() + b"\0")
        return self._next_id

    def call(
        self, method: str, params: dict[str, Any] | None = None, session: bool = False
    ) -> dict[str, Any]:
        """Send a command and wait for its result."""
        mid = self._send(method, params, session)
        deadline = time.monotonic() + self.timeout_s
        while mid not in self._replies:
            self._pump(deadline)
        reply = self._replies.pop(mid)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        result: dict[str, Any] = reply.get("result", {})
        return result

    def goto(self, url: str) -> None:
        """Navigate and wait for the load event."""
        start = len(self.events)
        self.call("Page.navigate", {"url": url}, session=True)
        deadline = time.monotonic() + self.timeout_s
        while not any(e.get("method") == "Page.loadEventFired" for e in self.events[start:]):
            self._pump(deadline)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        result = self.call(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": True},
            session=True,
        )
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_until(self, condition: str) -> Any:
        """Wait until the JavaScript expression ``condition`` is truthy in the page and return
        its value. The page checks it again on every change of its document (a
        MutationObserver), so the wait ends with the change that makes it true; the
        browser's ``timeout_s`` only stops a hung test."""
        return self.evaluate(f"""new Promise((resolve) => {{
            const check = () => {{ const v = ({condition}); if (v) {{ resolve(v); return true; }}
                                   return false; }};
            if (check()) return;
            const seen = new MutationObserver(() => {{ if (check()) seen.disconnect(); }});
            seen.observe(document, {{attributes: true, childList: true, characterData: true,
                                     subtree: true}});
        }})""")

    def pump_until(self, done: Callable[[], bool]) -> None:
        """Take the browser's messages as they come until ``done()`` holds (checked after
        each); the browser's ``timeout_s`` only stops a hung test."""
        deadline = time.monotonic() + self.timeout_s
        while not done():
            self._pump(deadline)

    def problems(self) -> list[str]:
        """Console messages of level error/warning, uncaught exceptions, log errors (e.g. a
        Content-Security-Policy refusal) and dialogs (alert) seen so far."""
        out = []
        for e in self.events:
            method, params = e.get("method"), e.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in (
                "error",
                "warning",
                "assert",
            ):
                out.append(f"console.{params['type']}: {params.get('args')}")
            elif method == "Runtime.exceptionThrown":
                out.append(f"exception: {params.get('exceptionDetails', {}).get('text')}")
            elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
                out.append(f"log: {params['entry'].get('text')}")
            elif method == "Page.javascriptDialogOpening":
                out.append(f"dialog: {params.get('type')} {params.get('message')}")
        return out

    def close(self) -> None:
        """Close the browser and wait for it to exit."""
        with contextlib.suppress(RuntimeError, queue.Empty, OSError):
            self.call("Browser.close")
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        os.close(self._to_chrome_w)
