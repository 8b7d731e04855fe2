"""A soil map of the test way: patches along and across the track, and a random field.

A :class:`TerrainMap` says which soil lies where: a base (a uniform soil, or a
random field around a soil, :mod:`terrain.random_field`) with patches on top
(later patches over earlier ones), each patch on the left track (y > 0), the
right track (y < 0) or both, from ``x_from`` to ``x_to`` [m].  For a stretch
of track and one tire width, :meth:`TerrainMap.track` gives a :class:`TrackSoil`:
the soil as piecewise-constant segments, with the soil averaged over a contact
patch (:meth:`TrackSoil.over`).

The average over the contact (why and how): a wheel whose contact patch
[x_a, x_b] (horizontal contact length L = x_b - x_a, docs/model.md, steps 2-3: from the
bottom of the rut to the entry point on the surface) straddles a patch boundary
stands on both soils.  Each parameter is averaged over the contact length with
equal weight per metre, q = (1/L) int q(x) dx (exact for the Bekker pressure
k z^n when the soils share n: the vertical force is linear in k).  A boundary
then enters the force over the time L/v the contact needs to cross it (a ramp,
continuous in time) instead of in one step: at the test speed of about 1.1 m/s
and L = 0.32-0.43 m (the example terrain's run) that is about 0.3-0.4 s, 60-80
steps of 5 ms.  Averages of valid soils are valid (every range
of :class:`terrain.Soil` is an interval), so they are not checked again.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field as dataclass_field, replace

import numpy as np

from terrain.random_field import FieldSpec
from terrain.soil import Soil
from terrain.validation import check_range

SIDES = ("left", "right")
TRACKS = ("both", "left", "right")
#: Parameters averaged over a contact, in the column order of TrackSoil arrays.
BLENDED = ("k", "n", "c", "phi", "K", "gamma", "reload_base", "reload_slope",
           "slip_sinkage", "multipass")


@dataclass(frozen=True)
class Patch:
    """A soil from ``x_from`` to ``x_to`` [m] on ``track`` ("both", "left", "right")."""

    x_from: float
    x_to: float
    track: str
    soil: Soil
    label: str = ""

    def __post_init__(self):
        check_range("patch from", self.x_from, -1e6, 1e6, "m")
        check_range("patch to", self.x_to, self.x_from, 1e6, "m", low_open=True)
        if self.track not in TRACKS:
            raise ValueError(f"patch track = {self.track!r} is unknown; valid: "
                             f"{', '.join(TRACKS)}")

    def on(self, side: str) -> bool:
        return self.track in ("both", side)


class MixedSoil(Soil):
    """A soil averaged over a contact from validated soils (not checked again: a
    convex combination of values inside an interval lies inside it)."""

    def __post_init__(self):
        pass


@dataclass(frozen=True)
class TerrainMap:
    """Where which soil lies.

    Parameters
    ----------
    patches : tuple of Patch
    base : Soil or None
        Soil where no patch lies (None: the random field's soil, or no soil at
        all, then the patches must cover the track).
    field : FieldSpec or None
        Random field around ``field_soil`` (under the patches).
    field_soil : Soil or None
        The random field's mean soil.
    seed : int or numpy.random.SeedSequence
        Seed of the field (random_field.FieldSpec.gaussian).
    name : str
        Label of the terrain (e.g. the file name).
    """

    patches: tuple = ()
    base: Soil | None = None
    field: FieldSpec | None = None
    field_soil: Soil | None = None
    seed: object = 0
    name: str = "terrain"
    _cache: dict = dataclass_field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        if self.base is not None and self.field is not None:
            raise ValueError("terrain: give a base soil or a [random] field, not both")
        if (self.field is None) != (self.field_soil is None):
            raise ValueError("terrain: a random field needs its soil (and a soil its field)")
        if self.base is None and self.field is None and not self.patches:
            raise ValueError("terrain: no soil at all; give a base soil (soil = NAME), a "
                             "[random] field or [[patch]] tables")

    # -- variants -------------------------------------------------------------
    def with_seed(self, seed) -> "TerrainMap":
        """The same map with the field drawn from ``seed`` (int or SeedSequence)."""
        return replace(self, seed=seed, _cache={})

    def without_field(self) -> "TerrainMap":
        """The map with the random field replaced by its mean soil (uniform)."""
        if self.field is None:
            return self
        return replace(self, base=self.field_soil, field=None, field_soil=None, _cache={})

    @property
    def reference_soil(self) -> Soil:
        """The soil a steady-state reference uses: the base, the field's mean soil,
        else the soil of the last patch on the left track at x = 0 (or the first)."""
        if self.base is not None:
            return self.base
        if self.field_soil is not None:
            return self.field_soil
        here = [p for p in self.patches if p.on("left") and p.x_from <= 0.0 < p.x_to]
        return (here[-1] if here else self.patches[0]).soil

    # -- the layout -----------------------------------------------------------
    def layout(self, side: str, x_min: float, x_max: float):
        """Segments of ``side`` over [x_min, x_max] [m]: ``(edges, patch, cell, field)``
        with edges (M+1,), the patch index per segment (-1: base or field), the field
        cell per segment (-1: none) and the field's parameter arrays per cell
        (random_field.FieldSpec.values; k as a factor) with the first cell's index."""
        key = (side, x_min, x_max)
        if key in self._cache:
            return self._cache[key]
        if self.field is not None:
            h = self.field.cell_size
            first = int(np.floor(x_min / h))
            last = int(np.ceil(x_max / h))
            edges = h * np.arange(first, last + 1, dtype=float)
            cell = np.arange(first, last)
            z = self._gaussian(first, last)[SIDES.index(side)]
            values = self.field.values(z)
            _check_field(values, self.field_soil)
            fieldinfo = (values, first)
        else:
            edges = np.array([x_min, x_max], dtype=float)
            cell = np.array([-1])
            fieldinfo = None
        patch = np.full(len(edges) - 1, -1)
        for index, p in enumerate(self.patches):
            if not p.on(side):
                continue
            cuts = np.clip([p.x_from, p.x_to], edges[0], edges[-1])
            new = np.union1d(edges, cuts)
            mid = 0.5 * (new[:-1] + new[1:])
            old = np.searchsorted(edges, mid, side="right") - 1
            patch, cell, edges = patch[old], cell[old], new
            patch[(mid >= p.x_from) & (mid < p.x_to)] = index
        keep = np.diff(edges) > 0
        edges = np.concatenate([edges[:1], edges[1:][keep]])
        patch, cell = patch[keep], cell[keep]
        if self.base is None and self.field is None and np.any(patch < 0):
            gap = float(edges[:-1][patch < 0][0])
            raise ValueError(f"terrain {self.name!r}: x = {gap:g} m on the {side} track lies "
                             f"under no patch and there is no base soil (give `soil = NAME` "
                             f"or a [random] field, or patches covering [{x_min:g}, "
                             f"{x_max:g}] m)")
        out = (edges, patch, cell, fieldinfo)
        self._cache[key] = out
        return out

    def _gaussian(self, first: int, last: int):
        """Z of cells first ... last - 1 (random_field.FieldSpec.gaussian)."""
        back = max(-first, 0)
        z = self.field.gaussian(max(last, 0), back, self.seed)
        return z[:, first + back:last + back]

    def track(self, side: str, width: float, x_min: float, x_max: float) -> "TrackSoil":
        """The soil of ``side`` over [x_min, x_max] [m] for a tire of ``width`` [m]."""
        return TrackSoil(self, side, width, *self.layout(side, x_min, x_max))

    def soil_of(self, patch: int, cell: int, fieldinfo) -> Soil:
        """The soil of one segment: its patch's, the base, or the field cell's."""
        if patch >= 0:
            return self.patches[patch].soil
        if fieldinfo is None:
            return self.base
        values, first = fieldinfo
        i = cell - first
        b = self.field_soil
        f = float(values["k"][i])
        scaled = {"k": b.k * f} if b.kc is None else {"k": b.k * f, "kc": b.kc * f,
                                                      "kphi": b.kphi * f}
        return b.with_(n=float(values["n"][i]), c=float(values["c"][i]),
                       phi=float(values["phi"][i]), K=float(values["K"][i]),
                       name=f"{b.name} field", source=f"random field around {b.name}",
                       **scaled)

    def label_of(self, patch: int) -> str:
        """Name of a patch's soil, or of the base / the field."""
        if patch >= 0:
            p = self.patches[patch]
            return p.label or p.soil.name
        return self.base.name if self.base is not None else f"{self.field_soil.name} field"


def _check_field(values: dict, soil: Soil) -> None:
    """Raise if a drawn field value lies outside terrain.Soil's valid range (only
    possible in the far tails of the log-normal k, c, K)."""
    limits = {"k": (0.0, 1e12 / soil.k), "c": (0.0, 1e6), "K": (1e-4, 1.0)}
    for p, (lo, hi) in limits.items():
        check_range(f"random field {p}" + (" factor" if p == "k" else ""), values[p],
                    lo, hi, low_open=p != "K")


class TrackSoil:
    """The soil along one track side for one tire width: segments with prefix
    integrals of the :data:`BLENDED` parameters (k the modulus at the width)."""

    def __init__(self, terrain_map: TerrainMap, side, width, edges, patch, cell, fieldinfo):
        self.map = terrain_map
        self.side = side
        self.edges = [float(e) for e in edges]
        self.patch = [int(p) for p in patch]
        self.cell = [int(c) for c in cell]
        self.fieldinfo = fieldinfo
        self._soils: dict[int, Soil] = {}
        values = np.empty((len(self.patch), len(BLENDED)))
        for i, (p, c) in enumerate(zip(self.patch, self.cell)):
            values[i] = self._field_row(c, width) if p < 0 and fieldinfo is not None else \
                [self._value(self.soil(i), name, width) for name in BLENDED]
        self.values = values
        lengths = np.diff(np.asarray(edges, dtype=float))
        self.prefix = np.concatenate([np.zeros((1, values.shape[1])),
                                      np.cumsum(values * lengths[:, None], axis=0)])
        self._rows = values.tolist()
        self._prefix = self.prefix.tolist()

    @staticmethod
    def _value(soil, name, width):
        return soil.modulus(width) if name == "k" else float(getattr(soil, name))

    def _field_row(self, cell, width):
        """The BLENDED values of field cell ``cell`` (the rest from the field's soil)."""
        values, first = self.fieldinfo
        base = self.map.field_soil
        row = [self._value(base, name, width) for name in BLENDED]
        for j, name in enumerate(("k", "n", "c", "phi", "K")):
            v = float(values[name][cell - first])
            row[j] = row[0] * v if name == "k" else v
        return row

    # -- queries --------------------------------------------------------------
    def segment(self, x: float) -> int:
        """Index of the segment holding ``x`` [m] (the first/last beyond the ends)."""
        i = bisect.bisect_right(self.edges, x) - 1
        return 0 if i < 0 else (len(self.patch) - 1 if i >= len(self.patch) else i)

    def soil(self, i: int) -> Soil:
        """The Soil of segment ``i`` (built once)."""
        s = self._soils.get(i)
        if s is None:
            s = self._soils[i] = self.map.soil_of(self.patch[i], self.cell[i], self.fieldinfo)
        return s

    def over(self, a: float, b: float) -> Soil:
        """The soil averaged over [a, b] [m] (module docstring): the segment's own
        Soil when [a, b] lies in one segment, else a :class:`MixedSoil`."""
        soil, q = self.over_values(a, b)
        if soil is not None:
            return soil
        return MixedSoil(**dict(zip(BLENDED, q)), name="mixed",
                         source="soils averaged over the contact")

    def over_values(self, a: float, b: float):
        """(the segment's Soil, None) when [a, b] [m] lies in one segment, else (None,
        the :data:`BLENDED` parameters averaged over [a, b], a list): :meth:`over`
        without building a Soil, for the per-step contact."""
        i, j = self.segment(a), self.segment(b)
        if i == j or not b > a:
            return self.soil(i), None
        # (prefix integral at b - prefix integral at a) / (b - a), per parameter
        da, db = a - self.edges[i], b - self.edges[j]
        inv = 1.0 / (b - a)
        return None, [((sb + vb * db) - (sa + va * da)) * inv for sa, va, sb, vb
                      in zip(self._prefix[i], self._rows[i], self._prefix[j], self._rows[j])]

    def at(self, x) -> dict:
        """Point values (arrays) of the :data:`BLENDED` parameters and the patch index
        at positions ``x`` [m] (no average)."""
        idx = np.clip(np.searchsorted(self.edges, np.asarray(x, float), side="right") - 1,
                      0, len(self.patch) - 1)
        out = {name: self.values[idx, j] for j, name in enumerate(BLENDED)}
        out["patch"] = np.asarray(self.patch)[idx]
        return out

    def average(self, a, b) -> dict:
        """Parameters averaged over [a, b] (arrays) as :meth:`over` gives them: the
        segment's own values where [a, b] lies in one segment."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        edges = np.asarray(self.edges)
        last = len(self.patch) - 1
        ia = np.clip(np.searchsorted(edges, a, side="right") - 1, 0, last)
        ib = np.clip(np.searchsorted(edges, b, side="right") - 1, 0, last)

        def integral(i, x):
            return self.prefix[i] + self.values[i] * (x - edges[i])[..., None]

        inside = (ia == ib) | ~(b > a)
        span = np.where(inside, 1.0, b - a)[..., None]
        mean = np.where(inside[..., None], self.values[ia],
                        (integral(ib, b) - integral(ia, a)) / span)
        return {name: mean[..., j] for j, name in enumerate(BLENDED)}
