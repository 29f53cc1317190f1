"""keys.installed_version reads a package's version as importlib.metadata.version does, so
the node cache keys written before it came are the keys after."""

from __future__ import annotations

from importlib.metadata import distributions, version

from papercut_compiler.keys import SHAPING_PACKAGES, installed_version, versions


def test_every_installed_distribution_reads_the_same() -> None:
    names = sorted({d.metadata["Name"] for d in distributions() if d.metadata["Name"]})
    assert len(names) > 10
    for name in names:
        assert installed_version(name) == version(name), name


def test_versions_name_every_shaping_package_in_order() -> None:
    assert list(versions())[1:-1] == list(SHAPING_PACKAGES)
