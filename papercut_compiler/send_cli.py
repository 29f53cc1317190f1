"""The `papercut send` and `papercut devices` subcommands (registered by cli.py)."""

from __future__ import annotations

import argparse
import sys


def add_arguments(subparsers) -> None:
    """Register `send` and `devices` on an argparse subparsers object (without importing the
    sender: every command builds this parser, and `papercut check` must start fast)."""
    s = subparsers.add_parser(
        "send",
        help="stream a job file (.plt, .gpgl) to a cutter on a serial port",
        description="Stream a job file to a cutter. PORT is a device (/dev/ttyUSB0, COM3) or a "
        "pyserial URL (socket://host:port, loop://). A journal beside the job records what is "
        "done, so --resume continues after a stall, a pulled cable or Ctrl-C.",
    )
    s.add_argument("job", help="the job file written by papercut build")
    s.add_argument("--port", help="serial device or pyserial URL")
    s.add_argument("--baud", type=int, help="line speed (default: the profile's, 9600 for HPGL)")
    s.add_argument("--flow", help="flow control: xonxoff, rtscts, escb or none (default: the profile's)")
    s.add_argument(
        "--timeout", type=float, default=10.0, help="seconds without progress before giving up (10)"
    )
    s.add_argument(
        "--resume", action="store_true", help="continue from the journal of an earlier send"
    )
    s.add_argument(
        "--dry-run",
        nargs="?",
        const="",
        metavar="TRANSCRIPT",
        help="write what would be sent to TRANSCRIPT (default JOB.transcript.txt); open no port",
    )
    s.add_argument(
        "--block", type=int, default=256, help="largest write in bytes, on command boundaries (256)"
    )
    s.add_argument(
        "--buffer", type=int, help="the device's buffer in bytes (default: the profile's)"
    )
    s.add_argument(
        "--profile", help="device profile for the defaults (papercut devices lists them)"
    )
    s.add_argument(
        "--force",
        action="store_true",
        help="send a job that the manifest beside it does not list as its scene's current output",
    )
    s.set_defaults(func=cmd_send)

    d = subparsers.add_parser(
        "devices", help="list the device profiles (a scene picks one with machine: {profile: NAME})"
    )
    d.add_argument("name", nargs="?", help="show every setting of one profile")
    d.set_defaults(func=cmd_devices)


class _Bar:
    """A progress bar on a terminal; a plain line every tenth of the job otherwise."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr  # the stream of now, not of the first import
        self.tty = self.stream.isatty()
        self.last_tenth = -1

    def __call__(self, p) -> None:
        frac = p.bytes_sent / p.bytes_total if p.bytes_total else 1.0
        eta = p.eta
        left = f"{int(eta // 60)}:{int(eta % 60):02d} left" if eta is not None else "--:-- left"
        text = f"{p.bytes_sent:,}/{p.bytes_total:,} bytes, {p.commands_sent}/{p.commands_total} commands, {left}"
        if self.tty:
            filled = int(frac * 30)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {frac:4.0%} {text}  ")
            if p.bytes_sent >= p.bytes_total:
                self.stream.write("\n")
        elif int(frac * 10) > self.last_tenth:
            self.last_tenth = int(frac * 10)
            self.stream.write(f"sent {frac:.0%}: {text}\n")
        self.stream.flush()


def cmd_send(ns: argparse.Namespace) -> int:
    from .errors import escape_controls, quote
    from .send import SendError, send_job
    from .send.link import FLOWS

    if ns.flow is not None and ns.flow not in FLOWS:
        print(f"papercut send: --flow must be one of {', '.join(FLOWS)}, not {quote(ns.flow)}", file=sys.stderr)
        return 2
    dry = None
    if ns.dry_run is not None:
        dry = ns.dry_run or ns.job + ".transcript.txt"
    try:
        result = send_job(
            ns.job,
            ns.port,
            baud=ns.baud,
            flow=ns.flow,
            timeout=ns.timeout,
            resume=ns.resume,
            dry_run=dry,
            block=ns.block,
            buffer=ns.buffer,
            profile=ns.profile,
            progress=None if dry else _Bar(),
            log=lambda m: print(escape_controls(m), file=sys.stderr),
            force=ns.force,
        )
    except SendError as e:
        print(f"papercut send: error: {escape_controls(str(e))}", file=sys.stderr)
        return e.exit_code
    if not dry:
        print(
            f"sent {result.commands} commands ({result.bytes_total:,} bytes) in {result.seconds:.1f} s"
        )
    return 0


def cmd_devices(ns: argparse.Namespace) -> int:
    from .devices.profile import describe_profiles, load_profile
    from .errors import escape_controls

    if ns.name:
        try:
            p = load_profile(ns.name)
        except KeyError as e:
            print(f"papercut devices: error: {escape_controls(str(e.args[0]))}", file=sys.stderr)
            return 2
        for key, value in vars(p).items():
            if key != "source":
                print(f"{key:<22} {value!r}")
        return 0
    print(f"{'profile':<16} {'format':<6} {'units':<8} {'cut area':<18} description")
    for line in describe_profiles():
        print(line)
    print("\nA scene names one:  machine: {profile: roland-camm1, speed: 20, passes: 2}")
    return 0
