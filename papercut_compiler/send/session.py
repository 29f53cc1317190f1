"""One sending session: resume point, preamble, blocks, acknowledgement, lifting on Ctrl-C."""

from __future__ import annotations

import bisect
import time

from .commands import ParsedJob, blocks
from .journal import Journal
from .link import Interrupted, LineLost, PortError, StallError, buffer_size, free_bytes, position

POLL = 0.005
TRANSIT_SECONDS = 0.1
"""Line time that may be in transit where no queue count shows it (XON/XOFF, RTS/CTS, none)."""


class Session:
    """Streams `job` from the journal's resume point and keeps the journal up to date."""

    def __init__(
        self,
        ser,
        job: ParsedJob,
        journal: Journal,
        job_path,
        flow,
        timeout,
        buffer,
        block,
        stop,
        say,
    ):
        self.ser, self.job, self.journal, self.job_path = ser, job, journal, job_path
        self.flow, self.timeout, self.buffer, self.block = flow, timeout, buffer, block
        self.stop, self.say = stop, say
        self.messages: list[str] = []
        self.stream = 0  # bytes written in this session
        self.ends: list[int] = []  # session byte offset where each sent job command ends
        self.first = 0  # job index of ends[0]
        self.baud = float(getattr(ser, "baudrate", 0) or 9600)
        self.t0 = time.monotonic()

    def _note(self, msg: str) -> None:
        self.messages.append(msg)
        self.say(msg)

    def _write(self, data: bytes, at: int) -> None:
        import serial

        try:
            self.ser.write(data)
        except serial.SerialTimeoutException:
            raise StallError(
                f"the cutter stopped accepting data at command {at + 1} of {len(self.job.commands)} "
                f"(no XON for {self.timeout:g} s); resume with --resume"
            ) from None
        except Exception as e:  # noqa: BLE001 - SerialException, OSError, termios.error alike
            raise PortError(
                f"the port went away at command {at + 1} of {len(self.job.commands)} ({e}); resume with --resume"
            ) from None
        self.stream += len(data)

    def _done_from_consumed(self, consumed: int) -> int:
        """Job index of the first command not wholly within the first `consumed` session bytes."""
        return self.first + bisect.bisect_right(self.ends, consumed)

    def _acknowledge(self, at: int) -> None:
        if self.flow == "escb":
            free = self._wait_free(0, at)
            done = self._done_from_consumed(self.stream - (self.capacity - free))
        else:
            queued = self._drain(at)
            # Unknown: the device's buffer, the OS queue, and what may be in transit unseen
            # (adapter FIFOs; a pty reports no queue at all): two blocks or 0.1 s of line.
            transit = max(2 * self.block, int(self.baud / 10 * TRANSIT_SECONDS))
            done = self._done_from_consumed(self.stream - queued - self.buffer - transit)
        self.journal.done = max(self.journal.done, min(done, self.journal.sent))
        self.journal.save(self.job_path)

    def _pace(self) -> None:
        """Write no faster than the line carries (10 bits a byte): a port that hides its queue
        (a pty, some URL handlers) must not run further ahead of the cutter than a real line."""
        due = self.t0 + self.stream * 10 / self.baud
        wait = due - time.monotonic()
        if wait > 0:
            time.sleep(wait)

    def _discard_input(self) -> None:
        """Drop what the device said (chatter, and loop://'s echo of what we wrote) by reading
        it, not by flushing the port's input: a flush also drops an XON the line discipline
        has not taken in yet, and the port then stays stopped (under load, about one time in
        three on a pty) until the send times out."""
        waiting = int(self.ser.in_waiting)
        if waiting:
            self.ser.read(waiting)

    def _drain(self, at: int) -> int:
        """Let the OS queue run down to one block (bounding what is in transit); return it."""
        deadline = time.monotonic() + self.timeout
        while True:
            try:
                self._discard_input()
                queued = int(self.ser.out_waiting)
            except Exception:  # noqa: BLE001 - URL handlers without a queue count
                return 0
            if queued <= self.block:
                return queued
            if time.monotonic() >= deadline:
                raise StallError(
                    f"the cutter stopped taking data at command {at + 1} of {len(self.job.commands)} "
                    f"({queued} bytes stuck in the port for {self.timeout:g} s); resume with --resume"
                )
            time.sleep(POLL)

    def _wait_free(self, need: int, at: int) -> int:
        """Ask ESC.B until the device has `need` bytes free; its free space. A StallError
        after `timeout` seconds: the buffer stayed full if the device answered within them
        (its last question may have gone unanswered: a slow or busy device), else it
        stopped answering."""
        deadline = time.monotonic() + self.timeout
        answered = False
        while True:
            try:
                free = free_bytes(self.ser, min(self.timeout, 2.0))
            except LineLost as e:
                raise PortError(
                    f"the port went away at command {at + 1} of {len(self.job.commands)} ({e}); "
                    "resume with --resume"
                ) from None
            if free is None and not answered and time.monotonic() >= deadline:
                raise StallError(
                    f"the cutter stopped answering ESC.B at command {at + 1} of {len(self.job.commands)}; "
                    "resume with --resume"
                )
            if free is not None:
                answered = True
                if free >= need:
                    return free
            if answered and time.monotonic() >= deadline:
                raise StallError(
                    f"the cutter's buffer stayed full for {self.timeout:g} s at command {at + 1} of "
                    f"{len(self.job.commands)}; resume with --resume"
                )
            time.sleep(POLL)

    def _resume_point(self) -> tuple[int, int]:
        """(first command to send, end of the commands that may already be done).

        Under ESC.B the device is asked where its tool is (OA, answered once its buffer has run
        out): the one command in the unacknowledged window that leaves the tool there, in that
        state, is the last one cut. Otherwise everything sent after the journal's mark may be.
        """
        j, start = self.journal, self.journal.done
        if self.flow == "escb" and self.job.dialect == "hpgl" and j.sent > j.done:
            pos = position(self.ser, min(self.timeout, 5.0))
            if pos is not None:
                window = range(max(j.done - 1, 0), j.sent)
                hits = [
                    k
                    for k in window
                    if self.job.commands[k].end == pos[:2] and self.job.commands[k].down == pos[2]
                ]
                if len(hits) == 1:
                    return hits[0] + 1, hits[0] + 1
                if hits:
                    start = max(j.done, hits[0] + 1)
        return start, j.sent

    def run(self, progress) -> tuple[int, int]:
        job, j = self.job, self.journal
        n = len(job.commands)
        if self.flow == "escb":
            self.capacity = buffer_size(self.ser, min(self.timeout, 5.0)) or self.buffer
            self.block = max(16, min(self.block, self.capacity // 2))
        start, maybe_done = self._resume_point() if j.sent else (0, 0)
        repeated = job.cuts_between(start, maybe_done)
        if j.sent:
            back = 0
            if maybe_done > start:
                last = job.commands[maybe_done - 1]
                back = last.start + len(last.data) - job.commands[start].start
            kind = (
                "ESC.B told what was done"
                if self.flow == "escb"
                else f"backing up {back} bytes: the device's {self.buffer}-byte buffer and what the line may hold"
            )
            self._note(
                f"resuming at command {start + 1} of {n} ({kind}): repeating {repeated} cut"
                f"{'s' if repeated != 1 else ''} that may already be done"
            )
            if job.dialect == "hpgl":  # ESC.K: the device drops a command cut short by the failure
                self._write(b"\x1b.K", start)
            pre = job.preamble()
            if start > len(pre):
                self._write(b"".join(c.data for c in pre), start)
                at, _ = job.position_before(start)
                self._write(job.lift(at) + job.move(at), start)
        j.done = start
        self.first = start
        try:
            for lo, hi in blocks(job, start, self.block):
                if self.stop.is_set():
                    self._lift(lo)
                chunk = b"".join(c.data for c in job.commands[lo:hi])
                if self.flow == "escb":
                    self._wait_free(len(chunk), lo)
                self._write(chunk, lo)
                if self.flow != "escb":
                    self._pace()
                acc = self.stream - len(chunk)
                for c in job.commands[lo:hi]:
                    acc += len(c.data)
                    self.ends.append(acc)
                j.sent = max(j.sent, hi)
                self._acknowledge(lo)
                progress(job.commands[hi - 1].start + len(job.commands[hi - 1].data), hi)
        finally:
            j.save(self.job_path)  # whatever stopped us, the journal says how far we got
        if self.flow == "escb":
            self._wait_free(self.capacity, n - 1)
            j.done = n
        j.finished = True
        j.save(self.job_path)
        return start, repeated

    def _lift(self, at: int) -> None:
        """Ctrl-C: raise the tool at a command boundary, keep the journal, stop."""
        pos, _ = self.job.position_before(at)
        try:
            self.ser.write_timeout = min(self.timeout, 2.0)
            self.ser.write(self.job.lift(pos))
            self.ser.flush()
        except Exception:  # noqa: BLE001 - lifting is best effort once the user stops
            pass
        self.journal.save(self.job_path)
        raise Interrupted(
            f"stopped by Ctrl-C before command {at + 1} of {len(self.job.commands)}; the tool is lifted; "
            f"{self.journal.done} commands are known done; continue with --resume"
        )
