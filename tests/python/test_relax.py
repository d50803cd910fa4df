"""erythro.relax: a verified minimum with a small gradient, the program's summary keys, and
Ctrl-C."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import erythro

PER_LINK = {"reference": "per_link"}


@pytest.fixture(scope="module")
def relaxed(biconcave):
    return erythro.relax(biconcave, **PER_LINK)


def test_relax_ends_at_a_verified_minimum(relaxed, biconcave):
    assert relaxed["converged"] and relaxed["minimum"] == "verified"
    assert relaxed["lowest_eigenvalue_pN_per_nm"] > -relaxed["curvature_threshold_pN_per_nm"]
    assert relaxed["vertices"].shape == (500, 3)
    assert np.array_equal(relaxed["triangles"], biconcave.triangles)
    assert [k for k in relaxed if k.endswith("_err")], "the shape's numbers carry error estimates"
    for key in ("diameter_um", "thickness_um", "center_thickness_um", "iterations",
                "stop_reason", "residual_rms_pN", "energy_pN_nm", "stopping"):
        assert key in relaxed
    assert not relaxed["self_intersecting"]


def test_the_relaxed_shape_is_an_equilibrium(relaxed, biconcave):
    e = erythro.Energy(biconcave, **PER_LINK)
    g = e.gradient(relaxed["vertices"])
    g0 = e.gradient()
    assert np.sqrt(np.mean(np.sum(g**2, axis=1))) < 1e-3 * np.sqrt(np.mean(np.sum(g0**2, axis=1)))
    assert e.value(relaxed["vertices"]) < e.value()
    assert relaxed["relaxed"].num_vertices == 500


def test_a_load_stretches_the_cell(relaxed, biconcave):
    # Start from the relaxed shape, as the ramp does.
    start = relaxed["relaxed"]
    pulled = erythro.relax(start, reference_mesh=biconcave, tweezers_force=60, **PER_LINK)
    assert pulled["converged"]
    a0, t0 = erythro.tweezers_diameters(start.vertices, start.vertices)
    a1, t1 = erythro.tweezers_diameters(pulled["vertices"], start.vertices)
    assert a1 > a0 and t1 < t0


def test_residual_rule_and_other_solvers(biconcave):
    r = erythro.relax(biconcave, solver="lbfgs", residual_pN=1e-3, **PER_LINK)
    assert r["solver"] == "lbfgs" and r["residual_rms_pN"] <= 1e-3
    assert r["stopping"]["accuracy"] == 0  # a residual alone replaces the accuracy rule
    with pytest.raises(erythro.Error, match="solver"):
        erythro.relax(biconcave, solver="simplex", **PER_LINK)
    with pytest.raises(erythro.Error, match="max_iterations"):
        erythro.relax(biconcave, max_iterations=1.5, **PER_LINK)


def test_ctrl_c_raises_keyboard_interrupt_and_restores_python_handler():
    # A network big enough that the relaxation outlasts the signal.
    net = erythro.make_network(level=5, vertices=8000, shape="biconcave")
    before = signal.getsignal(signal.SIGINT)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="erythro.relax: interrupted"):  # ours, not Python's
        erythro.relax(net, accuracy=1e-9, tweezers_force=100, **PER_LINK)
    timer.join()
    assert time.monotonic() - t0 < 30
    assert signal.getsignal(signal.SIGINT) is before
    # The interrupt is forgotten: the next call runs.
    assert erythro.relax(erythro.make_network(level=2, vertices=162), **PER_LINK)["converged"]


def test_relax_releases_the_gil(biconcave):
    # Another Python thread runs while the solver does.
    net = erythro.make_network(level=4, vertices=1800, shape="biconcave")
    ticks, done = [0], threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    t0 = time.monotonic()
    erythro.relax(net, tweezers_force=80, coarse_grain=True, **PER_LINK)
    elapsed = time.monotonic() - t0
    done.set()
    t.join()
    # About one tick per ms of the relaxation; holding the GIL would allow a handful.
    assert ticks[0] > 0.2 * elapsed * 1000


def test_sensitivities_match_a_central_difference(biconcave):
    # d(diameter)/dp by the implicit-function theorem against relaxations at p +- h.
    p, h = 7.5, 7.5e-3
    base = erythro.relax(biconcave, sensitivities=["p", "L0"], accuracy=1e-9, p=p, **PER_LINK)
    plus = erythro.relax(biconcave, accuracy=1e-9, p=p + h, **PER_LINK)
    minus = erythro.relax(biconcave, accuracy=1e-9, p=p - h, **PER_LINK)
    fd = (plus["diameter_um"] - minus["diameter_um"]) / (2 * h)
    ift = base["sensitivities"]["p"]["d_diameter_um"]
    assert ift == pytest.approx(fd, rel=1e-4)
    assert set(base["tangents"]) == {"p", "L0"}
    assert base["tangents"]["p"].shape == (500, 3)
    assert "total" in base["sensitivities"]["L0"]["d_energy_pN_nm"]
    with pytest.raises(erythro.Error, match="sensitivities"):
        erythro.relax(biconcave, sensitivities=["persistence"], **PER_LINK)
