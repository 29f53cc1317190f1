"""A simulated cutter on a pty, for the `send` tests, and tests of the simulator itself.

It reads everything the line brings (as a UART does) into a small buffer and drops what does
not fit; executes commands from the buffer at its own pace; answers ESC.B / ESC.L at receipt
(device control) and OA when executed; sends XOFF near full and XON when drained. It can be
told to stall (stop executing), or to disappear after a number of bytes (cable pulled: it
still cuts what it had received, then its end of the line closes).
"""

from __future__ import annotations

import os
import re
import select
import threading
import time
from collections import Counter

XON, XOFF, ESC, ETX = b"\x11", b"\x13", b"\x1b", b"\x03"


class _Machine:
    """The cutter itself; runs in a child process so that it reads the line promptly."""

    def __init__(
        self,
        dialect: str = "hpgl",
        flow: str = "xonxoff",
        buffer: int = 256,
        delay: float = 0.0005,
        stall_after: int | None = None,
        disappear_after: int | None = None,
        paper: list | None = None,
        start: tuple[int, int] = (0, 0),
        start_down: bool = False,
        master: int = -1,
    ):
        self.dialect, self.flow, self.capacity, self.delay = dialect, flow, buffer, delay
        self.stall_after, self.disappear_after = stall_after, disappear_after
        self.paper = paper if paper is not None else []  # pen-down segments cut, in order
        self.pos, self.down = tuple(start), start_down
        self.master = master
        self.buf = bytearray()
        self.lock = threading.Lock()
        # The XON/XOFF state and the byte that announces it change together: otherwise the
        # receiver's XOFF can reach the wire after the executor's XON, and the sender waits
        # for an XON that never comes.
        self.flow_lock = threading.Lock()
        self.received = self.dropped = self.executed = 0
        self.in_hand = 0  # bytes read from the line and not yet taken into the buffer
        self.errors: list[bytes] = []
        self.xoff = False
        self.busy = False
        self.gone = threading.Event()
        self.unplugged = threading.Event()
        self.closed = False
        self._esc = b""
        self.rx = threading.Thread(target=self._receive, daemon=True)
        self.ex = threading.Thread(target=self._execute, daemon=True)
        self.rx.start()
        self.ex.start()

    # -- the line ------------------------------------------------------------------------
    def _send(self, data: bytes) -> None:
        if not self.unplugged.is_set():
            try:
                os.write(self.master, data)
            except OSError:
                pass

    def _receive(self) -> None:
        while not self.gone.is_set():
            if self.unplugged.is_set():
                return
            if self.xoff:  # the sender's port holds what it has not transmitted
                time.sleep(0.0005)
                continue
            r, _, _ = select.select([self.master], [], [], 0.01)
            if not r:
                continue
            # read and counted in one step for wait_idle, which holds the lock: the bytes are
            # either on the line or in hand, never in neither
            with self.lock:
                try:
                    data = os.read(self.master, 16)  # a UART FIFO's worth
                except OSError:
                    return
                self.in_hand = len(data)
            for i in range(len(data)):
                if self.disappear_after is not None and self.received >= self.disappear_after:
                    # Cable pulled: bytes in transit are lost; the machine cuts what it holds.
                    self.unplugged.set()
                    self._close()
                    with self.lock:
                        self.in_hand = 0
                    return
                self.received += 1
                self._byte(data[i : i + 1])
            with self.lock:
                self.in_hand = 0

    def _byte(self, b: bytes) -> None:
        if self.dialect == "hpgl" and (self._esc or b == ESC):
            self._esc += b
            if len(self._esc) == 3:
                seq, self._esc = self._esc, b""
                with self.lock:
                    free = self.capacity - len(self.buf)
                if seq == b"\x1b.K":  # abort: discard a partly received command
                    with self.lock:
                        self.buf.clear()
                elif seq == b"\x1b.B":
                    self._send(b"%d\r" % free)
                elif seq == b"\x1b.L":
                    self._send(b"%d\r" % self.capacity)
            return
        with self.lock:
            if len(self.buf) >= self.capacity:
                self.dropped += 1
                return
            self.buf += b
            high = len(self.buf) >= self.capacity - 64
        if self.flow == "xonxoff" and high:
            with self.flow_lock:
                if not self.xoff:
                    self.xoff = True
                    self._send(XOFF)

    # -- the machine ---------------------------------------------------------------------
    def _next_command(self) -> bytes | None:
        end = b";" if self.dialect == "hpgl" else ETX
        with self.lock:
            k = self.buf.find(end)
            if k < 0:
                starving = True
            else:
                starving = False
            if not starving:
                cmd = bytes(self.buf[: k + 1])
                del self.buf[: k + 1]
                self.busy = True
            # XON once half empty, or when what is left is only part of a command
            low = starving or len(self.buf) <= self.capacity // 2
        if self.flow == "xonxoff" and low:
            with self.flow_lock:
                if self.xoff:
                    self.xoff = False
                    self._send(XON)
        return None if starving else cmd.strip()

    def _execute(self) -> None:
        while not self.gone.is_set():
            if self.stall_after is not None and self.executed >= self.stall_after:
                time.sleep(0.02)
                continue
            cmd = self._next_command()
            if cmd is None:
                if self.unplugged.is_set():
                    return  # it has cut all it had
                time.sleep(0.001)
                continue
            (self._hpgl if self.dialect == "hpgl" else self._gpgl)(cmd)
            self.executed += 1
            self.busy = False
            if self.delay:
                time.sleep(self.delay)

    def _move(self, to: tuple[int, int], down: bool) -> None:
        if down and to != self.pos:
            self.paper.append((self.pos, to))
        self.pos, self.down = to, down

    def _hpgl(self, cmd: bytes) -> None:
        m = re.fullmatch(rb"([A-Z]{2})([-\d,\s]*);", cmd.replace(b"\r", b"").replace(b"\n", b""))
        if not m:
            self.errors.append(cmd)
            return
        op, args = m.group(1), [int(v) for v in re.findall(rb"-?\d+", m.group(2))]
        if op in (b"PU", b"PD"):
            if len(args) % 2:
                self.errors.append(cmd)
                return
            self.down = op == b"PD"
            for i in range(0, len(args), 2):
                self._move((args[i], args[i + 1]), self.down)
        elif op == b"OA":
            self._send(b"%d,%d,%d\r" % (*self.pos, int(self.down)))
        elif op == b"IN":
            self.down = False
        elif op not in (b"SP", b"VS", b"FS"):
            self.errors.append(cmd)

    def _gpgl(self, cmd: bytes) -> None:
        body = cmd[:-1]
        if body[:1] in (b"M", b"D") and body[1:2].isdigit():
            a, b = (int(v) for v in body[1:].split(b","))
            self._move((a, b), body[:1] == b"D")

    # -- the test's view -----------------------------------------------------------------
    def _close(self) -> None:
        if not self.closed:
            self.closed = True
            os.close(self.master)

    def report(self) -> dict:
        return {
            "paper": self.paper,
            "pos": self.pos,
            "down": self.down,
            "dropped": self.dropped,
            "received": self.received,
            "executed": self.executed,
            "errors": self.errors,
        }

    def stop(self) -> None:
        self.gone.set()
        self.ex.join(2)
        self.rx.join(2)
        self._close()

    def wait_idle(self, timeout: float = 120.0) -> None:
        """Wait until the machine has cut everything it received (after a pulled cable too):
        nothing on the line, nothing read but not yet buffered (this could return while the
        receiver still had part of a chunk to take in, the last command uncut), no whole
        command left, none being executed. `timeout` only bounds a machine that is stuck."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                end = b";" if self.dialect == "hpgl" else ETX
                quiet = self.closed or (
                    not self.xoff and not select.select([self.master], [], [], 0)[0]
                )
                if (quiet and not self.in_hand and end not in self.buf and not self.busy) or (
                    self.stall_after is not None and self.executed >= self.stall_after
                ):
                    return
            time.sleep(0.02)


def _serve(conn, kwargs: dict) -> None:
    master, slave = os.openpty()  # the line is opened here: the parent holds no end of it
    conn.send(os.ttyname(slave))
    machine = _Machine(master=master, **kwargs)
    while True:
        request = conn.recv()
        if request == "finished":
            machine.wait_idle()
            conn.send(machine.report())
        elif request == "close":  # a machine switched off after it has cut what it holds
            machine.wait_idle()
            machine.stop()
            conn.send(machine.report())
            return


class SimCutter:
    """A simulated cutter on a pty: `port` is the path a sender opens; the machine runs in a
    child process. `paper` (a list) collects the pen-down segments across sessions."""

    def __init__(self, paper: list | None = None, **kwargs):
        import multiprocessing

        self.capacity = kwargs.get("buffer", 256)
        self.paper = paper if paper is not None else []
        # A fresh interpreter, not a fork: the test process has threads by now (an S3
        # client's event loop, servers), and a forked child can inherit a lock one of them
        # held and hang; the machine then stops answering XON (seen once in a full run).
        spawn = multiprocessing.get_context("spawn")
        self._conn, child = spawn.Pipe()
        self._proc = spawn.Process(target=_serve, args=(child, kwargs), daemon=True)
        self._proc.start()
        self.port = self._conn.recv()  # only the machine holds the line: when it goes, the port fails
        self._report: dict | None = None
        self._closed = False

    def _update(self, report: dict) -> None:
        self._report = report
        self.pos, self.down = report["pos"], report["down"]
        self.dropped, self.errors = report["dropped"], report["errors"]
        self.received, self.executed = report["received"], report["executed"]

    def finished(self) -> None:
        """Wait until the machine has cut everything it received."""
        if not self._closed:
            self._conn.send("finished")
            self._update(self._conn.recv())

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._conn.send("close")
        report = self._conn.recv()
        self._update(report)
        self.paper.extend(tuple(map(tuple, seg)) for seg in report["paper"])
        self._proc.join(5)


def segments(job_bytes: bytes) -> Counter:
    """The pen-down segments a job asks for (device units), as a multiset."""
    from papercut_compiler.send.commands import parse_job

    job = parse_job(job_bytes)
    out: Counter = Counter()
    pos = (0, 0)
    for c in job.commands:
        if job.dialect == "hpgl" and c.kind in ("cut", "move"):
            nums = [int(v) for v in re.findall(rb"-?\d+", c.data)]
            for i in range(0, len(nums) - 1, 2):
                nxt = (nums[i], nums[i + 1])
                if c.kind == "cut" and nxt != pos:
                    out[(pos, nxt)] += 1
                pos = nxt
        elif job.dialect == "gpgl" and c.end is not None:
            if c.kind == "cut" and c.end != pos:
                out[(pos, c.end)] += 1
            pos = c.end
    return out


def test_simulator_cuts_what_it_is_sent_and_answers_esc_b():
    import serial

    sim = SimCutter(flow="escb", buffer=128)
    try:
        ser = serial.Serial(sim.port, 9600, timeout=30)  # bounds an answer that never comes
        ser.write(b"\x1b.L")
        assert ser.read_until(b"\r") == b"128\r"
        ser.write(b"IN;PU0,0;PD40,0,40,40;PU0,0;OA;")
        assert ser.read_until(b"\r") == b"0,0,0\r"
        ser.write(b"\x1b.B")
        assert ser.read_until(b"\r") == b"128\r"
        ser.close()
    finally:
        sim.close()
    assert sim.paper == [((0, 0), (40, 0)), ((40, 0), (40, 40))]


def test_simulator_drops_bytes_when_its_buffer_overflows():
    import serial

    sim = SimCutter(flow="none", buffer=64, delay=0.01)
    try:
        ser = serial.Serial(sim.port, 9600, timeout=2)
        ser.write(b"PD1,1;" * 100)
        ser.flush()
        sim.finished()  # it has read all of it (it slept 0.2 s, and closed the line on a slow machine)
        ser.close()
    finally:
        sim.close()
    assert sim.dropped > 0
