"""The compiled per-step contact (terrain.contact_kernel) equals its pure-Python run.

The reference is SoftSoil(..., compiled=False): the same kernel functions run without
the JIT (terrain.jit.pure_python), the contact the other tests check against the steady
state.  Here the compiled run must give the same numbers over random wheel states
(fresh soil and ruts, both tire closures, the paper's and the extended model, standing,
braking, spinning backwards) to 1e-12, the same ContactError messages, and the same tow
test: what numba's compilation may change (integer and float semantics, pow, the error
model) is caught, the law itself is checked against closed forms and the steady state
elsewhere (tests/test_soft_soil.py, tests/test_tire_closure.py).  P(a, y) is checked
against scipy.special.gammainc and against its closed forms at a = 1, 3/2, 2.
"""
import functools
import math

import numpy as np
import pytest
from scipy.special import gammainc

import terrain
from terrain import WheelSetup
from numba.core.dispatcher import Dispatcher

from terrain import contact_kernel
from terrain.contact_kernel import regularized_gamma_p
from terrain.jit import pure_python
from terrain.models import get_model
from terrain.soft_soil import ContactError, SoftSoil

FIELDS = ("normal", "rolling_resistance", "circumferential", "effective_radius", "slip",
          "slip_stiffness", "spin_stiffness", "sinkage", "deflection", "rut_depth",
          "contact_length")
#: front and rear wheel in one track, a third wheel in a track of its own
WHEELS = (("F", 1.0, 4.5), ("R", 1.0, 0.0), ("S", -1.0, 2.0))


def _pair(soil, tire, p=2.5e5, wheels=WHEELS, **kwargs):
    """The same wheels bound compiled and pure Python."""
    setups = [WheelSetup(n, tire, p, y, x) for n, y, x in wheels]
    return tuple(SoftSoil(soil, x_min=-6.0, x_max=20.0, compiled=c, **kwargs).bind(setups)
                 for c in (True, False))


def _outcome(contact, *state):
    """The ContactState of ``state``, or the ContactError's message."""
    try:
        return contact.evaluate(*state)
    except ContactError as err:
        return str(err)


def _assert_same(got, want, rtol=1e-12):
    if isinstance(want, str) or isinstance(got, str):
        assert got == want
        return
    for f in FIELDS:
        np.testing.assert_allclose(getattr(got, f), getattr(want, f), rtol=rtol, atol=0.0,
                                   err_msg=f)


def _random_states(rng, contact, n):
    """n random wheel states around the local soil surface of every wheel: airborne to
    deep, at rest, driving, braking, spinning backwards, reversing."""
    R0 = [w.R0 for w in contact.wheels]
    for _ in range(n):
        x = [float(v) for v in rng.uniform(-5.5, 8.0, len(R0))]
        h1 = [contact.prior_rut_depth(i, x[i]) for i in range(len(R0))]
        z = [R0[i] - 0.6 * h1[i] - float(rng.uniform(-0.02, 0.3)) for i in range(len(R0))]
        vz = [float(v) for v in rng.normal(0.0, 0.05, len(R0))]
        vx, w = [], []
        for _ in R0:
            kind = rng.integers(6)
            v = (0.0, 1e-3, float(rng.uniform(0.0, 3.0)), float(rng.uniform(-1.0, 0.0)),
                 float(rng.uniform(0.0, 0.05)), float(rng.uniform(0.0, 3.0)))[kind]
            omega = (0.0, float(rng.uniform(-0.1, 0.1)), v / 0.6 * float(rng.uniform(0.5, 1.0)),
                     float(rng.uniform(-5.0, 5.0)), float(rng.uniform(-0.2, 0.2)),
                     v / 0.6 * float(rng.uniform(1.0, 3.0)))[kind]
            vx.append(v)
            w.append(omega)
        yield x, z, vz, vx, w


@pytest.mark.parametrize("a", [1.0, 1.1, 1.28, 1.395, 1.5, 1.7, 2.0])
def test_regularized_gamma_p_equals_scipy_over_the_contact_range(a):
    """a = n/2 + 1 in [1, 2] for 0 < n <= 2 (terrain.Soil), y = |s| L / K in
    [1e-2, 1e3] (below it the contact uses the series forms)."""
    y = np.logspace(-2, 3, 400)
    got = np.array([regularized_gamma_p(a, v) for v in y])
    np.testing.assert_allclose(got, gammainc(a, y), rtol=1e-14, atol=0.0)


def test_regularized_gamma_p_equals_its_closed_forms():
    """P(1, y) = 1 - e^-y, P(2, y) = 1 - e^-y (1 + y), P(3/2, y) = erf(sqrt y) -
    2 sqrt(y/pi) e^-y (Abramowitz & Stegun 6.5.13, 6.5.16)."""
    for y in np.logspace(-2, 3, 200):
        assert regularized_gamma_p(1.0, y) == pytest.approx(-math.expm1(-y), rel=2e-15)
        assert regularized_gamma_p(2.0, y) == pytest.approx(
            1.0 - math.exp(-y) * (1.0 + y), rel=2e-15)
        assert regularized_gamma_p(1.5, y) == pytest.approx(
            math.erf(math.sqrt(y)) - 2.0 * math.sqrt(y / math.pi) * math.exp(-y), rel=2e-15)
    assert regularized_gamma_p(1.5, 0.0) == 0.0


@pytest.mark.parametrize("closure", ["soft-soil", "stiffness"])
@pytest.mark.parametrize("model", ["paper", "extended",
                                   get_model("extended", "bekker", multipass=True)],
                         ids=["paper", "extended", "extended+bekker+multipass"])
def test_compiled_equals_python_over_random_states(paper_soil, tire, closure, model):
    compiled, python = _pair(paper_soil, tire, closure=closure, model=model)
    rng = np.random.default_rng(9)
    # ruts left by the front wheel, from none to 25 cm (both reloading branches)
    ruts = np.where(rng.uniform(size=compiled.cells) < 0.2, 0.0,
                    rng.uniform(0.0, 0.25, compiled.cells))
    ruts[compiled._cell(0, 4.5):] = 0.0          # fresh soil ahead of the front wheel
    for c in (compiled, python):
        c.layers[0][:] = ruts
    kinds = set()
    for state in _random_states(rng, compiled, 300):
        got, want = _outcome(compiled, *state), _outcome(python, *state)
        _assert_same(got, want)
        if isinstance(want, str):
            kinds.add("error")
            continue
        kinds.update("rut" if d > 0 else "fresh" for d in
                     (compiled.prior_rut_depth(i, state[0][i]) for i in range(3)))
        kinds.update("airborne" for n in want.normal if n == 0.0)
        kinds.update("braking" for s in want.slip if s < 0.0)
        compiled.commit(state[0], got)
        python.commit(state[0], want)
    np.testing.assert_allclose(compiled.layers, python.layers, rtol=1e-12, atol=0.0)
    assert kinds >= {"rut", "fresh", "airborne", "braking"}


def test_compiled_equals_python_at_rest_and_spinning_in_place(tire):
    """The static limit of R at rest and a wheel spinning at standstill."""
    compiled, python = _pair(terrain.SOILS["loam"], tire)
    z = [w.R0 - 0.08 for w in compiled.wheels]
    for vx, w in (([0.0] * 3, [0.0] * 3), ([0.0] * 3, [3.0, 0.01, -2.0]),
                  ([0.02, 0.0, -0.01], [0.01, 0.03, 0.0])):
        _assert_same(compiled.evaluate([4.5, 0.0, 2.0], z, [0.0] * 3, vx, w),
                     python.evaluate([4.5, 0.0, 2.0], z, [0.0] * 3, vx, w))


def test_the_same_contact_errors_name_the_same_wheel(tire):
    compiled, python = _pair(terrain.SOILS["loam"], tire)
    for x, z in (([0.0, 0.0, 25.0], [0.5, 0.5, 0.5]), ([0.0, 0.0, 0.0], [0.5, -0.1, 0.5])):
        msg = _outcome(compiled, x, z, [0.0] * 3, [1.0] * 3, [2.0] * 3)
        assert msg == _outcome(python, x, z, [0.0] * 3, [1.0] * 3, [2.0] * 3)
        assert msg.startswith("wheel S: x = 25.000 m is off") or msg.startswith(
            "wheel R: penetration")
    with pytest.raises(ContactError, match="wheel F: x = -7.000 m is off the recorded track"):
        compiled.commit([-7.0, 0.0, 0.0], compiled.evaluate(
            [0.0] * 3, [0.5] * 3, [0.0] * 3, [1.0] * 3, [2.0] * 3))


def test_slip_sinkage_digging_in_is_the_same_error(tire):
    """The soil of tests/test_extended.py that slip-sinkage digs to the axle."""
    soil = terrain.Soil(k=1.0e4, n=0.3, c=0.0, phi=math.radians(45.0), K=0.02)
    compiled, python = _pair(soil, tire, wheels=(("F", 1.0, 0.0),), model="extended")
    state = ([0.0], [tire.diameter / 2 - 0.4], [0.0], [0.0], [3.0])
    msg = _outcome(compiled, *state)
    assert msg == _outcome(python, *state)
    assert msg.startswith("wheel F: slip-sinkage dug the rut to")


def test_set_wheel_soil_refreshes_the_compiled_parameters(tire):
    """A wheel moved onto sand evaluates as a wheel bound on sand from the start."""
    loam, sand = terrain.SOILS["loam"], terrain.SOILS["sand"]
    compiled, python = _pair(loam, tire)
    on_sand, _ = _pair(sand, tire)
    state = ([4.5, 0.0, 2.0], [w.R0 - 0.07 for w in compiled.wheels], [0.0] * 3, [1.0] * 3,
             [2.2] * 3)
    before = compiled.evaluate(*state)
    for c in (compiled, python):
        c.set_wheel_soil(2, sand)
    after, ref = compiled.evaluate(*state), on_sand.evaluate(*state)
    _assert_same(after, python.evaluate(*state))
    assert after.normal[2] == pytest.approx(ref.normal[2], rel=1e-12)   # warm starts differ
    assert after.normal[2] != pytest.approx(before.normal[2], rel=1e-3)
    assert after.circumferential[:2] == before.circumferential[:2]


class _SoilByX(terrain.soft_soil.SoftSoilContact):
    """A terrain whose soil changes along the track (sand from x = 1 m on), through the
    seam SoftSoilContact.set_wheel_soil, as a subclass calls it."""

    def evaluate(self, x, *state):
        for i, xi in enumerate(x):
            self.set_wheel_soil(i, terrain.SOILS["sand" if xi > 1.0 else "loam"])
        return super().evaluate(x, *state)


def test_a_subclass_changing_the_soil_along_the_track_is_the_same_compiled(tire):
    setups = [WheelSetup(n, tire, 2.5e5, y, x) for n, y, x in WHEELS]
    compiled, python = (_SoilByX(SoftSoil(terrain.SOILS["loam"], x_min=-6.0, x_max=20.0,
                                          compiled=c), setups) for c in (True, False))
    rng = np.random.default_rng(3)
    seen = set()
    for state in _random_states(rng, compiled, 100):
        got, want = _outcome(compiled, *state), _outcome(python, *state)
        _assert_same(got, want)
        seen.update(w.soil.name for w in compiled.wheels)
        if not isinstance(want, str):
            compiled.commit(state[0], got)
            python.commit(state[0], want)
    assert seen == {"loam", "sand"}


def test_the_reference_runs_no_compiled_code():
    """Every function the pure-Python run of evaluate_all and commit_all can reach (by
    the names their code uses) is a plain Python function, none a numba kernel."""
    ns = pure_python(contact_kernel)
    seen, todo, plain = set(), [ns.evaluate_all, ns.commit_all], 0
    while todo:
        f = todo.pop()
        if id(f) in seen:
            continue
        seen.add(id(f))
        for name in f.__code__.co_names:
            value = f.__globals__.get(name)
            assert not isinstance(value, Dispatcher), name
            if callable(value) and hasattr(value, "__code__"):
                plain += 1
                todo.append(value)
    assert plain >= 10     # the split, its Newton, the laws of sinkage, resistance, shear


def test_the_rut_record_is_an_array_written_in_place(tire):
    """layers[wheel][cell] reads and writes the record the kernel uses."""
    compiled, _ = _pair(terrain.SOILS["loam"], tire)
    cell = compiled._cell(1, 0.0)
    compiled.layers[0][cell] = 0.05
    assert compiled.prior_rut_depth(1, 0.0) == 0.05
    st = compiled.evaluate([4.5, 0.0, 2.0], [0.5] * 3, [0.0] * 3, [1.0] * 3, [2.0] * 3)
    assert st.rut_depth[1] > 0.05
    x, depth = compiled.rut_profile(0)
    assert depth[cell] == 0.05 and x[cell] == pytest.approx(0.0, abs=1e-12)


class _Recording(SoftSoil):
    """The Python reference, recording every evaluate and commit of its contact."""

    def bind(self, wheels):
        contact = super().bind(wheels)
        evaluate, commit = contact.evaluate, contact.commit
        self.wheels, self.calls = list(wheels), []

        def recorded_evaluate(*state):
            if not self.calls:
                self.initial_layers = contact.layers.copy()     # after the drive-in
            st = evaluate(*state)
            self.calls.append(("evaluate", [list(v) for v in state], st))
            return st

        def recorded_commit(x, st):
            self.calls.append(("commit", list(x), st))
            commit(x, st)

        contact.evaluate, contact.commit = recorded_evaluate, recorded_commit
        return contact


@pytest.fixture(scope="module")
def drive_off():
    """The first 4 s of the default tow test (drive-off on loam, 7.5 bar), compiled and
    in Python; the Python run records its contact calls."""
    from scenarios.tow_test import TowTestSettings, run_tow_test
    settings = TowTestSettings(soil=terrain.SOILS["loam"], inflation=7.5e5, max_time=4.0)
    with pytest.MonkeyPatch.context() as mp:
        grounds = []

        def recording(*args, **kwargs):
            grounds.append(_Recording(*args, compiled=False, **kwargs))
            return grounds[-1]

        mp.setattr(terrain, "SoftSoil", recording)
        python = run_tow_test(settings, progress=False)
        mp.setattr(terrain, "SoftSoil", functools.partial(SoftSoil, compiled=True))
        compiled = run_tow_test(settings, progress=False)
    return compiled, python, grounds[0]


def test_every_contact_call_of_a_tow_test_is_the_same_compiled(drive_off):
    """Replayed through the compiled contact, the Python run's wheel states give the
    same contact states to 1e-12 and the same ruts."""
    ground = drive_off[2]
    contact = SoftSoil(ground.soil, x_min=ground.x_min, x_max=ground.x_max,
                       model=ground.options, closure=ground.closure).bind(ground.wheels)
    contact.layers[:] = ground.initial_layers
    evaluations = 0
    for kind, args, want in ground.calls:
        if kind == "evaluate":
            _assert_same(contact.evaluate(*args), want)
            evaluations += 1
        else:
            contact.commit(args, want)
    assert evaluations > 700                        # 4 s in 5 ms steps, some twice
    assert np.max(contact.layers) > 0.05            # it drove in ruts


def test_the_tow_test_is_the_same_compiled_and_in_python(drive_off):
    """Every logged column of the whole run equal to 1e-4 of its range: the run
    amplifies rounding (Exudyn's Newton stops at a tolerance, the rear slip is a
    small difference), a 2e-16 relative change of phi2 alone moves the rear slip by
    7e-5 of its range (measured); a wrong rut or force would move it by percents."""
    got, want, _ = drive_off
    assert got.log.keys() == want.log.keys()
    for key, col in want.log.items():
        col = np.asarray(col, dtype=float)
        scale = float(np.nanmax(np.abs(col))) if np.any(np.isfinite(col)) else 0.0
        np.testing.assert_allclose(got.log[key], col, rtol=0.0, atol=1e-4 * scale,
                                   err_msg=key)
    assert np.max(want.log["speed"]) > 0.5          # the truck drove off: a real test


def test_a_following_wheel_reads_the_rut_under_its_contour():
    """The rut a following wheel reloads is the mean of the record over its contour,
    the cells from its centre to the entry point L ahead (docs/model.md sec. 7.3),
    L = sqrt(d0 (D - d0)), d0 = r0 - height - h(centre).  A rut stepping from 7 to
    8 cm at cell 100, D = 1.25 m, d0 = 0.05 m: L = sqrt(0.05 * 1.2) = 0.245 m, 24
    cells of 1 cm ahead, 25 read; a centre at cell 90 reads 10 cells of 7 cm and 15 of
    8 cm, 7.6 cm; a wheel off the ground reads its centre's cell; at the end of the
    record the window is cut."""
    from terrain.contact_kernel import G_CELL_SIZE, G_CELLS, SETTINGS, rut_under_contour
    cells = 200
    g = np.zeros(SETTINGS)
    g[G_CELL_SIZE], g[G_CELLS] = 0.01, cells
    layer = np.where(np.arange(cells) < 100, 0.07, 0.08)
    D = 1.25
    r0 = 0.5 * D
    height = r0 - 0.07 - 0.05
    assert rut_under_contour(layer, 90, height, r0, D, g) == pytest.approx(0.076, abs=1e-12)
    assert rut_under_contour(layer, 70, height, r0, D, g) == pytest.approx(0.07, abs=1e-12)
    assert rut_under_contour(layer, 90, r0, r0, D, g) == 0.07          # off the ground
    assert rut_under_contour(layer, 190, r0 - 0.08 - 0.05, r0, D, g) == pytest.approx(0.08)
