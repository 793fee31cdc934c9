"""The one reader of the study summaries (results/systematics/summary.json and
results/beyond/summary.json): strict JSON whose ``schema`` and ``schema_version`` name
what it is, so that a summary of one study is never read as the other's."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from jamshear.errors import JamshearError

__all__ = ["read_summary_file"]


def read_summary_file(path: str | Path, schema: tuple[str, int]) -> dict[str, Any]:
    """The document at ``path``, checked to be of ``schema`` = (name, version).

    Raises :class:`JamshearError` with one line naming the file and the schema expected
    if the file is missing, is not JSON, or is of another schema or version.
    """
    name, version = schema
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise JamshearError(f"{path}: cannot read the {name} summary ({exc})") from None
    if not isinstance(doc, dict) or (doc.get("schema"), doc.get("schema_version")) != (
        name,
        version,
    ):
        raise JamshearError(f"{path}: not a {name} summary (schema {name} v{version} expected)")
    return doc
