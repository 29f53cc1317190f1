"""The serial link: opening a port (device path or pyserial URL) with clear errors, and the
HP-GL device-control queries ESC.B (free buffer bytes) and ESC.L (buffer size), each answered
with a decimal number and CR (HP 7470A manual, device-control instructions)."""

from __future__ import annotations

import errno
import time

FLOWS = ("xonxoff", "rtscts", "escb", "none")


class SendError(Exception):
    """A send that cannot go on; the message says why and where; the journal is kept."""

    exit_code = 2


class PortError(SendError):
    exit_code = 4


class LineLost(PortError):
    """The port failed under a query (the cable was pulled, the device switched off)."""


class StallError(SendError):
    exit_code = 5


class Interrupted(SendError):
    exit_code = 130


def open_port(port: str, baud: int, flow: str, timeout: float):
    """A pyserial port for a device path or URL (socket://, loop://, rfc2217://)."""
    import serial

    kwargs = dict(
        baudrate=baud,
        timeout=timeout,
        write_timeout=timeout,
        xonxoff=flow == "xonxoff",
        rtscts=flow == "rtscts",
    )
    if "://" not in port:
        kwargs["exclusive"] = True
    try:
        return serial.serial_for_url(port, **kwargs)
    except (serial.SerialException, OSError, ValueError) as e:
        err = getattr(e, "errno", None)
        text = str(e)
        if (
            err == errno.ENOENT
            or "No such file" in text
            or "could not open port" in text
            and "[Errno 2]" in text
        ):
            raise PortError(
                f"port {port} does not exist (is the cutter plugged in and switched on?)"
            ) from None
        if err in (errno.EBUSY, errno.EAGAIN) or "busy" in text.lower() or "lock" in text.lower():
            raise PortError(f"port {port} is busy: another program has it open") from None
        if err == errno.EACCES or "Permission denied" in text:
            raise PortError(
                f"no permission to open {port} (add yourself to the 'dialout' group)"
            ) from None
        raise PortError(f"cannot open {port}: {text}") from None


def _read(ser, n: int = 1) -> bytes:
    import serial

    try:
        return ser.read(n)
    except serial.SerialTimeoutException:
        raise
    except Exception as e:  # noqa: BLE001 - SerialException, OSError, termios.error alike
        raise LineLost(str(e)) from None


def _send(ser, data: bytes) -> None:
    import serial

    try:
        ser.reset_input_buffer()
        ser.write(data)
    except serial.SerialTimeoutException:
        raise
    except Exception as e:  # noqa: BLE001 - SerialException, OSError, termios.error alike
        raise LineLost(str(e)) from None


def read_number(ser, timeout: float) -> int | None:
    """A decimal answer terminated by CR, or None when none comes within `timeout` seconds."""
    deadline = time.monotonic() + timeout
    buf = b""
    while time.monotonic() < deadline:
        chunk = _read(ser)
        if not chunk:
            continue
        if chunk in (b"\x11", b"\x13"):  # XON/XOFF noise from the device
            continue
        if chunk == b"\r":
            text = buf.strip().split(b",")[0]
            return int(text) if text.lstrip(b"-").isdigit() else None
        buf += chunk
    return None


def query(ser, request: bytes, timeout: float) -> int | None:
    _send(ser, request)
    return read_number(ser, timeout)


def free_bytes(ser, timeout: float) -> int | None:
    """ESC.B: the free space in the device's buffer, in bytes."""
    return query(ser, b"\x1b.B", timeout)


def buffer_size(ser, timeout: float) -> int | None:
    """ESC.L: the size of the device's buffer when empty, in bytes."""
    return query(ser, b"\x1b.L", timeout)


def position(ser, timeout: float) -> tuple[int, int, bool] | None:
    """HP-GL OA: the tool's actual position and whether it is down (answered when executed)."""
    _send(ser, b"OA;")
    deadline = time.monotonic() + timeout
    buf = b""
    while time.monotonic() < deadline:
        chunk = _read(ser)
        if chunk == b"\r":
            parts = buf.replace(b"\x11", b"").replace(b"\x13", b"").split(b",")
            if len(parts) == 3 and all(p.strip().lstrip(b"-").isdigit() for p in parts):
                x, y, p = (int(v) for v in parts)
                return x, y, bool(p)
            return None
        buf += chunk
    return None
