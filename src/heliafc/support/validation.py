"""File formats as pydantic models, and the project's one-line messages for their errors.

The TOML formats (scenarios, helicopters) are models built on :class:`Table`:
strict types (an integer counts as a number, a string or a boolean does not),
finite numbers only, unknown keys refused. Every field says what it is and
its unit (:func:`described`), so ``Model.model_json_schema()`` documents the
format. :func:`describe_error` turns the first error of a
:class:`pydantic.ValidationError` into ``"field 'simulation.dt': must be a
number > 0, got 0.0"``, with what is allowed read from that same JSON Schema,
so the schema and the messages cannot disagree.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic import ValidationError as ValidationError
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema, PydanticCustomError, core_schema

__all__ = [
    "OneOf",
    "Table",
    "ValidationError",
    "choices",
    "describe_error",
    "described",
    "problem",
    "show",
]

Loc = tuple[str | int, ...]


def _omittable(schema: dict[str, Any]) -> None:
    """JSON Schema of a table: an optional field (``None`` when omitted) is just its type,
    since TOML has no null."""
    for prop in schema.get("properties", {}).values():
        kept = [n for n in prop.get("anyOf", []) if n.get("type") != "null"]
        if len(kept) == 1 and len(prop["anyOf"]) == 2:
            del prop["anyOf"]
            prop.update(kept[0])
            if prop.get("default", 0) is None:
                del prop["default"]


class Table(BaseModel):
    """A TOML table: strict types, finite numbers, no unknown keys."""

    model_config = ConfigDict(
        strict=True,
        extra="forbid",
        allow_inf_nan=False,
        frozen=True,
        json_schema_extra=_omittable,
    )


def described(
    default: Any,
    description: str,
    unit: str,
    *,
    schema: dict[str, Any] | None = None,
    **constraints: Any,
) -> Any:
    """A model field with its description and unit (``"-"``: none) in the JSON Schema.

    ``default`` is ``...`` for a required field; ``schema``: more JSON Schema
    keys (for a rule a validator checks); ``constraints`` go to
    :func:`pydantic.Field` (``gt=0``, ``min_length=3`` ...).
    """
    extra = {"unit": unit, **(schema or {})}
    if "default_factory" in constraints:
        return Field(description=description, json_schema_extra=extra, **constraints)
    return Field(default, description=description, json_schema_extra=extra, **constraints)


def choices(options: Sequence[str]) -> str:
    """``"a" | "b"``: the allowed strings, as messages show them."""
    return " | ".join(json.dumps(o) for o in options)


def show(value: Any) -> str:
    """A value as a message shows it after "got": ``'abc'``, ``1.5``, ``true``, ``a table``."""
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(show(v) for v in value) + "]" if len(value) <= 6 else "an array"
    return repr(value)


@dataclass(frozen=True)
class OneOf:
    """``Annotated[str, OneOf(lambda: NAMES)]``: one of the strings ``options()`` returns.

    The options are read when a value is validated and when the JSON Schema is
    made, so a list that grows after import (a registry) is always current.
    """

    options: Callable[[], Sequence[str]]

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> CoreSchema:
        return core_schema.no_info_before_validator_function(self._check, handler(source))

    def __get_pydantic_json_schema__(
        self, schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        js = handler(schema)
        js["enum"] = list(self.options())
        return js

    def _check(self, value: Any) -> Any:
        options = tuple(self.options())
        if not isinstance(value, str) or value not in options:
            raise PydanticCustomError(
                "choice",
                "allowed {allowed}, got {got}",
                {"allowed": choices(options), "got": show(value)},
            )
        return value


def problem(message: str, *at: str | int, label: str = "") -> PydanticCustomError:
    """The error a model validator raises: ``message`` about the model's sub-field ``at``.

    ``label`` is shown after the field's name, ``field 'b' (number of blades): ...``.
    """
    return PydanticCustomError(
        "problem", "{message}", {"message": message, "at": at, "label": label}
    )


def _dotted(loc: Loc) -> str:
    """``("disturbances", 0, "omega")`` -> ``"disturbances[0].omega"``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def describe_error(exc: ValidationError, model: type[BaseModel]) -> str:
    """The first problem of ``exc`` (an unknown key first) as ``"field 'a.b': what is wrong"``.

    What is allowed comes from ``model.model_json_schema()``.
    """
    errors = exc.errors(include_url=False)
    err = min(errors, key=lambda e: e["type"] != "extra_forbidden")
    ctx = err.get("ctx") or {}
    ours = err["type"] == "problem"
    loc: Loc = tuple(err["loc"]) + (tuple(ctx["at"]) if ours else ())
    label = f" ({ctx['label']})" if ours and ctx["label"] else ""
    root = model.model_json_schema()
    node = _node(root, loc)
    what = _what(root, node) if node is not None else ""
    kind, got = err["type"], show(err.get("input"))
    if kind == "problem":
        text = str(ctx["message"])
    elif kind == "extra_forbidden":
        parent = _node(root, loc[:-1]) or {}
        allowed = ", ".join(sorted(parent.get("properties", {})))
        text = f"unknown key (allowed{_table_name(loc[:-1])}: {allowed})"
    elif kind == "choice" or not what:
        text = err["msg"]
    elif kind == "missing":
        text = f"is required ({what})"
    elif kind in ("too_short", "too_long"):
        n = ctx.get("actual_length")
        text = f"must be {what}, got {n} element{'' if n == 1 else 's'}"
    elif kind == "finite_number":
        text = f"must be {what.replace('a number', 'a finite number', 1)}, got {got}"
    else:
        text = f"must be {what}, got {got}"
    return f"field '{_dotted(loc)}'{label}: {text}"


def _table_name(loc: Loc) -> str:
    if not loc:
        return ""
    name = _dotted(tuple(p for p in loc if isinstance(p, str)))
    return f" in [[{name}]]" if isinstance(loc[-1], int) else f" in [{name}]"


def _resolve(root: JsonSchemaValue, node: JsonSchemaValue) -> JsonSchemaValue:
    """``node`` with a ``$ref`` replaced by its definition and a ``null`` alternative dropped."""
    while "$ref" in node:
        target = root["$defs"][node["$ref"].rsplit("/", 1)[-1]]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    alternatives = [n for n in node.get("anyOf", []) if n.get("type") != "null"]
    if len(alternatives) == 1:
        rest = {k: v for k, v in node.items() if k != "anyOf"}
        node = {**_resolve(root, alternatives[0]), **rest}
    return node


def _node(root: JsonSchemaValue, loc: Loc) -> JsonSchemaValue | None:
    """The JSON Schema of the value at ``loc``, or ``None`` when the schema has no such place."""
    node: JsonSchemaValue | None = _resolve(root, root)
    for part in loc:
        if node is None:
            return None
        if isinstance(part, int):  # an element: its unit is the array's
            child = node.get("items")
            unit = {"unit": node["unit"]} if "unit" in node else {}
            node = None if child is None else {**unit, **_resolve(root, child)}
        else:
            child = node.get("properties", {}).get(part)
            node = None if child is None else _resolve(root, child)
    return node


def _bound(x: float) -> str:
    if isinstance(x, int) and x >= 2**32 and x & (x - 1) == 0:
        return f"2^{x.bit_length() - 1}"
    return f"{x:g}"


def _what(root: JsonSchemaValue, node: JsonSchemaValue) -> str:
    """What the schema ``node`` allows, in words: ``a number > 0``, ``an array of 3 numbers``."""
    if "anyOf" in node:
        return " or ".join(_what(root, _resolve(root, n)) for n in node["anyOf"])
    if "const" in node:
        return json.dumps(node["const"])
    if "enum" in node:
        return f"one of {choices(node['enum'])}"
    kind = node.get("type")
    if kind == "object":
        return "a table"
    if kind == "array":
        unit = {"unit": node["unit"]} if "unit" in node else {}
        each = _what(root, {**unit, **_resolve(root, node.get("items", {}))})
        size, most = node.get("minItems"), node.get("maxItems")
        for one, many in (("a number", "numbers"), ("a table", "tables"), ("a string", "strings")):
            if each.startswith(one):
                plural = many + each[len(one) :]
                break
        else:
            plural = each.removeprefix("one of ") if each.startswith("one of ") else f"({each})"
        if size is not None and size == most:
            return f"an array of {size} {plural}"
        return f"a non-empty array of {plural}" if size else f"an array of {plural}"
    if kind in ("number", "integer"):
        base = "an integer" if kind == "integer" else "a number"
        if node.get("multipleOf") == 1:
            base = "a whole number"
        lo = node.get("exclusiveMinimum", node.get("minimum"))
        hi = node.get("exclusiveMaximum", node.get("maximum"))
        if "exclusiveMinimum" in node and lo is not None and hi == -lo:
            return f"{base} within +-{_bound(hi)} {node.get('unit', '')}".rstrip()
        bounds = [
            f"{op} {_bound(node[key])}"
            for key, op in (
                ("exclusiveMinimum", ">"),
                ("minimum", ">="),
                ("exclusiveMaximum", "<"),
                ("maximum", "<="),
            )
            if key in node
        ]
        return " and ".join([f"{base} {bounds[0]}", *bounds[1:]]) if bounds else base
    if kind == "boolean":
        return "true or false"
    if kind == "string":
        return "a non-empty string" if node.get("minLength") else "a string"
    return ""
