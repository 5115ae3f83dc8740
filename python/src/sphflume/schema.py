"""The JSON Schemas of the wire messages, shipped inside the package (copies of the repository's `schemas/`, which
the Rust types generate; a test checks the copies are byte for byte the same), and validation against them."""

from __future__ import annotations

import functools
import json
from importlib import resources
from typing import Any

import jsonschema


def schema_text(name: str) -> str:
    """The committed schema text of a message by schema name, e.g. `sphflume.status.v1` or `scene`."""
    return resources.files(__package__).joinpath("schemas", f"{name}.schema.json").read_text(encoding="utf-8")


@functools.cache
def _names() -> tuple[str, ...]:
    d = resources.files(__package__).joinpath("schemas")
    return tuple(sorted(p.name.removesuffix(".schema.json") for p in d.iterdir() if p.name.endswith(".schema.json")))


def schema_names() -> list[str]:
    """Every schema the package ships, by name."""
    return list(_names())


@functools.cache
def _validator(name: str) -> jsonschema.protocols.Validator:
    schema = json.loads(schema_text(name))
    cls = jsonschema.validators.validator_for(schema)
    return cls(schema)


def schema(name: str) -> dict[str, Any]:
    """The schema of a message, parsed."""
    return json.loads(schema_text(name))


def validate(msg: dict[str, Any], name: str | None = None) -> dict[str, Any]:
    """Validate a decoded message against the schema `name`, by default the one its `schema` field names; return
    it. Raises `jsonschema.ValidationError` naming the field that is wrong."""
    if name is None:
        if not isinstance(msg, dict) or not isinstance(msg.get("schema"), str):
            raise jsonschema.ValidationError("a message names its schema in a `schema` field")
        name = msg["schema"]
        if name not in _names():
            raise jsonschema.ValidationError(f"schema {name!r} is not one this package knows ({schema_names()})")
    _validator(name).validate(msg)
    return msg
