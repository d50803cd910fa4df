"""erythro.Energy and erythro.energy: the program's numbers, and the physics' invariants
(gradient and Hessian against finite differences, symmetry, the low-rank parts)."""
import json
import subprocess

import numpy as np
import pytest
import scipy.sparse

import erythro

# The per-link reference: each link stress-free at its length, so a coarse network fits the
# model (the scale check then looks at the area, a red cell's).
PER_LINK = {"reference": "per_link"}


def test_energy_matches_the_program(biconcave_file, program):
    if program is None:
        pytest.skip("the erythro program is not built")
    args = [program, "energy", str(biconcave_file), "--reference", "per_link", "--k-bend", "300",
            "--tweezers-force", "50"]
    expected = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    got = erythro.energy(biconcave_file, k_bend=300, tweezers_force=50, **PER_LINK)
    assert got.keys() == expected.keys()
    assert got["mesh"] == str(biconcave_file)
    assert _flatten(got) == pytest.approx(_flatten(expected), rel=1e-12, abs=1e-9)


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, prefix + k + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[prefix + k] = float(v)
    return out


@pytest.fixture(scope="module")
def loaded(biconcave):
    """Every term on (the constraints too, away from their targets) and a tweezers load."""
    return erythro.Energy(biconcave, tweezers_force=40, area=1.3e8, volume=9.0e7, **PER_LINK)


def _perturbed(energy, scale=20.0, seed=3):
    rng = np.random.default_rng(seed)
    return energy.vertices + scale * rng.standard_normal(energy.vertices.shape)


def test_every_term_is_active_and_sums_to_the_total(loaded):
    assert set(loaded.active_terms) == {"wlc", "plaquette", "bending", "surface", "volume", "load"}
    x = _perturbed(loaded)
    terms = loaded.terms(x)
    parts = sum(terms[t] for t in ("wlc", "plaquette", "bending", "surface", "volume", "load"))
    assert terms["total"] == pytest.approx(parts, rel=1e-12)
    assert loaded.value(x) == pytest.approx(terms["total"], rel=1e-14)


def test_gradient_matches_finite_differences_of_the_value(loaded):
    x = _perturbed(loaded)
    g = loaded.gradient(x)
    assert g.shape == x.shape
    d = np.random.default_rng(5).standard_normal(x.shape)
    h = 1e-2
    fd = (loaded.value(x + h * d) - loaded.value(x - h * d)) / (2 * h)
    assert fd == pytest.approx(np.sum(g * d), rel=1e-6)


def test_hessian_matches_finite_differences_of_the_gradient(loaded):
    x = _perturbed(loaded)
    H = loaded.hessian(x)
    n = 3 * loaded.num_vertices
    assert isinstance(H, scipy.sparse.csr_matrix) and H.shape == (n, n)
    d = np.random.default_rng(7).standard_normal(x.shape)
    h = 1e-3
    fd = (loaded.gradient(x + h * d) - loaded.gradient(x - h * d)) / (2 * h)
    Hd = H @ d.reshape(-1)
    assert np.linalg.norm(Hd - fd.reshape(-1)) <= 1e-6 * np.linalg.norm(Hd)


def test_hessian_is_symmetric_and_its_parts_add_up(loaded):
    x = _perturbed(loaded)
    H = loaded.hessian(x)
    assert abs(H - H.T).max() <= 1e-12 * abs(H).max()
    S, U, C = loaded.hessian_parts(x)
    assert U.shape[0] == H.shape[0] and C.shape == (U.shape[1], U.shape[1]) and U.shape[1] >= 2
    full = S.toarray() + U @ C @ U.T
    assert np.abs(full - H.toarray()).max() <= 1e-12 * abs(H).max()


def test_convex_hessian_is_positive_semidefinite(loaded):
    x = _perturbed(loaded)
    eig = np.linalg.eigvalsh(loaded.hessian(x, kind="convex").toarray())
    assert eig.min() >= -1e-9 * eig.max()


def test_outside_the_domain(loaded):
    x = loaded.vertices.copy()
    x[1] = x[0]  # a link of length 0 and plaquettes of zero area
    assert not loaded.feasible(x)
    assert loaded.value(x) == float("inf")
    with pytest.raises(erythro.Error, match="outside the energy's domain"):
        loaded.gradient(x)


def test_positions_must_have_one_row_per_vertex(loaded):
    with pytest.raises(erythro.Error, match="rows"):
        loaded.value(np.zeros((3, 3)))


def test_report_of_a_mesh_object_equals_that_of_its_file(biconcave, biconcave_file):
    a = erythro.energy(biconcave, **PER_LINK)
    b = erythro.energy(biconcave_file, **PER_LINK)
    del b["mesh"]
    assert _flatten(a) == pytest.approx(_flatten(b), rel=1e-12)


def test_a_bad_file_names_itself(tmp_path):
    bad = tmp_path / "broken.off"
    bad.write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(erythro.Error, match="broken.off"):
        erythro.energy(bad)
    assert issubclass(erythro.Error, ValueError)


def test_a_mesh_at_the_wrong_scale_is_refused(biconcave_file):
    # The global reference: links of about 500 nm against L0 = 75 nm.
    with pytest.raises(erythro.Error, match="L0"):
        erythro.energy(biconcave_file)
    # ... which coarse-graining fits.
    report = erythro.energy(biconcave_file, coarse_grain=True)
    assert np.isfinite(report["energy_pN_nm"]["total"])


def test_parameters_out_of_range_or_unknown_raise(biconcave):
    with pytest.raises(erythro.Error, match="k_bend"):
        erythro.Parameters(k_bend=-1)
    with pytest.raises(erythro.Error, match="k_bendd"):
        erythro.Parameters(k_bendd=1)
    with pytest.raises(erythro.Error, match=r"link.law"):
        erythro.Parameters(link_law="spring")
    with pytest.raises(erythro.Error, match="k_bend"):
        erythro.energy(biconcave, k_bend=-5, **PER_LINK)


def test_parameters_presets_and_keywords():
    p = erythro.Parameters(preset="deflation", k_bend=300, link_law="fene").to_dict()
    assert p["k_bend_kBT"] == 300 and p["link_law"] == "fene"
    assert p["p_nm"] == pytest.approx(0.075 * 75)  # the deflation preset's p
    t = erythro.Parameters().to_dict()
    assert t["k_bend_kBT"] == 200 and t["theta0_deg"] == 1
    # Keywords over a Parameters object.
    e = erythro.Energy(erythro.make_network(level=2, vertices=162, shape="sphere"),
                       erythro.Parameters(k_bend=300), theta0=0, **PER_LINK)
    assert e.parameters["k_bend_kBT"] == 300 and e.parameters["theta0_deg"] == 0


def test_mesh_arrays_and_files_round_trip(biconcave, tmp_path):
    v, t = biconcave.vertices, biconcave.triangles
    assert v.shape == (500, 3) and v.dtype == np.float64
    assert t.shape == (biconcave.num_triangles, 3)
    m = erythro.Mesh(v, t)
    assert np.array_equal(m.vertices, v) and np.array_equal(m.triangles, t)
    for ext in ("ply", "off", "vtp"):
        path = tmp_path / f"m.{ext}"
        erythro.write_mesh(path, m)
        r = erythro.read_mesh(path)
        assert np.allclose(r.vertices, v, rtol=1e-15, atol=0) and r.num_triangles == m.num_triangles
    um = erythro.read_mesh(tmp_path / "m.ply", mesh_units="um")
    assert np.allclose(um.vertices, 1000 * v)
    with pytest.raises(erythro.Error, match="integer"):
        erythro.Mesh(v, t.astype(float))
    with pytest.raises(erythro.Error):
        erythro.Mesh(v, t[:-1])  # no longer closed


def test_networks():
    s = erythro.sphere_network(3, 500, seed=2)
    assert s.num_vertices == 500 and s.num_links == 3 * 500 - 6
    assert erythro.make_network(level=3, vertices=500, shape="sphere").area_nm2 == pytest.approx(
        4 * np.pi * 3270.0**2, rel=0.05)


def test_parameter_keys_are_the_keywords():
    keys = {k["key"]: k for k in erythro.parameter_keys()}
    for key in ("preset", "k_bend", "theta0", "link_law", "reference", "scale_inplane"):
        assert key in keys and keys[key]["help"]
    # Every numeric key is accepted as a keyword (a value in range for each).
    assert erythro.Parameters(k_bend=100, theta0=2, L0=80).to_dict()["L0_nm"] == 80
