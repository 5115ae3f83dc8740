"""The `sphflume` Python package (python/): it installs with `pip install ./python` into a fresh virtual
environment and imports from there; the schemas it ships are the committed ones byte for byte; every property of
every message schema maps to a dataclass field of the same name and type, and back."""

import dataclasses
import json
import pathlib
import subprocess
import sys
import time
import types
import typing

import jsonschema
import pytest

import sphflume
from expect import ROOT, SCHEMAS

CHECK = """
import json, pathlib, sys, importlib.metadata as md
import sphflume
where = pathlib.Path(sphflume.__file__).resolve()
assert where.is_relative_to(pathlib.Path(sys.prefix).resolve()), where
cmd = sphflume.PaddleCmd(0.1, 0.01, 0.0)
assert sphflume.validate(json.loads(cmd.to_json())) and sphflume.decode(json.loads(cmd.to_json())) == cmd
print(json.dumps({"file": str(where), "schemas": sphflume.schema_names(), "requires": md.requires("sphflume")}))
"""


def test_the_package_installs_into_a_fresh_venv_and_imports_from_there(tmp_path):
    t0 = time.monotonic()
    venv = tmp_path / "venv"
    # Without a pip of its own (ensurepip takes longer than the install): this pip installs into it.
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--quiet",
                        "--disable-pip-version-check", str(ROOT / "python")], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    # Run from outside the repository, so nothing can come from the source tree.
    r = subprocess.run([str(py), "-c", CHECK], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert pathlib.Path(got["file"]).is_relative_to(venv.resolve())
    assert got["schemas"] == sorted(p.name.removesuffix(".schema.json") for p in SCHEMAS.glob("*.schema.json"))
    requires = {r.replace("'", '"') for r in got["requires"]}
    assert {"numpy>=1.24", "jsonschema>=4.18"} <= requires
    assert {'eclipse-zenoh<1.11,>=1.10; extra == "bus"', 'mcap>=1.1; extra == "mcap"'} <= requires
    print(f"fresh venv and pip install ./python: {time.monotonic() - t0:.1f} s")


def test_the_shipped_schemas_are_the_committed_ones_byte_for_byte():
    shipped = pathlib.Path(sphflume.__file__).parent / "schemas"
    committed = sorted(p.name for p in SCHEMAS.glob("*.json"))
    assert sorted(p.name for p in shipped.glob("*.json")) == committed
    for name in committed:
        assert (shipped / name).read_bytes() == (SCHEMAS / name).read_bytes(), (
            f"python/src/sphflume/schemas/{name} differs from schemas/{name}: "
            "cp schemas/*.json python/src/sphflume/schemas/ and reinstall (pip install ./python)"
        )


def test_every_message_schema_has_its_dataclass():
    messages = {p.name.removesuffix(".schema.json") for p in SCHEMAS.glob("*.schema.json")} - {"scene"}
    assert set(sphflume.MESSAGES) == messages


def _resolve(node, root):
    while "$ref" in node:
        node = root["$defs"][node["$ref"].rsplit("/", 1)[1]]
    return node


def _nullable(node):
    """(the schema without null, whether null is allowed)."""
    if "anyOf" in node and {"type": "null"} in node["anyOf"] and len(node["anyOf"]) == 2:
        return next(a for a in node["anyOf"] if a != {"type": "null"}), True
    t = node.get("type")
    if isinstance(t, list) and "null" in t:
        (rest,) = [x for x in t if x != "null"]
        return {**node, "type": rest}, True
    return node, False


def _strings(node):
    """The values of a string enumeration (`enum`, `const`, or a `oneOf` of them), else None."""
    if "enum" in node:
        return set(node["enum"])
    if "const" in node:
        return {node["const"]}
    if "oneOf" in node and all(a.get("type") == "string" for a in node["oneOf"]):
        return set().union(*(_strings(a) for a in node["oneOf"]))
    return None


PRIMITIVES = {"number": float, "integer": int, "string": str, "boolean": bool}


def check_type(hint, node, root, where):
    node, null = _nullable(_resolve(node, root))
    node = _resolve(node, root)
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        assert null and type(None) in args, f"{where}: {hint} is optional, the schema's is not nullable"
        (hint,) = [a for a in args if a is not type(None)]
        args = typing.get_args(hint)
    else:
        assert not null or hint is typing.Any, f"{where}: the schema allows null, {hint} does not"
    if hint is typing.Any:
        assert set(node) <= {"description"}, f"{where}: Any for {node}"  # any JSON value
        return
    values = _strings(node)
    if values is not None:
        if typing.get_origin(hint) is typing.Literal:
            assert set(args) == values, f"{where}: {args} vs the schema's {values}"
        else:
            assert hint is str, f"{where}: {hint} for a string enumeration"
        return
    if "oneOf" in node:  # a tagged union of objects (a failure's kind): a dict
        assert typing.get_origin(hint) is dict and args == (str, typing.Any), f"{where}: {hint}"
        return
    t = node["type"]
    if t in PRIMITIVES:
        assert hint is PRIMITIVES[t], f"{where}: {hint} for a {t}"
    elif t == "array":
        assert typing.get_origin(hint) is list, f"{where}: {hint} for an array"
        check_type(args[0], node["items"], root, f"{where}[]")
    elif t == "object" and "properties" in node:
        check_class(hint, node, root, where)
    elif t == "object":
        assert typing.get_origin(hint) is dict and args[0] is str, f"{where}: {hint} for a map"
        check_type(args[1], node["additionalProperties"], root, f"{where}{{}}")
    else:
        raise AssertionError(f"{where}: schema type {t} not mapped")


def check_class(cls, node, root, where):
    assert dataclasses.is_dataclass(cls), f"{where}: {cls} is not a dataclass"
    fields = {f.name: f for f in dataclasses.fields(cls)}
    props, required = node["properties"], set(node.get("required", []))
    assert set(fields) == set(props), f"{where}: fields {sorted(fields)} vs properties {sorted(props)}"
    hints = typing.get_type_hints(cls)
    for name, p in props.items():
        f = fields[name]
        has_default = f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
        if name == "schema":
            assert f.default == cls.SCHEMA and _strings(_resolve(p, root)) == {cls.SCHEMA}, where
        else:
            assert has_default == (name not in required), f"{where}.{name}: a default iff not required"
        if f.metadata.get("omit"):
            assert name not in required, f"{where}.{name}: left out when empty, yet required"
        check_type(hints[name], p, root, f"{where}.{name}")


@pytest.mark.parametrize("name", sorted(sphflume.MESSAGES))
def test_every_schema_property_maps_to_a_dataclass_field_of_its_type(name):
    schema = sphflume.schema(name)
    cls = sphflume.MESSAGES[name]
    if "schema" in schema["properties"]:
        assert cls.SCHEMA == name
    check_class(cls, schema, schema, name)


def test_messages_encode_to_what_the_schemas_accept_and_decode_back():
    probe = sphflume.ProbeValue("eta", "surface_elevation", "m", 0.01, x_m=1.0)
    outputs = sphflume.Outputs(0.1, 3, 0.0, 0.0, [probe])
    reply = sphflume.ControlReply("flume", "step", True, "lockstep", False, 0.1, outputs=outputs)
    for m in [sphflume.PaddleCmd(0.1, 0.01, 0.0), sphflume.StepRequest(), sphflume.StepRequest(0.05), reply,
              sphflume.WorkRequest("a", "s.toml", "", point=sphflume.PointSpec("beach", 0.02, "defaults"))]:
        d = json.loads(m.to_json())
        sphflume.validate(d)
        assert type(m).from_dict(d) == m and sphflume.decode(d) == m
    # What the node leaves out when absent is left out; what it writes as null is written as null.
    assert sphflume.StepRequest().to_dict() == {"schema": "sphflume.step_request.v1"}
    d = reply.to_dict()
    assert d["error"] is None and "scene" not in d and "y_m" not in d["outputs"]["probes"][0]
    # Decoding validates first: a message the node would refuse is refused here, naming the field.
    with pytest.raises(jsonschema.ValidationError, match="u_m_s"):
        sphflume.PaddleCmd.from_dict({"schema": "sphflume.paddle_cmd.v1", "t_s": 0.1, "x_m": 0.0})
    with pytest.raises(jsonschema.ValidationError):
        sphflume.PaddleCmd.from_dict({"schema": "sphflume.paddle_cmd.v2", "t_s": 0.1, "x_m": 0.0, "u_m_s": 0.0})
    with pytest.raises(ValueError):
        sphflume.PaddleCmd(float("inf"), 0.0, 0.0).to_json()
