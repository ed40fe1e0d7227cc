"""The generated key reference of docs/formats.md is up to date with the schema."""
from __future__ import annotations

import json
from pathlib import Path

from grmtool.schema import docgen
from grmtool.schema import mechanism_json_schema

FORMATS = Path(__file__).resolve().parents[2] / "docs" / "formats.md"


def test_generated_key_reference_is_up_to_date():
    text = FORMATS.read_text(encoding="utf-8")
    _, rest = text.split(docgen.BEGIN, 1)
    section, _ = rest.split(docgen.END, 1)
    assert section.strip() == docgen.reference().strip(), (
        "docs/formats.md is stale: run `python -m grmtool.schema.docgen --write`")


def test_json_schema_has_the_sizing_keys():
    defs = json.loads(mechanism_json_schema())["$defs"]
    assert {"module", "face_width", "material", "material_k", "quality", "finish",
            "factors"} <= set(defs["GearSpec"]["properties"])
    assert {"moment", "pair", "life_hours", "static_safety"} <= set(defs["BearingSpec"]["properties"])
    assert {"peak_torque", "continuous_torque", "max_speed", "max_power"} <= set(
        defs["ActuatorSpec"]["properties"])
    assert "SizingSpec" in defs and "MaterialSpec" in defs
