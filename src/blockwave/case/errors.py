"""Case errors as one line: ``case error: <key.path> = <value>: <what is allowed>``.

Every problem with a case reaches the user as a :class:`CaseError` naming the key path in
the case file (``body.0.velocity``), the value found there, spelt as TOML spells it
(:func:`~blockwave.case.writer.format_value`), and what is allowed. A TOML syntax error, a
refused ``--set``, a refused expression and a combination that cannot run raise one
directly; the problems pydantic finds are translated by :func:`case_error_from`:

* the location becomes the key path: the discriminator tags pydantic inserts for the
  shapes of ``[[body]]`` and ``[[obstacle]]`` (``disc``, ``polygon``) are dropped, and a
  location inside a list of values stops at its key (``domain.cells``), whose whole value
  is shown;
* the error type becomes a requirement (:data:`REQUIREMENTS`, filled with pydantic's
  context: bounds, choices, lengths), prefixed ``each`` for an error on an item of a list
  of values; a ``CaseError`` raised inside a validator keeps its own key (below the
  section's path) and wording;
* an unknown key lists the keys allowed in its section;
* at most :data:`MAX_PROBLEMS_SHOWN` problems are shown, joined by ``; `` on the same line.

The line stays short (:mod:`blockwave.messages`): a value longer than
:data:`~blockwave.messages.VALUE_WIDTH` characters, or than the room a long rule leaves
it (at least :data:`MIN_VALUE_WIDTH`), is elided in the middle, so is a rule too long for
the line, and problems
that would take the line past :data:`~blockwave.messages.LINE_WIDTH` are left to a closing
``and more: fix the above first``.
"""

from __future__ import annotations

import typing

from pydantic import BaseModel, ValidationError

from ..messages import LINE_WIDTH, VALUE_WIDTH, one_line
from .writer import format_value

MAX_PROBLEMS_SHOWN = 5
MIN_VALUE_WIDTH = 24  # characters a value keeps however long the rule beside it


class CaseError(ValueError):
    """An invalid case, as one line: ``case error: <key> = <value>: <what is allowed>``.

    ``value`` may be omitted (``case error: <key>: <what is allowed>``), e.g. for
    a missing key or a file that does not parse. Further problems (``more``) are
    appended to the same line, separated by ``; ``.
    """

    NO_VALUE = object()

    def __init__(self, key: str, value=NO_VALUE, allowed: str = "", more: tuple[CaseError, ...] = ()):
        self.key, self.value, self.allowed = key, value, allowed
        width = LINE_WIDTH - len("case error: ")
        key, allowed = one_line(key, VALUE_WIDTH), one_line(allowed, width - 2 * MIN_VALUE_WIDTH)
        room = max(min(VALUE_WIDTH, width - len(key) - len(allowed) - 5), MIN_VALUE_WIDTH)
        shown = "" if value is CaseError.NO_VALUE else f" = {one_line(format_value(value), room)}"
        self.problem = f"{key}{shown}: {allowed}"
        super().__init__(_joined("case error: " + self.problem, [error.problem for error in more]))


def _joined(line: str, problems: list[str]) -> str:
    """``line`` and as many further ``problems`` as fit in :data:`LINE_WIDTH`."""
    closing = "; and more: fix the above first"
    for index, problem in enumerate(problems):
        last = index == len(problems) - 1
        if len(line) + 2 + len(problem) + (0 if last else len(closing)) > LINE_WIDTH:
            return line + closing
        line += "; " + problem
    return line


def case_error_from(error: ValidationError, data: dict, root: type[BaseModel]) -> CaseError:
    """One :class:`CaseError` line for all problems pydantic found validating ``data`` as the
    model ``root`` (the whole case)."""
    problems = [_problem(details, data, root) for details in error.errors()]
    first, *more = problems
    hidden = len(more) - (MAX_PROBLEMS_SHOWN - 1)
    more = more[: MAX_PROBLEMS_SHOWN - 1]
    if hidden > 0:
        more.append(CaseError(f"and {hidden} more", CaseError.NO_VALUE, "fix the above first"))
    return CaseError(first.key, first.value, first.allowed, tuple(more))


def _problem(details: dict, data: dict, root: type[BaseModel]) -> CaseError:
    """One pydantic error as key, value and what is allowed."""
    kind, context = details["type"], details.get("ctx", {})
    tagged = kind in ("union_tag_invalid", "union_tag_not_found")
    path, item_depth = _field_path((*details["loc"], "shape") if tagged else details["loc"], data)
    raised = context.get("error")
    if isinstance(raised, CaseError):
        return CaseError(".".join(map(str, (*path, raised.key))), raised.value, raised.allowed)
    value = _value_at(data, path)
    requirement = _requirement(kind, context, details["msg"], details["loc"], root)
    prefix = "each " if item_depth and kind not in ("missing", "extra_forbidden") else ""
    return CaseError(".".join(map(str, path)) or "case", value, prefix + requirement)


def _field_path(loc: tuple, data) -> tuple[list, int]:
    """The case-file path of a pydantic location (discriminator tags removed), and
    how many list indices follow the last key (errors on items of a list)."""
    path, node = [], data
    for part in loc:
        if isinstance(node, dict) and part not in node and node.get("shape") == part:
            continue
        path.append(part)
        node = node[part] if _has(node, part) else None
    keys_end = max((n + 1 for n, part in enumerate(path) if isinstance(part, str)), default=0)
    return path[:keys_end], len(path) - keys_end


def _has(node, part) -> bool:
    if isinstance(node, dict):
        return part in node
    return isinstance(node, list) and isinstance(part, int) and part < len(node)


def _value_at(data, path: list):
    node = data
    for part in path:
        if not _has(node, part):
            return CaseError.NO_VALUE
        node = node[part]
    return node


REQUIREMENTS = {
    "missing": "required key missing",
    "extra_forbidden": "unknown key",
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be ≥ {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be ≤ {le}",
    "int_type": "must be an integer",
    "int_from_float": "must be an integer",
    "float_type": "must be a number",
    "finite_number": "must be a finite number",
    "bool_type": "must be true or false",
    "string_type": "must be a string (in quotes)",
    "list_type": "must be a list [...]",
    "model_type": "must be a table",
    "dict_type": "must be a table",
    "model_attributes_type": "must be a table",
    "too_short": "must have at least {min_length} items",
    "too_long": "must have at most {max_length} items",
    "literal_error": "must be one of {expected}",
    "union_tag_invalid": "must be one of {expected_tags}",
    "union_tag_not_found": "required key missing: one of 'disc', 'polygon'",
}


def _requirement(kind: str, context: dict, message: str, loc: tuple, root: type[BaseModel]) -> str:
    if kind == "value_error":
        return str(context["error"])
    template = REQUIREMENTS.get(kind)
    if template is None:
        return message
    requirement = template.format(**{name: _plain(value) for name, value in context.items()})
    if kind == "extra_forbidden":
        requirement += f"; allowed here: {', '.join(_model_at(loc[:-1], root).model_fields)}"
    return requirement


def _plain(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _model_at(loc: tuple, root: type[BaseModel]) -> type[BaseModel]:
    """The section model a pydantic location points into (tags pick union members)."""
    model, candidates = root, [root]
    for part in loc:
        if isinstance(part, int):
            continue
        tagged = [candidate for candidate in candidates if _shape_tag(candidate) == part]
        if tagged:
            model, candidates = tagged[0], tagged
        elif part in model.model_fields:
            candidates = _models_in(model.model_fields[part].annotation)
            model = candidates[0] if candidates else model
    return model


def _shape_tag(model: type[BaseModel]):
    field = model.model_fields.get("shape")
    return typing.get_args(field.annotation)[0] if field is not None else None


def _models_in(annotation) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [model for argument in typing.get_args(annotation) for model in _models_in(argument)]
