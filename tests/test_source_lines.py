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
