"""The band of the pressure study: sourced ranges, draws, and the steady state of
the drawn soils and tires (scenarios.uncertainty, scenarios.io.uncertainty_file)."""
import dataclasses
import json
import math

import numpy as np
import pytest

import terrain
from scenarios import cli, pressure_study as study, uncertainty
from scenarios.io.calibration_file import apply_values
from scenarios.io.uncertainty_file import DEFAULT_FILE, Range, read_spread
from scenarios.tow_test import TowTestSettings
from terrain.units import BAR
from vehicle.spec import DEFAULT_TRUCK, load_truck

TRUCK = load_truck(DEFAULT_TRUCK)
SOILS = {"loam": terrain.SOILS["loam"], "sand": terrain.SOILS["sand"]}
PRESSURES = [7.5, 1.5]


def soil_only(spread, soil="loam"):
    """The spread's ranges of one soil (centred on the mean soil: sample_cov)."""
    keep = tuple(r for r in spread.ranges if r.name.startswith(soil + "."))
    return dataclasses.replace(spread, ranges=keep)


def banded_mean_rows(forces):
    """The deterministic study's steady-state rows of the mean loam, with the band."""
    rows = [{**study.steady_row(TowTestSettings(soil=SOILS["loam"], inflation=p * BAR,
                                                truck=TRUCK, soil_name="loam")),
             "soil": "loam", "inflation_bar": p, "method": "steady_state"} for p in PRESSURES]
    study.add_percentages(rows, PRESSURES[0])
    return study.add_band(rows, forces, PRESSURES)


@pytest.fixture(scope="module")
def spread():
    return read_spread(DEFAULT_FILE, SOILS, TRUCK)


def test_every_range_has_a_source_and_the_mean_of_samples_rule(spread):
    assert spread.ranges and all(r.source.strip() and r.low < r.high for r in spread.ranges)
    phi = next(r for r in spread.ranges if r.name == "loam.phi")
    # sample COV 0.13 of one sample, mean of 20 samples: +-1.645 x 0.13 / sqrt(20)
    half = 1.6448536 * 0.13 / math.sqrt(20)
    assert phi.mean == pytest.approx(math.radians(16.5))
    assert phi.low == pytest.approx(math.radians(16.5) * (1 - half), rel=1e-7)
    assert phi.high == pytest.approx(math.radians(16.5) * (1 + half), rel=1e-7)
    K = next(r for r in spread.ranges if r.name == "loam.K")
    assert (K.low, K.high) == (0.012, 0.038)      # absolute bounds, not divided


def test_tire_fields_the_tire_lacks_are_skipped_and_named(tmp_path):
    f = tmp_path / "u.toml"
    f.write_text('[settings]\nsamples = 20\nreference_sinkage = 0.06\nanchor_inflation = 7.6e5\n'
                 '[tire.no_such_field]\nlow = 1.0\nhigh = 2.0\nsource = "estimate"\n'
                 '[tire.rolling_resistance_coefficient]\nlow = 0.006\nhigh = 0.015\n'
                 'source = "estimate"\n')
    s = read_spread(f, SOILS, TRUCK)
    assert s.names == ["tire.rolling_resistance_coefficient"]
    assert len(s.skipped) == 1 and "tire.no_such_field" in s.skipped[0]
    f.write_text(f.read_text() + '[soil.loam.no_such_field]\nlow = 1.0\nhigh = 2.0\n'
                                 'source = "estimate"\n')
    with pytest.raises(ValueError, match="no_such_field"):
        read_spread(f, SOILS, TRUCK)
    f.write_text('[settings]\nsamples = 20\nreference_sinkage = 0.06\nanchor_inflation = 7.6e5\n'
                 '[tire.rolling_resistance_coefficient]\nlow = 0.006\nhigh = 0.015\n')
    with pytest.raises(ValueError, match="no source"):
        read_spread(f, SOILS, TRUCK)


def test_k_is_drawn_through_the_pressure_at_the_reference_sinkage(spread):
    loam = soil_only(spread)
    unit = uncertainty.latin_hypercube(loam, 50, seed=3)
    values = uncertainty.field_values(loam, uncertainty.scale(loam, unit), SOILS, TRUCK)
    drawn = uncertainty.scale(loam, unit)
    z = spread.reference_sinkage
    # Bekker p = k z^n at z_ref is the drawn p_ref, whatever n is
    np.testing.assert_allclose(values["loam.k"] * z ** values["loam.n"],
                               drawn["loam.reference_pressure"], rtol=1e-12)
    # the mean p_ref and n give back the mean soil's k
    mid = uncertainty.field_values(loam, uncertainty.scale(loam, np.full((1, 5), 0.5)),
                                   SOILS, TRUCK)
    assert mid["loam.k"][0] == pytest.approx(SOILS["loam"].k, rel=1e-12)


def test_carcass_share_keeps_the_anchor_stiffness(spread):
    tire = dataclasses.replace(spread, ranges=tuple(r for r in spread.ranges
                                                    if r.name == "tire.carcass_share"))
    unit = np.array([[0.0], [0.5], [1.0]])
    _, truck = uncertainty.drawn(tire, unit, SOILS, TRUCK)
    p_a = spread.anchor_inflation
    c_a = TRUCK.tire.stiffness(p_a)
    np.testing.assert_allclose(truck.tire.stiffness(p_a)[:, 0], c_a, rtol=1e-12)
    np.testing.assert_allclose(truck.tire.stiffness_base[:, 0] / c_a, [0.08, 0.1025, 0.125])


def test_an_invalid_drawn_tire_value_is_refused_by_name():
    with pytest.raises(ValueError, match="tire.rolling_resistance_coefficient"):
        apply_values({"tire.rolling_resistance_coefficient": np.array([0.01, 1.5])}, SOILS,
                     TRUCK)


def test_the_same_seed_gives_the_same_draws(spread):
    a = uncertainty.latin_hypercube(spread, 20, seed=7)
    assert np.array_equal(a, uncertainty.latin_hypercube(spread, 20, seed=7))
    assert not np.array_equal(a, uncertainty.latin_hypercube(spread, 20, seed=8))
    # Latin hypercube: each column has one point in each of the 20 strata
    assert all(sorted(np.floor(a[:, j] * 20).astype(int)) == list(range(20))
               for j in range(a.shape[1]))
    with pytest.raises(ValueError, match="--samples"):
        uncertainty.latin_hypercube(spread, 1, seed=0)


def test_zero_spread_collapses_to_the_deterministic_study(spread):
    # every range shrunk to its mean: each sample is the mean soil
    flat = dataclasses.replace(soil_only(spread), ranges=tuple(
        Range(r.name, r.mean, r.mean, r.mean, r.source, r.how) for r in soil_only(spread).ranges))
    unit = uncertainty.latin_hypercube(flat, 4, seed=0)
    forces = uncertainty.sample_forces(flat, unit, {"loam": SOILS["loam"]}, TRUCK,
                                       [p * BAR for p in PRESSURES], progress=False)
    rows = banded_mean_rows(forces)
    for r in rows:
        for c in study.BANDED:
            assert r[f"{c}_p05"] == pytest.approx(r[c], rel=1e-9)
            assert r[f"{c}_p95"] == pytest.approx(r[c], rel=1e-9)


def test_band_holds_the_mean_run_and_is_ordered(spread):
    loam = soil_only(spread)
    unit = uncertainty.latin_hypercube(loam, 16, seed=1)
    f = uncertainty.sample_forces(loam, unit, {"loam": SOILS["loam"]}, TRUCK,
                                  [p * BAR for p in PRESSURES], progress=False)["loam"]
    for p, j in zip(PRESSURES, range(len(PRESSURES))):
        mean = study.steady_row(TowTestSettings(soil=SOILS["loam"], inflation=p * BAR,
                                                truck=TRUCK, soil_name="loam"))
        for key in study.FORCES:
            b = uncertainty.band(f[key])
            assert b["p05"][j] <= b["p50"][j] <= b["p95"][j]
            assert b["p05"][j] < mean[key] < b["p95"][j]
    # the band of a change is the band of each sample's own ratio
    pct = uncertainty.band(uncertainty.percent_of_reference(f["rolling_resistance_N"]))
    ratio = 100 * f["rolling_resistance_N"][:, 1] / f["rolling_resistance_N"][:, 0]
    assert pct["p95"][1] == pytest.approx(np.percentile(ratio, 95))


def test_study_written_with_its_band(tmp_path, spread):
    loam = soil_only(spread)
    unit = uncertainty.latin_hypercube(loam, 8, seed=2)
    forces = uncertainty.sample_forces(loam, unit, {"loam": SOILS["loam"]}, TRUCK,
                                       [p * BAR for p in PRESSURES], progress=False)
    rows = banded_mean_rows(forces)
    across = study.band_statements(forces, PRESSURES)
    band = {"summary": {"samples": 8, "spread": loam.as_dict()}, "across": across,
            "samples": study.band_samples_columns(uncertainty.scale(loam, unit), forces,
                                                  PRESSURES)}
    out = tmp_path / "study"
    study.write_study(rows, out, band=band)
    header = (out / "study.csv").read_text().splitlines()[0].split(",")
    assert header[-len(study.BAND_COLUMNS):] == list(study.BAND_COLUMNS)
    md = (out / "statements.md").read_text()
    assert "across the band" in md and "8 samples" in md
    held, total = across[("loam: lower pressure raises U and T and lowers R", "steady_state")]
    assert total == 8 and 0 <= held <= 8
    assert len((out / "band_samples.csv").read_text().splitlines()) == 1 + 8 * 2
    assert json.loads((out / "band.json").read_text())["samples"] == 8


def test_cli_bad_samples_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    assert cli.main(["pressure-study", "--out", str(out), "--samples", "1",
                     "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--samples" in err[0]
    assert not out.exists() or not any(out.iterdir())
