"""What a run on a terrain map reports: soil columns, the crossed patches, the soil strip.

Hooks for the tow test (all return nothing new on a uniform ``terrain.SoftSoil``):

* :func:`soil_columns`: log.csv columns per wheel W, ``patch_W`` (index into
  summary.json's ``terrain.patches``, -1 on the base soil or the field),
  ``k_W`` [N/m^(2+n)] and ``c_W`` [Pa], the soil the wheel used, averaged over
  its contact length L = sqrt(delta (D - delta)), delta = sinkage + deflection
  (terrain.terrain_map);
* :func:`unloaded_rut`: a wheel's logged rut rebounded with the soil where it was made;
* :func:`terrain_summary`: summary.json's ``terrain``: the map's name, the patches
  with the wheels that crossed them, the field's settings;
* :func:`add_soil_strip`: time_history.png's strip of the soil under the front
  wheels below the time axis.
"""
from __future__ import annotations

import numpy as np

from terrain.varying_soil import VaryingSoilContact, side_of


def _varying(contact) -> bool:
    return isinstance(contact, VaryingSoilContact)


def wheel_x(contact, wheel: int, distance) -> np.ndarray:
    """x [m] of wheel ``wheel`` after the truck's travel ``distance`` [m]."""
    return contact.setups[wheel].longitudinal_position + np.asarray(distance, dtype=float)


def unloaded_rut(contact, wheel: int, log) -> np.ndarray:
    """The logged rut depth of ``wheel`` after the elastic rebound, with the soil at
    the wheel's x on a terrain map (SimulationLog ``log``)."""
    depth = log.rut_depth[:, wheel]
    if _varying(contact):
        return contact.unloaded(wheel, depth, wheel_x(contact, wheel, log.distance))
    return contact.unloaded(wheel, depth)


def soil_columns(log, contact) -> dict:
    """``patch_W``, ``k_W``, ``c_W`` per wheel W (module docstring); {} on uniform soil."""
    if not _varying(contact):
        return {}
    cols = {}
    for i, w in enumerate(contact.names):
        D = contact.wheels[i].D
        delta = log.sinkage[:, i] + log.deflection[:, i]
        L = np.sqrt(np.clip(delta * (D - delta), 0.0, None))
        q = contact.soil_under(i, wheel_x(contact, i, log.distance), L)
        cols[f"patch_{w}"] = q["patch"].astype(float)
        cols[f"k_{w}"] = q["k"]
        cols[f"c_{w}"] = q["c"]
    return cols


def terrain_summary(contact, log: dict):
    """summary.json's ``terrain`` (None on uniform soil): name, the base, every patch
    with ``crossed_by`` (the wheels whose contact reached it), the random field."""
    if not _varying(contact):
        return None
    m = contact.terrain.map
    travel = float(np.max(log["distance"]))
    spans = []
    for i, s in enumerate(contact.setups):
        x0 = s.longitudinal_position
        spans.append((contact.names[i], side_of(s), x0, x0 + travel + contact.wheels[i].D / 2))
    patches = []
    for index, p in enumerate(m.patches):
        crossed = [name for name, side, a, b in spans if p.on(side) and a < p.x_to and
                   b > p.x_from]
        patches.append({"index": index, "soil": m.label_of(index), "from_m": p.x_from,
                        "to_m": p.x_to, "track": p.track, "crossed_by": crossed})
    out = {"name": m.name, "base_soil": m.label_of(-1) if (m.base or m.field_soil) else None,
           "patches": patches,
           "patches_crossed": [p["index"] for p in patches if p["crossed_by"]]}
    if m.field is not None:
        f = m.field
        out["random_field"] = {
            "soil": m.field_soil.name, "spread": dict(f.spread),
            "correlation_length_m": f.correlation_length, "cell_size_m": f.cell_size,
            "cross_correlation": f.cross_correlation,
            "parameter_correlation": None if f.correlation is None else f.correlation.tolist(),
            "seed": _seed_text(m.seed)}
    return out


def _seed_text(seed):
    if isinstance(seed, np.random.SeedSequence):
        return {"entropy": int(seed.entropy), "spawn_key": list(seed.spawn_key)}
    return int(seed)


#: the soil strip below the time history's last axis: its top and bottom, in that
#: axis' heights below it
STRIP_TOP, STRIP_BOTTOM = 0.26, 0.42


def add_soil_strip(fig, axes, log: dict) -> float | None:
    """Below the last axis of the time history: k under FL and FR (colour)
    over time, a strip per track side (nothing without ``k_FL`` in ``log``).
    Returns how far below that axis the strip reaches, in its heights
    (:data:`STRIP_BOTTOM`), or None."""
    if "k_FL" not in log:
        return None
    last = axes[-1]
    fig.set_figheight(fig.get_figheight() + 1.0)
    strip = last.inset_axes([0.0, -STRIP_BOTTOM, 1.0, STRIP_BOTTOM - STRIP_TOP], sharex=last)
    k = np.vstack([log["k_FL"], log["k_FR"]]) * 1e-6
    t = log["time"]
    lo, hi = float(np.min(k)), float(np.max(k))
    mesh = strip.pcolormesh(t, [0, 1, 2], k[:, :-1], vmin=lo, vmax=max(hi, lo * 1.001),
                            cmap="YlOrBr_r", shading="flat")
    strip.set_yticks([0.5, 1.5], ["FL (left)", "FR (right)"], fontsize=7)
    strip.set_xlabel(last.get_xlabel() or "time [s]")
    strip.set_title("soil under the front wheels: k [10^6 N/m^(2+n)] averaged over the "
                    "contact (dark: soft)", fontsize=8)
    last.set_xlabel("")
    last.tick_params(labelbottom=False)
    bar = fig.colorbar(mesh, cax=strip.inset_axes([1.01, 0.0, 0.02, 1.0]))
    bar.set_ticks([lo, hi])
    bar.ax.tick_params(labelsize=6)
    return STRIP_BOTTOM
