"""A job file as a list of commands: where each ends, whether it cuts, where it leaves the tool.

`send` writes whole commands only, and resumes at a command boundary: it needs to know, for
any command, the set-up that must precede it and the place the tool must be moved to first.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

ETX = b"\x03"
_HPGL = re.compile(rb"[^;]*;(?:\r?\n)?", re.S)
_NUMS = re.compile(rb"-?\d+")


@dataclass(frozen=True)
class Command:
    """One command as bytes (with its terminator), and what it does to the tool."""

    data: bytes
    start: int  # byte offset in the job
    kind: str  # "setup", "move", "cut" or "other"
    end: tuple[int, int] | None  # device position after it, None if it does not move
    down: bool  # tool down after it


@dataclass(frozen=True)
class ParsedJob:
    dialect: str  # "hpgl" or "gpgl"
    commands: tuple[Command, ...]
    eol: bytes  # what follows a terminator in this job ("" or "\r\n"), for commands we add

    @property
    def size(self) -> int:
        last = self.commands[-1] if self.commands else None
        return last.start + len(last.data) if last else 0

    def preamble(self) -> list[Command]:
        """The set-up before the first move: sent again before a resumed job."""
        out = []
        for c in self.commands:
            if c.kind in ("move", "cut"):
                break
            out.append(c)
        return out

    def position_before(self, index: int) -> tuple[tuple[int, int], bool]:
        """Where the tool is, and whether it is down, just before command `index`."""
        pos, down = (0, 0), False
        for c in self.commands[:index]:
            if c.end is not None:
                pos = c.end
            down = c.down
        return pos, down

    def lift(self, at: tuple[int, int]) -> bytes:
        """A command that raises the tool (and leaves it at `at`)."""
        if self.dialect == "hpgl":
            return b"PU;" + self.eol
        return b"M%d,%d" % at + ETX

    def move(self, to: tuple[int, int]) -> bytes:
        """A tool-up move to `to`."""
        if self.dialect == "hpgl":
            return b"PU%d,%d;" % to + self.eol
        return b"M%d,%d" % to + ETX

    def cuts_between(self, lo: int, hi: int) -> int:
        return sum(1 for c in self.commands[lo:hi] if c.kind == "cut")


def _hpgl(data: bytes) -> ParsedJob:
    commands, down, offset, eol = [], False, 0, b""
    for m in _HPGL.finditer(data):
        raw = m.group(0)
        body = raw.rstrip(b"\r\n").rstrip(b";").strip()
        if raw.endswith(b"\n"):
            eol = raw[raw.index(b";") + 1 :]
        op = body[:2].upper()
        nums = [int(v) for v in _NUMS.findall(body[2:])]
        end = None
        if op in (b"PU", b"PD"):
            down = op == b"PD"
            if len(nums) >= 2:
                end = (nums[-2], nums[-1])
            kind = "cut" if down and end else "move"
        elif op in (b"IN", b"SP", b"VS", b"FS"):
            kind = "setup"
            if op == b"IN":
                down = False
        else:
            kind = "other"
        commands.append(Command(raw, offset, kind, end, down))
        offset += len(raw)
    if offset != len(data) and data[offset:].strip():
        raise ValueError(f"the job does not end on a command boundary (byte {offset}): not HP-GL?")
    return ParsedJob("hpgl", tuple(commands), eol)


def _gpgl(data: bytes) -> ParsedJob:
    commands, offset = [], 0
    for raw in data.split(ETX)[:-1]:
        raw = raw + ETX
        body = raw[:-1]
        op = body[:1]
        end, kind, down = None, "setup", False
        if op in (b"M", b"D") and body[1:2].isdigit():
            a, b = (int(v) for v in body[1:].split(b","))
            end, down = (a, b), op == b"D"
            kind = "cut" if down else "move"
        commands.append(Command(raw, offset, kind, end, down))
        offset += len(raw)
    if not data.endswith(ETX):
        raise ValueError("a GPGL job must end with ETX")
    return ParsedJob("gpgl", tuple(commands), b"")


def parse_job(data: bytes) -> ParsedJob:
    """Split a job file (HP-GL or GPGL, told apart by GPGL's ETX terminators) into commands."""
    if not data:
        raise ValueError("the job file is empty")
    return _gpgl(data) if ETX in data else _hpgl(data)


def blocks(job: ParsedJob, first: int, limit: int) -> list[tuple[int, int]]:
    """Runs of whole commands from `first`, each at most `limit` bytes (a longer command alone)."""
    out, lo, size = [], first, 0
    for i in range(first, len(job.commands)):
        n = len(job.commands[i].data)
        if size and size + n > limit:
            out.append((lo, i))
            lo, size = i, 0
        size += n
    if lo < len(job.commands):
        out.append((lo, len(job.commands)))
    return out
