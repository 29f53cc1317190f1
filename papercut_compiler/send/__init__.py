"""`papercut send`: stream a job file to a cutter over a serial port, resumably.

Writes are whole commands in blocks. What counts as done depends on what the flow control can
tell: under ESC.B the device says how much of its buffer it has consumed, so the journal knows
exactly; under XON/XOFF (or RTS/CTS, or none) a byte handed to the operating system is not a
byte cut, so the journal stays a device buffer (plus one block) behind what was written.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .commands import ParsedJob, blocks, parse_job
from .journal import Journal
from .link import FLOWS, Interrupted, PortError, SendError, StallError, open_port
from .session import Session

__all__ = [
    "FLOWS",
    "Progress",
    "SendResult",
    "SendError",
    "PortError",
    "StallError",
    "Interrupted",
    "send_job",
]


@dataclass(frozen=True)
class Progress:
    bytes_sent: int
    bytes_total: int
    commands_sent: int
    commands_total: int
    elapsed: float

    @property
    def eta(self) -> float | None:
        """Seconds left at the rate so far, None before any rate is known."""
        if self.bytes_sent <= 0 or self.elapsed <= 0:
            return None
        return (self.bytes_total - self.bytes_sent) * self.elapsed / self.bytes_sent


@dataclass
class SendResult:
    commands: int
    bytes_total: int
    resumed_from: int
    repeated_cuts: int
    seconds: float
    journal: Path
    messages: list[str] = field(default_factory=list)


def _defaults(job: ParsedJob, profile: str | None):
    from ..devices.profile import DEFAULT_FOR_FORMAT, load_profile

    return load_profile(profile or DEFAULT_FOR_FORMAT[job.dialect])


def _transcript(
    path: Path, job: ParsedJob, first: int, limit: int, flow: str, port: str | None
) -> None:
    lines = [
        f"# papercut send --dry-run: {len(job.commands)} commands, {job.size} bytes, flow {flow}, port {port or '-'}"
    ]
    for n, (lo, hi) in enumerate(blocks(job, first, limit), 1):
        size = sum(len(c.data) for c in job.commands[lo:hi])
        lines.append(f"block {n}: commands {lo + 1}..{hi}, {size} bytes")
        lines.extend(
            f"  {i + 1:6d} @{c.start:<8d} {c.data!r}" for i, c in enumerate(job.commands[lo:hi], lo)
        )
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def send_job(
    job_path: str | Path,
    port: str | None = None,
    *,
    baud: int | None = None,
    flow: str | None = None,
    timeout: float = 10.0,
    resume: bool = False,
    dry_run: str | Path | None = None,
    block: int = 256,
    buffer: int | None = None,
    profile: str | None = None,
    progress: Callable[[Progress], None] | None = None,
    log: Callable[[str], None] | None = None,
    force: bool = False,
) -> SendResult:
    """Send the job at `job_path` to `port`; raise SendError (with an exit code) on failure.
    A job that the build's manifest does not list as the current output of its scene is
    refused (exit 2) unless `force`."""
    job_path = Path(job_path)
    try:
        data = job_path.read_bytes()
    except OSError as e:
        raise SendError(f"cannot read the job {job_path}: {e.strerror}") from None
    if job_path.suffix.lower() in (".svg", ".dxf", ".pdf", ".json"):
        raise SendError(
            f"{job_path.name}: send streams HP-GL (.plt) and GPGL (.gpgl) jobs; laser software reads SVG and DXF itself"
        )
    if not force:
        from .manifest import stale_reason

        stale = stale_reason(job_path, data)
        if stale:
            raise SendError(f"{job_path.name}: {stale}; rebuild it, or pass --force to send it anyway")
    try:
        job = parse_job(data)
    except ValueError as e:
        raise SendError(f"{job_path}: {e}") from None
    prof = _defaults(job, profile)
    flow = flow or prof.flow_control
    if flow not in FLOWS:
        raise SendError(f"unknown flow control '{flow}'; use one of {', '.join(FLOWS)}")
    if flow == "escb" and job.dialect != "hpgl":
        raise SendError("ESC.B is HP-GL device control; a GPGL job needs --flow xonxoff or none")
    say = log or (lambda _m: None)
    try:
        old = Journal.load(job_path)
    except ValueError as e:
        if resume:
            name = Journal.path_for(job_path).name
            raise SendError(f"cannot resume: the journal {name} cannot be read ({e}); send the job again without --resume") from None
        old = None  # replaced by a fresh one below
    journal = old if resume else None
    if resume:
        if journal is None:
            raise SendError(
                f"nothing to resume: no journal {Journal.path_for(job_path).name} beside the job"
            )
        if journal.sha256 != Journal.fresh(job_path, data, 0, flow).sha256:
            raise SendError("the job file changed since it was sent; the journal does not fit it")
        if journal.done >= len(job.commands) or journal.finished:
            raise SendError(
                "nothing to resume: the journal says the whole job was sent; send it again without --resume"
            )
    else:
        if old is not None and not old.finished and dry_run is None:
            say(
                f"an unfinished journal ({old.done} of {old.commands} commands done) is replaced: starting over"
            )
        journal = Journal.fresh(job_path, data, len(job.commands), flow)
    first = journal.done
    if dry_run is not None:
        _transcript(Path(dry_run), job, first, block, flow, port)
        say(f"dry run: transcript of {len(job.commands) - first} commands written to {dry_run}")
        return SendResult(len(job.commands), len(data), first, 0, 0.0, Journal.path_for(job_path))
    if port is None:
        raise SendError(
            "no port given: use --port /dev/ttyUSB0 (or socket://host:port) or --dry-run FILE"
        )
    limit = buffer or prof.buffer_bytes
    longest = max(range(len(job.commands)), key=lambda i: len(job.commands[i].data))
    if flow != "none" and limit and len(job.commands[longest].data) > limit:
        raise SendError(
            f"command {longest + 1} is {len(job.commands[longest].data)} bytes, more than the "
            f"device's {limit}-byte buffer: it could never be taken whole"
        )
    ser = open_port(port, baud or prof.baud, flow, timeout)
    stop = threading.Event()
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, lambda *_: stop.set())
    try:
        session = Session(
            ser,
            job,
            journal,
            job_path,
            flow,
            timeout,
            buffer or prof.buffer_bytes,
            block,
            stop,
            say,
        )
        t0 = time.monotonic()
        result = session.run(
            lambda b, c: (
                progress
                and progress(Progress(b, job.size, c, len(job.commands), time.monotonic() - t0))
            )
        )
        return SendResult(
            len(job.commands),
            len(data),
            result[0],
            result[1],
            time.monotonic() - t0,
            Journal.path_for(job_path),
            session.messages,
        )
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        try:
            ser.close()
        except Exception:  # noqa: BLE001 - the port may already be gone; the journal matters
            pass
