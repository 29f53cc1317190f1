"""A build imports and builds only what it uses: no module the scene does not need (the SVG
writer escapes text without xml.sax, which imports urllib.request and http.client), and what
replaced it gives what it gave."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent

ALLOWED_XML = "[^\t\n\r\x20-\x7e\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]"
"""The characters the SVG writer escapes, as the complement of what XML 1.0 allows and a
terminal will not act on (the form the writer used before)."""


def test_the_svg_writers_pattern_is_the_complement_of_what_xml_allows():
    from papercut_compiler.emit.svg import _NOT_XML

    every = "".join(map(chr, range(0x110000)))
    reference = re.compile(ALLOWED_XML)
    assert [m.start() for m in _NOT_XML.finditer(every)] == [
        m.start() for m in reference.finditer(every)
    ]


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from("&<>;a #x\"'\n\x1b\ufffe\U0001f600"), max_size=40) | st.text(max_size=40))
def test_svg_text_is_escaped_as_saxutils_escapes(text):
    from xml.sax.saxutils import escape

    from papercut_compiler.emit.svg import _NOT_XML, _escape, xml_text
    from papercut_compiler.errors import escape_char

    assert _escape(text) == escape(text)
    assert xml_text(text) == escape(_NOT_XML.sub(lambda m: escape_char(m.group()), text))


LEAN = textwrap.dedent(
    """\
    import sys
    from papercut_compiler.pipeline import compile_scene

    build = compile_scene(sys.argv[1], formats=("pdf", "svg", "hpgl"))
    assert any(name.endswith(".svg") for name in build.files), sorted(build.files)
    unused = ("xml.sax", "urllib.request", "http.client")
    print(sorted(m for m in unused if m in sys.modules))
    """
)


def test_a_build_of_shapes_imports_nothing_it_does_not_use():
    out = subprocess.run(
        [sys.executable, "-c", LEAN, "scenes/figure10/a.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[-2] == "[]"
