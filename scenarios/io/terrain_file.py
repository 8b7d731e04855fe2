"""The terrain file (``--terrain FILE``, TOML): which soil lies where on the test way.

::

    name = "firm and soft"          # optional label
    soil = "loam"                   # base soil where no patch lies (or a [random] field)

    [[patch]]                       # later patches lie over earlier ones
    from = 20.0                     # [m] along the track (the front axle starts at x = 0)
    to = 35.0
    track = "left"                  # "both" (default), "left" (y > 0) or "right"
    soil = "clayey_soil"            # a name (built-in or --soil-file) ...

    [[patch]]
    from = 50.0
    to = 60.0
    soil = { name = "wet loam", k = 6.0e5, n = 0.56, c = 1.2e4, phi_deg = 14.0, K = 0.02 }
                                    # ... or an inline soil table in SI (as [soil.NAME])

    [random]                        # a random field instead of the uniform base soil
    soil = "loam"                   # its mean soil
    spread = { k = 0.2, c = 0.2, n = 0.05, phi = 0.05, K = 0.1 }  # relative SDs
    correlation_length = 5.0        # [m], corr = exp(-|dx| / l_c)
    cell_size = 0.1                 # [m] grid of the field (default min(0.1, l_c))
    seed = 1                        # numpy SeedSequence seed (default 1)
    cross_correlation = 0.8         # left/right [-] (default 1: the same field)
    samples_file = "samples.csv"    # optional: parameter correlations from samples
                                    # (relative to this file; columns as monte-carlo)

``--soil NAME`` is the uniform special case: a file with ``soil = NAME`` alone
runs bit for bit as ``--soil NAME``.
"""
from __future__ import annotations

import math
from pathlib import Path

from scenarios.io.soil_samples import read_samples_file
from terrain.toml_file import read_toml
from terrain.random_field import PARAMETERS, FieldSpec, correlation_from_samples
from terrain.soil import resolve_soils, soil_from_mapping
from terrain.terrain_map import Patch, TerrainMap

_TOP = {"name", "soil", "patch", "random"}
_PATCH = {"from", "to", "track", "soil", "name"}
_RANDOM = {"soil", "spread", "correlation_length", "cell_size", "seed", "cross_correlation",
           "samples_file"}


def load_terrain(path, soil_file=None) -> TerrainMap:
    """TerrainMap from a terrain TOML file; soil names from the registry and
    ``soil_file``.  Bad input raises ValueError naming the file, key and value."""
    path = Path(path)
    data = read_toml(path, "terrain file")
    where = f"terrain file {str(path)!r}"
    _no_unknown(data, _TOP, where)

    def soil(value, what):
        if isinstance(value, dict):
            table = dict(value)
            name = str(table.pop("name", what))
            try:
                return soil_from_mapping(name, table)
            except ValueError as err:
                raise ValueError(f"{where}, {what}: {err}") from None
        if not isinstance(value, str):
            raise ValueError(f"{where}, {what}: soil = {value!r} is neither a name nor a table")
        try:
            return resolve_soils([value], soil_file)[value]
        except ValueError as err:
            raise ValueError(f"{where}, {what}: {err}") from None

    patches = []
    raw = data.get("patch", [])
    if not isinstance(raw, list):
        raise ValueError(f"{where}: patch must be [[patch]] tables")
    for i, p in enumerate(raw, start=1):
        what = f"patch {i}"
        _no_unknown(p, _PATCH, f"{where}, {what}")
        for key in ("from", "to", "soil"):
            if key not in p:
                raise ValueError(f"{where}, {what}: missing key {key!r}")
        # the keys' own errors name the file and the patch already: only Patch's get it
        start, end = _number(p["from"], where, f"{what} from"), _number(p["to"], where,
                                                                       f"{what} to")
        patch_soil = soil(p["soil"], what)
        try:
            patches.append(Patch(start, end, str(p.get("track", "both")), patch_soil,
                                 str(p.get("name", ""))))
        except ValueError as err:
            raise ValueError(f"{where}, {what}: {err}") from None
    base = soil(data["soil"], "soil") if "soil" in data else None
    field = field_soil = None
    seed = 1
    if "random" in data:
        field_soil, field, seed = _random(data["random"], where, path, soil)
    try:
        return TerrainMap(patches=tuple(patches), base=base, field=field,
                          field_soil=field_soil, seed=seed,
                          name=str(data.get("name", path.stem)))
    except ValueError as err:
        raise ValueError(f"{where}: {_unprefixed(err, 'terrain: ')}") from None


def _random(table, where, path, soil):
    where = f"{where}, [random]"
    if not isinstance(table, dict):
        raise ValueError(f"{where}: expected a table")
    _no_unknown(table, _RANDOM, where)
    for key in ("soil", "correlation_length"):
        if key not in table:
            raise ValueError(f"{where}: missing key {key!r}")
    base = soil(table["soil"], "[random] soil")
    spread = table.get("spread", {})
    if not isinstance(spread, dict):
        raise ValueError(f"{where}: spread = {spread!r} must be a table, e.g. "
                         f"{{ k = 0.2, c = 0.2 }}")
    _no_unknown(spread, set(PARAMETERS), f"{where} spread")
    seed = table.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"{where}: seed = {seed!r} is outside the valid range [0, inf) "
                         f"(an integer)")
    corr = None
    if "samples_file" in table:
        samples = Path(str(table["samples_file"]))
        samples = samples if samples.is_absolute() else path.parent / samples
        try:
            values, _ = read_samples_file(samples)
            corr = correlation_from_samples(values)
        except ValueError as err:
            text = str(err).replace("--samples-file", "samples_file")
            raise ValueError(f"{where}: {text}") from None
    lc = _number(table["correlation_length"], where, "correlation_length")
    mean = {"k": 1.0, "n": base.n, "c": base.c, "phi": base.phi, "K": base.K}
    numbers = dict(spread={k: _number(v, where, f"spread.{k}") for k, v in spread.items()},
                   cell_size=_number(table.get("cell_size", min(0.1, lc)), where, "cell_size"),
                   cross_correlation=_number(table.get("cross_correlation", 1.0), where,
                                             "cross_correlation"))
    try:
        spec = FieldSpec(mean=mean, correlation_length=lc, correlation=corr, **numbers)
    except ValueError as err:
        raise ValueError(f"{where}: {_unprefixed(err, '[random] ')}") from None
    return base, spec, seed


def _unprefixed(err, prefix: str) -> str:
    """The text of ``err`` without ``prefix`` (which the file's own prefix repeats)."""
    text = str(err)
    return text[len(prefix):] if text.startswith(prefix) else text


def _no_unknown(table, valid, where):
    if not isinstance(table, dict):
        raise ValueError(f"{where}: expected a table, got {table!r}")
    unknown = set(table) - set(valid)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}; valid keys: "
                         f"{', '.join(sorted(valid))}")


def _number(value, where, key) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise ValueError(f"{where}: {key} = {value!r} is not a finite number")
    return float(value)

