"""The oracle: what the CLI may print and do for any scene, good or bad.

Accepted output, line by line, and nothing else: `PATH:LINE:COL: error|warning|note: MESSAGE`
with LINE:COL inside the file, optionally followed by the source line and a caret (each
indented by 4 spaces) and by `    note: ...` lines; a count line (`2 errors, 1 warning`);
`PATH: ok` (check); `[i/n] PATH: built -> ...` or `failed` (build). No control characters.
A traceback, PyYAML's multi-line text or any other line is a problem. Exit codes 0, 1, 2 only.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

REFUSAL_SECONDS = 1.0  # a scene error is answered within this, start-up aside
REFUSAL_MB = 500.0

TALLY = re.compile(
    r"^papercut: (nothing to do|\d+ (built|up to date|out of date|failed)(, \d+ (built|up to date|out of date|failed))*)"
    r"(; \d+ errors?, \d+ warnings?, \d+ notes?( \(the \d+ up to date not rechecked\))?)?$"
)  # the closing line of a build (no counts when nothing was built or said)
COUNTS = re.compile(r"^\d+ (error|warning|note)s?(, \d+ (error|warning|note)s?)*$")
MORE = re.compile(r"^\.\.\. and \d+ more \(the report lists every one\)$")
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f\x85\u2028\u2029]")
INTERNAL = "papercut: internal error"
CARET = re.compile(r"^    [ \t]*\^$")
SHOWN_LINE = 120  # the CLI shows a longer source line as a window round the caret
ESCAPED = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029]")  # what the CLI escapes in an echo


def _shifted(line: str) -> bool:
    """Whether the CLI echoes this source line other than verbatim (a window of a long line,
    control characters escaped), or puts its caret other than one space a character (tabs
    and wide characters keep their width, combining marks take none)."""
    import unicodedata

    return (
        len(line) > SHOWN_LINE
        or ESCAPED.search(line) is not None
        or any(ch == "\t" or unicodedata.east_asian_width(ch) in "WF" or unicodedata.combining(ch) for ch in line)
    )


@dataclass(frozen=True)
class Problem:
    """One thing the oracle rejects: a category (counted in reports) and a detail."""

    category: str
    detail: str
    example: str = ""  # the offending text, for the reader (not part of the signature)

    def signature(self) -> str:
        """The problem without its numbers and quoted text: what groups cases by cause."""
        detail = re.sub(r"[0-9]+", "N", self.detail)
        if self.category == "multiline":
            detail = detail[:60]
        elif self.category != "internal":
            detail = re.sub(r"'.*'|\".*\"", "'...'", detail)
        return f"{self.category}: {detail}"[:160]


def _split(text: str) -> list[str]:
    """Lines as an editor counts them: CR LF, CR or LF end one (not U+000C, U+0085 or U+2028,
    which str.splitlines also splits at, and which a scene may not contain)."""
    lines = re.split(r"\r\n|\r|\n", text)
    return lines[:-1] if lines and lines[-1] == "" else lines


def source_lines(data: bytes) -> list[str] | None:
    """The file's lines as the CLI reads them to echo a source line."""
    try:
        return _split(data.decode("utf-8"))
    except UnicodeDecodeError:
        return None


def _bounds(data: bytes) -> tuple[list[str], int]:
    """Lines of the file, and the most lines any line break an editor or YAML counts gives."""
    text = data.decode("utf-8", "replace")
    lines = _split(text) or [""]
    return lines, max(len(lines), len(text.splitlines()), text.count("\n") + 1)


def _traceback_summary(lines: list[str]) -> str:
    """'ExcType in file.py:function' from a traceback: the innermost project frame."""
    where = ""
    exc = ""
    for i, line in enumerate(lines):
        m = re.match(r'\s*File "([^"]+)", line \d+, in (\S+)', line)
        if m and "papercut_compiler" in m.group(1):
            where = f"{m.group(1).split('papercut_compiler/')[-1]}:{m.group(2)}"
        m2 = re.match(r"^([A-Za-z_][\w.]*(Error|Exception|Exit|Interrupt|Warning)\w*)(:|$)", line)
        if m2 and i > 0:
            exc = m2.group(1)
    return f"{exc or 'traceback'} in {where or '?'}"


def judge_lines(lines: list[str], path: str, data: bytes, command: str) -> list[Problem]:
    """Problems in the printed lines of one scene's run (`command`: check or build)."""
    problems: list[Problem] = []
    echo = source_lines(data)
    file_lines, most = _bounds(data)
    head = re.compile(
        r"^" + re.escape(path) + r":(\d+):(\d+): (error|warning|note): (.*)$"
    )
    any_diag = re.compile(r"^(.+?):(\d+):(\d+): (error|warning|note): ")
    build_line = re.compile(r"^\[\d+/\d+\] " + re.escape(path) + r": (built -> .*|failed|up to date)$")
    i = 0
    after_head = False  # the line before was a diagnostic's first line, with no source line after it
    if any(INTERNAL in line for line in lines) or any(line.startswith("Traceback") for line in lines):
        problems.append(Problem("internal", _traceback_summary(lines)))
        return problems
    if any("MemoryError" in line for line in lines):
        problems.append(Problem("memory", "MemoryError printed"))
    while i < len(lines):
        line = lines[i]
        if CONTROL.search(line):
            where = "an echoed source line" if line.startswith("    ") else "a message"
            problems.append(Problem("control", f"raw control character in {where}: {line[:80]!r}"))
        m = head.match(line)
        if m:
            ln, col = int(m.group(1)), int(m.group(2))
            if not (1 <= ln <= most) or col < 1:
                problems.append(Problem("positionless", f"position {ln}:{col} outside the file"))
            elif ln <= len(file_lines) and col > len(file_lines[ln - 1]) + 2:
                problems.append(Problem("positionless", f"column {col} beyond line {ln}"))
            i += 1
            after_head = True
            if i < len(lines) and echo is not None and 0 < ln <= len(echo) and lines[i] == "    " + echo[ln - 1]:
                i += 1
                after_head = False
                caret = "    " + " " * (col - 1) + "^"
                if i < len(lines) and (lines[i] == caret or (_shifted(echo[ln - 1]) and CARET.match(lines[i]))):
                    i += 1
                else:
                    got = lines[i] if i < len(lines) else "<end>"
                    problems.append(Problem("multiline", f"no caret at column {col}: {got[:80]!r}"))
            elif (
                i + 1 < len(lines)
                and echo is not None
                and 0 < ln <= len(echo)
                and _shifted(echo[ln - 1])
                and lines[i].startswith("    ")
                and CARET.match(lines[i + 1])
            ):
                i += 2  # a long line shown as a window, or control characters escaped
                after_head = False
            while i < len(lines) and lines[i].startswith("    note: "):
                i += 1
                after_head = False
            continue
        was_after_head, after_head = after_head, False
        if COUNTS.match(line) or MORE.match(line) or line == f"{path}: ok":
            i += 1
            continue
        if command == "build" and (build_line.match(line) or TALLY.match(line)):
            i += 1
            continue
        if any_diag.match(line):
            problems.append(Problem("wrong file", f"diagnostic about another file: {line[:100]!r}"))
        elif line.startswith("papercut:"):
            problems.append(Problem("positionless", line[:100]))
        elif any(p.category == "multiline" for p in problems):
            pass  # one is enough: what follows a broken line is usually more of it
        elif was_after_head and not line.startswith('  in "<unicode string>"'):
            problems.append(Problem("multiline", "a message goes on over several lines", line[:100]))
        else:
            problems.append(Problem("multiline", f"unexpected line: {line[:100]!r}"))
        i += 1
    return problems


def judge_code(code: int, timed_out: bool, lines: list[str] = ()) -> list[Problem]:
    """Problems in how the process ended (an exit 3 that printed its traceback is reported
    from the traceback by judge_lines)."""
    if timed_out:
        return [Problem("hang", "killed at the time limit")]
    if code < 0:
        return [Problem("crash", f"killed by signal {-code}")]
    if code == 3:
        return [] if any(INTERNAL in line for line in lines) else [Problem("internal", "exit 3")]
    if code not in (0, 1, 2):
        return [Problem("exit", f"exit {code}")]
    return []


def judge_refusal(code: int, seconds: float, rss_mb: float) -> list[Problem]:
    """A scene error must be answered fast and small."""
    if code != 2:
        return []
    out = []
    if seconds > REFUSAL_SECONDS:
        out.append(Problem("slow refusal", f"{seconds:.2f} s beyond start-up"))
    if rss_mb > REFUSAL_MB:
        out.append(Problem("large refusal", f"{rss_mb:.0f} MB peak"))
    return out


def has_error(lines: list[str], path: str) -> bool:
    prefix = path + ":"
    return any(line.startswith(prefix) and ": error: " in line for line in lines)
