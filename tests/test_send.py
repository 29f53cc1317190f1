"""`papercut send` end to end against a simulated cutter on a pty: flow control, faults, resume."""

from __future__ import annotations

import os
import signal
import threading
from collections import Counter

import pytest
import serial
from shapely.geometry import Point, box
from test_send_cutter import XOFF, XON, SimCutter, segments

from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job
from papercut_compiler.emit import gpgl as gpgl_emit
from papercut_compiler.emit import hpgl as hpgl_emit
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region
from papercut_compiler.send import Interrupted, PortError, SendError, StallError, send_job
from papercut_compiler.send.journal import Journal


def design():
    paper = box(5, 5, 195, 145)
    for i in range(9):
        for j in range(6):
            paper = paper.difference(Point(20 + 20 * i, 20 + 21 * j).buffer(6, quad_segs=4))
    return as_region(paper)


@pytest.fixture(scope="module")
def hpgl_bytes():
    r = design()
    m = Machine()
    return hpgl_emit.emit(Job("t", r, plan_cuts(r, (200, 150), m), (200, 150), m))


@pytest.fixture
def job(tmp_path, hpgl_bytes):
    path = tmp_path / "job.plt"
    path.write_bytes(hpgl_bytes)
    return path


def lost_and_repeated(paper, job_bytes):
    want, got = segments(job_bytes), Counter(paper)
    return sum((want - got).values()), sum((got - want).values())


def run(sim, job, **kw):
    try:
        return send_job(
            job,
            sim.port,
            baud=460800,
            timeout=kw.pop("timeout", 15),  # bounds a deadlock; a loaded machine can pause for seconds
            block=kw.pop("block", 64),
            buffer=sim.capacity,
            **kw,
        )
    finally:
        sim.finished()


@pytest.mark.parametrize("flow", ["xonxoff", "escb"])
def test_whole_job_arrives_exactly(job, hpgl_bytes, flow):
    sim = SimCutter(flow=flow, buffer=512)
    seen = []
    try:
        result = run(sim, job, flow=flow, progress=seen.append)
    finally:
        sim.close()
    assert lost_and_repeated(sim.paper, hpgl_bytes) == (0, 0)
    assert sim.dropped == 0 and sim.errors == []
    assert len(hpgl_bytes) > 4 * sim.capacity  # flow control really had to work
    assert seen[-1].bytes_sent == seen[-1].bytes_total == len(hpgl_bytes)
    assert [p.bytes_sent for p in seen] == sorted(p.bytes_sent for p in seen)
    assert result.repeated_cuts == 0
    assert Journal.load(job).finished


def test_without_flow_control_a_small_buffer_overflows(job, hpgl_bytes):
    sim = SimCutter(flow="none", buffer=128, delay=0.002)
    try:
        run(sim, job, flow="none")
    finally:
        sim.close()
    assert sim.dropped > 0
    assert lost_and_repeated(sim.paper, hpgl_bytes)[0] > 0


def test_xonxoff_cable_pulled_then_resume_loses_no_cut(job, hpgl_bytes):
    paper: list = []
    sim = SimCutter(flow="xonxoff", buffer=512, disappear_after=len(hpgl_bytes) // 2, paper=paper)
    # Usually the write fails at once (the port went away); a writer held by XOFF when the
    # cable goes may instead time out (it stopped accepting data). Either names the command.
    with pytest.raises((PortError, StallError), match=r"at command \d+ of \d+"):
        run(sim, job, flow="xonxoff")
    sim.close()
    journal = Journal.load(job)
    assert 0 < journal.done < journal.sent < journal.commands
    lost, _ = lost_and_repeated(paper, hpgl_bytes)
    assert lost > 0
    again = SimCutter(flow="xonxoff", buffer=512, paper=paper, start=sim.pos)
    try:
        result = run(again, job, flow="xonxoff", resume=True)
    finally:
        again.close()
    lost, repeated = lost_and_repeated(paper, hpgl_bytes)
    assert lost == 0
    assert result.repeated_cuts > 0
    assert f"repeating {result.repeated_cuts} cut" in result.messages[0]
    assert repeated > 0  # it backed up: some segments were cut twice, as it said it might


def test_escb_cable_pulled_then_resume_repeats_none(job, hpgl_bytes):
    paper: list = []
    sim = SimCutter(flow="escb", buffer=512, disappear_after=len(hpgl_bytes) // 2, paper=paper)
    with pytest.raises((PortError, StallError), match=r"at command \d+ of \d+"):
        run(sim, job, flow="escb")
    sim.close()
    again = SimCutter(flow="escb", buffer=512, paper=paper, start=sim.pos, start_down=sim.down)
    try:
        result = run(again, job, flow="escb", resume=True)
    finally:
        again.close()
    assert lost_and_repeated(paper, hpgl_bytes) == (0, 0)
    assert result.repeated_cuts == 0 and "repeating 0 cuts" in result.messages[0]


@pytest.mark.parametrize(
    "flow, message",
    [("xonxoff", "stopped accepting data at command"), ("escb", "buffer stayed full")],
)
def test_stall_is_reported_with_the_command_and_resumes(job, hpgl_bytes, flow, message):
    paper: list = []
    sim = SimCutter(flow=flow, buffer=512, stall_after=120, paper=paper)
    # the stall is the simulator's (it stops taking data); 3 s, not 1, so that a loaded
    # machine's slow simulator thread is not taken for a cutter that stopped answering ESC.B
    with pytest.raises(StallError, match=message) as err:
        run(sim, job, flow=flow, timeout=3)
    sim.close()
    assert err.value.exit_code != 0
    assert Journal.load(job).done <= 120
    again = SimCutter(flow=flow, buffer=512, paper=paper, start=sim.pos)
    try:
        run(again, job, flow=flow, resume=True)
    finally:
        again.close()
    assert lost_and_repeated(paper, hpgl_bytes)[0] == 0


def test_ctrl_c_lifts_the_tool_and_resume_finishes(job, hpgl_bytes):
    paper: list = []
    sim = SimCutter(flow="xonxoff", buffer=512, delay=0.002, paper=paper)
    pressed = []

    def ctrl_c_midway(p):  # a real SIGINT, at a point of the job, not of the clock
        if p.commands_sent > 100 and not pressed:
            pressed.append(p.commands_sent)
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(Interrupted, match="the tool is lifted") as err:
        run(sim, job, flow="xonxoff", progress=ctrl_c_midway)
    sim.close()
    assert err.value.exit_code == 130
    assert sim.down is False  # the last thing the cutter did was lift the tool
    again = SimCutter(flow="xonxoff", buffer=512, paper=paper, start=sim.pos)
    try:
        run(again, job, flow="xonxoff", resume=True)
    finally:
        again.close()
    assert lost_and_repeated(paper, hpgl_bytes)[0] == 0


def test_gpgl_job_over_xonxoff(tmp_path):
    r = design()
    m = Machine(profile="silhouette-gpgl")
    data = gpgl_emit.emit(Job("t", r, plan_cuts(r, (200, 150), m), (200, 150), m))
    path = tmp_path / "job.gpgl"
    path.write_bytes(data)
    sim = SimCutter(dialect="gpgl", flow="xonxoff", buffer=512)
    try:
        run(sim, path, flow="xonxoff")
    finally:
        sim.close()
    assert lost_and_repeated(sim.paper, data) == (0, 0)
    assert sim.dropped == 0


def test_missing_and_busy_ports(job):
    with pytest.raises(PortError, match="does not exist"):
        send_job(job, "/dev/ttyPAPERCUT-none", timeout=1)
    sim = SimCutter()
    holder = serial.Serial(sim.port, exclusive=True)
    try:
        with pytest.raises(PortError, match="busy"):
            send_job(job, sim.port, timeout=1)
    finally:
        holder.close()
        sim.close()


def test_dry_run_transcript_and_loop_url(job, hpgl_bytes, tmp_path):
    out = tmp_path / "transcript.txt"
    send_job(job, None, dry_run=out, block=64)
    text = out.read_text()
    lines = [ln for ln in text.splitlines() if ln.startswith("  ")]
    assert len(lines) == hpgl_bytes.count(b";")
    assert "block 1: commands 1.." in text
    result = send_job(job, "loop://", baud=460800, flow="none", timeout=1)
    assert result.bytes_total == len(hpgl_bytes)


def test_resume_refuses_a_changed_job(job, hpgl_bytes):
    send_job(job, "loop://", baud=460800, flow="none", timeout=1)
    journal = Journal.load(job)
    journal.done = 3
    journal.save(job)
    job.write_bytes(hpgl_bytes + b"PU0,0;")
    with pytest.raises(SendError, match="changed since it was sent"):
        send_job(job, "loop://", baud=460800, flow="none", resume=True)


def test_cli_send_and_devices(job, tmp_path, capsys):
    from papercut_compiler.cli import main

    assert main(["devices"]) == 0
    out = capsys.readouterr().out
    assert "generic-hpgl" in out and "silhouette-gpgl" in out and "40/mm" in out
    assert main(["devices", "roland-cam1"]) == 2
    assert "did you mean 'roland-camm1'" in capsys.readouterr().err
    assert main(["send", str(job), "--dry-run"]) == 0
    assert (tmp_path / "job.plt.transcript.txt").exists()
    code = main(["send", str(job), "--port", "/dev/ttyPAPERCUT-none", "--timeout", "1"])
    assert code == PortError.exit_code
    assert "does not exist" in capsys.readouterr().err
    assert main(["send", str(job), "--port", "loop://", "--baud", "460800", "--flow", "none"]) == 0
    captured = capsys.readouterr()
    from papercut_compiler.send.commands import parse_job

    n = len(parse_job(job.read_bytes()).commands)
    assert f"sent {n} commands" in captured.out and "sent 100%" in captured.err


def test_resume_after_a_complete_send_says_so(job):
    send_job(job, "loop://", baud=460800, flow="none", timeout=1)
    with pytest.raises(SendError, match="nothing to resume"):
        send_job(job, "loop://", baud=460800, flow="none", resume=True)
    job.with_name("job.plt.journal.json").unlink()
    with pytest.raises(SendError, match="no journal"):
        send_job(job, "loop://", resume=True)


@pytest.mark.parametrize(
    "text",
    ["[1, 2]", '{"x": 1}', '{"job": "a", "sha256": "x", "commands": "3"}', '{"job": "a", "sha256": "x", "commands": -1}', "{", "\xff"],
)
def test_a_journal_that_is_not_one_is_refused_on_resume_and_replaced_otherwise(job, text):
    """A journal file edited into another shape was a TypeError (a traceback): --resume now
    refuses it in one line, and a fresh send replaces it."""
    journal = job.with_name("job.plt.journal.json")
    journal.write_text(text, encoding="latin-1")
    with pytest.raises(SendError, match="cannot resume: the journal job.plt.journal.json cannot be read"):
        send_job(job, "loop://", baud=460800, flow="none", resume=True)
    send_job(job, "loop://", baud=460800, flow="none", timeout=1)
    assert Journal.load(job).finished


def test_refuses_what_it_cannot_send(tmp_path, job):
    dxf = tmp_path / "t.dxf"
    dxf.write_text("0\nEOF\n")
    with pytest.raises(SendError, match="laser software reads SVG and DXF"):
        send_job(dxf, "loop://")
    big = tmp_path / "big.plt"
    big.write_bytes(b"IN;PD" + b",".join(b"%d,%d" % (i, i) for i in range(200)) + b";")
    with pytest.raises(SendError, match="more than the device's 512-byte buffer"):
        send_job(big, "loop://", buffer=512)


def test_networked_cutter_over_socket_url(job, hpgl_bytes):
    import socket

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    got = bytearray()

    def serve():
        conn, _ = server.accept()
        with conn:
            while chunk := conn.recv(4096):
                got.extend(chunk)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    port = server.getsockname()[1]
    send_job(job, f"socket://127.0.0.1:{port}", baud=460800, flow="none", timeout=2)
    t.join(120)  # the sender closed the connection: the reader ends once it has read it all
    server.close()
    assert not t.is_alive() and bytes(got) == hpgl_bytes


def test_cli_echoes_what_the_user_typed_escaped(job, capsys):
    """A port, a flow or a profile name with a control character (an escape sequence that would
    recolour or clear the terminal) is printed escaped, on one line."""
    from papercut_compiler.cli import main

    assert main(["send", str(job), "--flow", "x\x1b[2Jon"]) == 2
    err = capsys.readouterr().err
    assert "\x1b" not in err and "\\x1b" in err and err.count("\n") == 1
    code = main(["send", str(job), "--port", "/dev/ttyPC\x1b[31m-none", "--timeout", "1"])
    assert code == PortError.exit_code
    err = capsys.readouterr().err
    assert "\x1b" not in err and "\\x1b" in err and "does not exist" in err
    assert main(["devices", "roland\x07"]) == 2
    err = capsys.readouterr().err
    assert "\x07" not in err and "\\x07" in err


def _stopped(ser: serial.Serial, master: int) -> bool:
    """Whether the port's output is held (by an XOFF): a byte written does not come out."""
    import select

    try:
        if os.write(ser.fd, b"x") == 0:
            return True
    except BlockingIOError:
        return True
    if select.select([master], [], [], 5)[0]:
        os.read(master, 64)
        return False
    return True


def _until(held: bool, ser: serial.Serial, master: int) -> bool:
    """Wait for the port's output to be held or let go (the line discipline takes an XON or
    XOFF in a moment of its own); False if it is not within a minute."""
    import time

    deadline = time.monotonic() + 60
    while _stopped(ser, master) != held:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


def test_draining_the_port_keeps_an_xon_that_has_just_come():
    """The cutter's XON, arrived but not yet taken in by the line discipline, survives the
    sender's look at its queue. (Session._drain flushed the port's input to drop the
    device's chatter; the flush dropped such an XON too, about one time in three on a pty
    under load, and the port stayed stopped until the send failed: 'the cutter stopped
    accepting data', seen in test_whole_job_arrives_exactly[xonxoff] on a loaded machine.)"""
    from papercut_compiler.send.session import Session

    for _ in range(20):
        master, slave = os.openpty()
        ser = serial.Serial(os.ttyname(slave), 460800, xonxoff=True, timeout=0, write_timeout=1)
        os.close(slave)
        try:
            os.write(master, XOFF)
            assert _until(True, ser, master), "the XOFF did not hold the port"
            session = Session(ser, None, None, None, "xonxoff", 1.0, 256, 64, None, print)
            os.write(master, XON + b"chatter")
            session._drain(0)
            assert _until(False, ser, master), "the XON was lost: the port stays stopped"
        finally:
            ser.close()
            os.close(master)


@pytest.mark.parametrize(
    "answers, message",
    [([0, None], "buffer stayed full for 3 s"), ([None, None], "stopped answering ESC.B")],
)
def test_a_full_buffer_is_told_from_a_cutter_that_stopped_answering(monkeypatch, answers, message):
    """Under ESC.B, a cutter that answered within the timeout that its buffer is full, and
    then left the last question unanswered, has a buffer that stayed full: the message went
    by the last answer only, and a simulator slowed by a loaded machine was taken for a
    cutter that stopped answering (test_stall_is_reported_with_the_command_and_resumes).
    The clock is the test's: each question takes a second and a half of it."""
    from types import SimpleNamespace

    from papercut_compiler.send import session as session_module
    from papercut_compiler.send.session import Session

    clock = [0.0]
    asked = iter(answers)

    def free_bytes(ser, timeout):
        clock[0] += 1.5
        return next(asked)

    fake_time = SimpleNamespace(monotonic=lambda: clock[0], sleep=lambda seconds: None)
    monkeypatch.setattr(session_module, "time", fake_time)
    monkeypatch.setattr(session_module, "free_bytes", free_bytes)
    job = SimpleNamespace(commands=[None] * 10)
    s = Session(SimpleNamespace(baudrate=9600), job, None, None, "escb", 3, 512, 64, None, print)
    with pytest.raises(StallError, match=message):
        s._wait_free(100, 4)
