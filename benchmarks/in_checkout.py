"""The measuring step of a benchmark script, run in a fresh Python process that imports
another checkout's code (the scripts compare checkouts side by side)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path


def script_json(script: Path, checkout: Path, *args) -> dict:
    """Run ``script args`` with ``checkout`` first on the import path and as the
    working folder; return its last line of output, read as JSON."""
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run([sys.executable, str(script), *map(str, args)], cwd=checkout,
                         env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])
