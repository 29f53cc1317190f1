"""The scene reader's count of lines (source.last_line) against the lines the CLI prints
(errors.split_lines), and positions at the end of a file without a last newline."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.errors import split_lines
from papercut_compiler.source import last_line, read_yaml


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.text(alphabet="ab \r\n", max_size=30))
def test_last_line_counts_as_split_lines_does(text):
    lines = split_lines(text)
    assert last_line(text) == ((len(lines), len(lines[-1])) if lines else (0, 0))


def test_a_node_marked_past_the_end_of_a_file_is_at_the_end_of_its_last_line():
    # libyaml marks the empty document of a file ending in '---' on the line after it
    for text, line in (("---", 1), ("# c\n---", 2), ("# c\r\n---", 2), ("# c\r---", 2)):
        _, positions = read_yaml(text, "s.yaml")
        at = positions.lookup(())
        assert (at.line, at.col) == (line, 4), text


def test_the_characters_refused_are_yaml_s_non_printable_ones_and_the_other_line_breaks():
    # YAML 1.1 allows tab, LF, CR, printable ASCII, NEL and U+00A0 to U+D7FF, U+E000 to
    # U+FFFD, and the planes above; the reader refuses NEL, U+2028 and U+2029 as well. The
    # pattern names what is refused (quick to compile); it must be exactly the complement.
    from papercut_compiler.source import _NOT_ALLOWED

    allowed = [(0x09, 0x0A), (0x0D, 0x0D), (0x20, 0x7E), (0xA0, 0x2027), (0x202A, 0xD7FF),
               (0xE000, 0xFFFD), (0x10000, 0x10FFFF)]
    everything = "".join(chr(i) for i in range(0x110000))
    refused = {m.start() for m in _NOT_ALLOWED.finditer(everything)}
    expected = set(range(0x110000)).difference(*(range(lo, hi + 1) for lo, hi in allowed))
    assert refused == expected
