"""Shared helper of the result-folder and fault tests."""

import json
from pathlib import Path


def snapshot(folder: Path) -> dict:
    """Every file's bytes below ``folder``, with summary.json's run time taken out."""
    files = {}
    for path in sorted(Path(folder).rglob("*")):
        if path.is_file():
            data = path.read_bytes()
            if path.name == "summary.json":
                summary = json.loads(data)
                summary.pop("seconds_elapsed")
                data = json.dumps(summary, sort_keys=True).encode()
            files[str(path.relative_to(folder))] = data
    return files
