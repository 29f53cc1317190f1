"""The checked-in JSON Schema is the one the models generate, and editors can use it."""

from __future__ import annotations

import json

from conftest import ROOT, SCENES, run_cli

from papercut_compiler.schema.scene import json_schema

SCHEMA_FILE = ROOT / "schemas" / "scene.schema.json"


def test_checked_in_schema_is_current():
    # as a user makes it: `papercut schema` in a fresh process (a test process has built some
    # node models on their own already, and pydantic then lays out $defs differently)
    result = run_cli("schema")
    assert result.returncode == 0, result.stderr
    assert SCHEMA_FILE.read_text() == result.stdout, "stale: run `papercut schema -o schemas/scene.schema.json`"


def test_schema_in_process_is_the_same_language():
    fresh = json.loads(SCHEMA_FILE.read_text())
    here = json_schema()
    assert set(here["$defs"]) == set(fresh["$defs"])
    for name, model in fresh["$defs"].items():
        if "properties" in model:
            assert set(here["$defs"][name]["properties"]) == set(model["properties"]), name


def test_schema_dialect_is_2020_12():
    assert json.loads(SCHEMA_FILE.read_text())["$schema"] == "https://json-schema.org/draft/2020-12/schema"


def _unions(node):
    if isinstance(node, dict):
        if "oneOf" in node and "discriminator" in node:
            yield node
        for v in node.values():
            yield from _unions(v)
    elif isinstance(node, list):
        for v in node:
            yield from _unions(v)


def test_every_union_branch_has_a_const_kind():
    schema = json.loads(SCHEMA_FILE.read_text())
    defs = schema["$defs"]
    unions = list(_unions(schema))
    assert unions
    for union in unions:
        for branch in union["oneOf"]:
            model = defs[branch["$ref"].split("/")[-1]]
            assert "const" in model["properties"]["kind"], model["title"]
            assert model.get("additionalProperties") is False


def test_scenes_start_with_the_modeline():
    scenes = sorted(SCENES.rglob("*.yaml"))
    assert scenes
    for scene in scenes:
        first = scene.read_text().splitlines()[0]
        assert first.startswith("# yaml-language-server: $schema="), scene
        target = (scene.parent / first.split("$schema=", 1)[1]).resolve()
        assert target == SCHEMA_FILE.resolve(), scene
