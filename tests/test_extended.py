"""The extended wheel-soil model: each extra term against its closed form or limit."""
import math
from dataclasses import fields

import numpy as np
import pytest
from scipy.integrate import dblquad

import terrain
from terrain import extended_terms as ext
from terrain.models import MODELS, ModelOptions, get_model

LOAD = 29430.0


def test_every_term_off_is_the_paper_model_exactly(paper_soil, tire):
    p = np.array([7.5e5, 2.5e5, 1.5e5])
    a = terrain.solve_wheel(paper_soil, tire, LOAD, p, 0.4, model="paper")
    b = terrain.solve_wheel(paper_soil, tire, LOAD, p, 0.4, model=ModelOptions(name="off"))
    for f in fields(a):
        assert np.array_equal(getattr(a, f.name), getattr(b, f.name)), f.name


def test_bearing_capacity_factors_match_the_tables():
    # Vesic (1973) table: phi = 30 deg -> N_c 30.14, N_q 18.40, N_gamma 22.40
    Nc, Nq, Ng = ext.bearing_capacity_factors(math.radians(30))
    assert (Nc, Nq, Ng) == pytest.approx((30.14, 18.40, 22.40), abs=0.01)
    assert ext.bearing_capacity_factors(0.0)[0] == pytest.approx(math.pi + 2)


def test_bulldozing_vanishes_at_zero_sinkage_and_grows_with_it(paper_soil, tire):
    sc = ext.soil_constants(paper_soil.c, paper_soil.phi, paper_soil.gamma, 1.0)
    z = np.array([0.0, 1e-6, 0.01, 0.05, 0.1])
    R_b = ext.bulldozing_resistance(sc, tire.width, tire.diameter, z)
    assert R_b[0] == 0.0
    assert np.all(np.diff(R_b) > 0)
    assert R_b[1] < 1e-2 * R_b[3]
    # scalar (time-domain) and array calls agree
    assert ext.bulldozing_resistance(sc, tire.width, tire.diameter, 0.05) == pytest.approx(R_b[3])


def test_side_wall_friction_is_the_double_integral(paper_soil):
    sc = ext.soil_constants(paper_soil.c, paper_soil.phi, paper_soil.gamma, 1.0)
    k, n, z0, L = paper_soil.k, paper_soil.n, 0.06, 0.35
    inner = dblquad(lambda zeta, x: k * zeta ** n, 0, L, 0, lambda x: z0 * math.sqrt(x / L))[0]
    assert ext.side_wall_resistance(sc, k, n, z0, L) == pytest.approx(
        2 * sc.wall_friction * inner, rel=1e-8)


def test_slip_sinkage_deepens_the_rut_by_one_plus_s_times_slip(tire):
    soil = terrain.SOILS["loam"].with_(slip_sinkage=0.8)
    only = ModelOptions(slip_sinkage=True)
    r = terrain.solve_wheel(soil, tire, LOAD, 2.5e5, 0.5, model=only)
    paper = terrain.solve_wheel(soil, tire, LOAD, 2.5e5, 0.5)
    assert r.sinkage == paper.sinkage
    assert r.rut_depth == pytest.approx(float(paper.sinkage) * 1.4)
    assert r.compaction_resistance > paper.compaction_resistance


def test_extended_r_is_larger_and_falls_more_with_pressure_as_sinkage_falls(paper_soil, tire):
    p = np.array([7.5e5, 2.5e5, 1.5e5])
    paper = terrain.solve_wheel(paper_soil, tire, LOAD, p, 0.2, model="paper")
    ext_r = terrain.solve_wheel(paper_soil, tire, LOAD, p, 0.2, model="extended")
    assert np.all(ext_r.rolling_resistance > paper.rolling_resistance)
    assert np.all(np.diff(paper.sinkage) < 0)
    fall_paper = paper.rolling_resistance[0] - paper.rolling_resistance[-1]
    fall_ext = ext_r.rolling_resistance[0] - ext_r.rolling_resistance[-1]
    assert fall_ext > fall_paper > 0


def test_unknown_model_is_a_clear_error(tire):
    with pytest.raises(ValueError, match="model = 'fancy' is unknown; valid models: paper"):
        terrain.solve_wheel(terrain.SOILS["loam"], tire, LOAD, 2.5e5, model="fancy")
    assert get_model("extended") is MODELS["extended"]
