"""scripts/plot.py resolution: the Eq. 17 thresholds of several deflate runs against N (the
statistics of docs/studies.md, "The resolution study's answer")."""
import importlib.util
import json
import math

import pytest

from conftest import ROOT


def plot_module():
    spec = importlib.util.spec_from_file_location("plot", ROOT / "scripts" / "plot.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_run(directory, vertices, change_kBT, cup_fold_kBT=None):
    """A deflation.json with only what the resolution plot reads."""
    def found(k):
        return {"found": True, "k_bend_kBT": k, "kappa_J": k * 1.2e-21, "lambda": k * 8e-7}
    c = {"branches": {}, "shape_transition": found(change_kBT),
         "stability_loss": {"found": False}, "energy_crossing": {"found": False},
         "stomatocyte_stability_loss": found(cup_fold_kBT) if cup_fold_kBT else {"found": False}}
    directory.mkdir()
    (directory / "deflation.json").write_text(json.dumps({"vertices": vertices,
                                                          "critical_eq17": c}))


def test_a_threshold_linear_in_the_link_length_extrapolates_to_its_limit(tmp_path):
    # Two networks per level, 10 kBT either side of 1500 + 4000 N^(-1/2): the limit is 1500.
    for n in (100, 400, 1600):
        line = 1500 + 4000 / math.sqrt(n)
        write_run(tmp_path / ("%d_a" % n), n, line - 10, cup_fold_kBT=100)
        write_run(tmp_path / ("%d_b" % n), n, line + 10)
    (tmp_path / "not_a_run").mkdir()
    plot_module().resolution(str(tmp_path))
    summary = json.loads((tmp_path / "resolution.json").read_text())
    limit = summary["limit"]
    assert limit["limit_kBT"] == pytest.approx(1500, abs=1e-9)
    assert limit["chi2"] == pytest.approx(0, abs=1e-12)
    assert limit["kappa_J"] == pytest.approx(1500 * 1.2e-21)
    # sd sqrt(200) at each level: the limit's error is that of a line fitted to three means.
    h = [n ** -0.5 for n in (100, 400, 1600)]
    hx = sum(h) / 3
    sxx = sum((x - hx) ** 2 for x in h)
    assert limit["error_kBT"] == pytest.approx(math.sqrt(100 * (1 / 3 + hx ** 2 / sxx)))
    # 400 to 1600 vertices: 4000 (1/40 - 1/20) = -100 kBT, pooled sd sqrt(200), 2 dof.
    step = summary["step"]
    assert step["step_kBT"] == pytest.approx(-100)
    assert step["t"] == pytest.approx(-100 / math.sqrt(200))
    assert step["ci95_kBT"][1] - step["step_kBT"] == pytest.approx(4.303 * math.sqrt(200),
                                                                   rel=1e-3)
    assert (tmp_path / "resolution.png").stat().st_size > 0
    table = (tmp_path / "resolution.md").read_text()
    assert "| 1600 | 2 | 1600.0 ± 14.1 (2: 1590.0, 1610.0) | none | 100.0 (1) | none |" in table


def test_no_runs_is_an_error_naming_the_directory(tmp_path):
    with pytest.raises(SystemExit, match=str(tmp_path)):
        plot_module().resolution(str(tmp_path))
