"""JSON Schemas: generated from the models, and the committed files never drift from them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from mrscore.spec.loader import known_kinds
from mrscore.spec.schema import (
    check_schemas,
    default_schema_dir,
    schema_for,
    schema_path,
    schema_text,
    write_schemas,
)

CORPUS = Path(__file__).parent / "corpus"


@pytest.mark.parametrize("kind", known_kinds())
def test_committed_schema_matches_the_model(kind: str) -> None:
    path = schema_path(default_schema_dir(), kind)
    assert path.is_file(), f"{path} is missing; run: mrscore spec schemas"
    assert path.read_text(encoding="utf-8") == schema_text(kind), (
        f"{path} is out of date with its model; run: mrscore spec schemas"
    )


def test_schema_carries_kind_and_version() -> None:
    schema = schema_for("setup")
    assert schema["x-mrscore-kind"] == "setup"
    assert schema["x-mrscore-spec-version"] == 1
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert "robot_types" in schema["required"]


def test_write_then_check_and_detect_drift(tmp_path: Path) -> None:
    statuses = check_schemas(tmp_path)
    assert {s.state for s in statuses} <= {"missing", "unavailable"}
    written = write_schemas(tmp_path)
    assert any(s.state == "ok" for s in written)
    assert all(s.state in ("ok", "unavailable") for s in check_schemas(tmp_path))
    setup_schema = schema_path(tmp_path, "setup")
    setup_schema.write_text(setup_schema.read_text().replace('"robot_types"', '"robots"', 1))
    drifted = {s.kind: s.state for s in check_schemas(tmp_path)}
    assert drifted["setup"] == "outdated"
    assert json.loads(schema_path(tmp_path, "sweep").read_text())["x-mrscore-kind"] == "sweep"


def test_the_setup_schema_accepts_a_valid_setup_and_rejects_a_typo() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    schema = schema_for("setup")
    data = yaml.safe_load((CORPUS / "v1" / "room.setup.yaml").read_text())
    jsonschema.validate(data, schema)
    data["robot_types"][0]["laser"]["max_rnge_m"] = 30
    with pytest.raises(jsonschema.ValidationError, match="max_rnge_m"):
        jsonschema.validate(data, schema)
