"""erythro: the mechanics of the red blood cell's spectrin network (Li, Dao, Lim & Suresh,
Biophys. J. 88:3707, 2005), from Python.

Units as everywhere in erythro: lengths in nm, forces in pN, energies in pN nm; cell sizes in
the results in um. Vertices are (N, 3) float64 arrays, triangles (M, 3) integer arrays.
Meshes go in as an erythro.Mesh, a file's path (.off, .ply, .obj, .stl, .vtk, .vtp; nm unless
mesh_units says otherwise) or a (vertices, triangles) pair. Parameters of Eq. 1 are keywords
named as the keys of a scene file's [parameters] table (parameter_keys()). Errors raise
erythro.Error (a ValueError) with the command line's messages. docs/python.md has the whole
API.
"""

import os as _os

from ._erythro import (  # noqa: F401  (re-exported)
    Error,
    Mesh,
    Parameters,
    make_network,
    paper_network,
    parameter_keys,
    sphere_network,
    tweezers_diameters,
)
from . import _erythro

Error.__module__ = "erythro"  # as users name it

__all__ = [
    "Error", "Mesh", "Parameters", "Energy", "energy", "relax", "tweezers_ramp", "calibrate",
    "deflation", "md", "md_check", "generate", "fig4", "read_mesh", "write_mesh", "parameter_keys",
    "paper_network", "sphere_network", "make_network", "tweezers_diameters", "read_experiment",
    "MILLS2004",
]

#: Mills et al. (2004) optical-tweezers data (the file `erythro stretch` compares with).
MILLS2004 = _os.path.join(_os.path.dirname(__file__), "data", "mills2004_tweezers.csv")


def _units(mesh_units, scale_to_area_um2, skip_scale_check):
    return {"mesh_units": mesh_units, "scale_to_area_um2": scale_to_area_um2,
            "skip_scale_check": skip_scale_check}


def read_mesh(path, mesh_units=None, scale_to_area_um2=None):
    """Reads a mesh file (validated) and returns an erythro.Mesh in nm: the file's
    coordinates times the unit's factor (mesh_units "nm", "um" or "m"; default nm), or scaled
    so that the total area is scale_to_area_um2 (um^2), for dimensionless meshes."""
    return _erythro._read_mesh(_os.fspath(path), _units(mesh_units, scale_to_area_um2, False))


def write_mesh(path, mesh):
    """Writes a Mesh (nm) in the format of the path's extension, atomically."""
    mesh.write(_os.fspath(path))


def read_experiment(path=MILLS2004):
    """Optical-tweezers data (CSV: force_pN, axial_um, axial_err_um, transverse_um,
    transverse_err_um) as a list of dicts with those keys."""
    return _erythro._read_experiment(_os.fspath(path))


class Energy(_erythro._Energy):
    """The free energy of Eq. 1 on a network, with optional optical-tweezers dead loads.

    Energy(mesh, parameters=None, *, reference_mesh=None, tweezers_force=0.0, coarse_grain=False,
           mesh_units=None, scale_to_area_um2=None, skip_scale_check=False, **keywords)

    mesh: an erythro.Mesh, a path or a (vertices, triangles) pair; its vertices are the
      positions used when a method's x is None.
    parameters: an erythro.Parameters; keywords (scene keys: k_bend=300, preset="deflation",
      reference="per_link", ...) are applied over it.
    reference_mesh: the reference geometry (desired area and volume; with the parameter
      reference="per_link" every link's rest length): a Mesh, a path or an (N, 3) array [the
      mesh itself].
    tweezers_force: total force F (pN) on the 5% of vertices at largest and smallest x
      (+F/N+ and -F/N- along x) [0: no load].
    coarse_grain: scale the parameters to the network's mean link length
      (Parameters::coarse_grained, docs/model.md) [False].
    mesh_units, scale_to_area_um2, skip_scale_check: as for read_mesh; a network read from a
      file or given must fit the model's scale (docs/cli.md, "Mesh units and the scale check")
      unless skip_scale_check.

    Methods (x: an (N, 3) array in nm, or None for the mesh's vertices):
      value(x) -> float, total energy (pN nm); inf outside the energy's domain.
      terms(x) -> dict: wlc, plaquette, bending, surface, volume, load, total (pN nm).
      gradient(x) -> (N, 3) array, dF/dx (pN).
      hessian(x, kind="exact") -> scipy.sparse.csr_matrix (3N, 3N), pN/nm, coordinates
        ordered x0, y0, z0, x1, ...: the whole Hessian S + U C U^T, the global terms' low-rank
        part included (dense where they are on; refused above about 6,000 rows: use
        hessian_parts). kind="convex": the positive semi-definite approximation Newton uses
        far from a minimum.
      hessian_parts(x, kind="exact") -> (S, U, C): S the sparse part (csr, both triangles), U
        (3N, k) and C (k, k) the low-rank part, H = S + U @ C @ U.T.
      feasible(x) -> bool.
      report(x) -> dict: what `erythro energy` prints.
    Properties: mesh, vertices, reference, num_vertices, parameters (dict), area_desired_nm2,
      volume_desired_nm3, active_terms, loads ((vertex indices, (n, 3) forces in pN)).
    """

    def __init__(self, mesh, parameters=None, *, reference_mesh=None, tweezers_force=0.0,
                 coarse_grain=False, mesh_units=None, scale_to_area_um2=None,
                 skip_scale_check=False, **keywords):
        options = {"parameters": parameters, "reference_mesh": _mesh_arg(reference_mesh),
                   "tweezers_force": float(tweezers_force), "coarse_grain": bool(coarse_grain)}
        options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
        super().__init__(_mesh_arg(mesh), options, keywords)


def _mesh_arg(mesh):
    return _os.fspath(mesh) if isinstance(mesh, _os.PathLike) else mesh


def energy(mesh, parameters=None, **keywords):
    """The `erythro energy MESH` report as a dict: energy by term (pN nm), area, volume,
    counts, force residual, "mesh" (for a path) and the mesh-unit keys. Takes Energy's
    arguments."""
    return Energy(mesh, parameters, **keywords).report()


def relax(mesh, parameters=None, *, solver="newton", accuracy=None, residual_pN=None,
          decrement_kBT=None, verify=None, reference_mesh=None, tweezers_force=0.0,
          coarse_grain=False, newton="trust-region", residual_max_pN=None, energy_rel=None,
          max_iterations=None, time_limit_s=None, lbfgs_memory=None, sensitivities=None,
          progress=False, mesh_units=None, scale_to_area_um2=None, skip_scale_check=False,
          **keywords):
    """Relaxes a network to its equilibrium shape under Eq. 1 (and the tweezers load), with the
    certified ending of `erythro relax` (docs/cli.md, "Stopping and certification").

    solver: "newton" (CHOLMOD), "lbfgs" (NLopt; cannot be interrupted mid-run), "fire" or
      "cgmd". newton: "trust-region" or "levenberg-marquardt".
    Stopping: accuracy (relative error estimate of the shape's numbers) [1e-4]; residual_pN
      (RMS force, pN; alone, instead of accuracy); decrement_kBT; verify [True];
      residual_max_pN, energy_rel, max_iterations [10000], time_limit_s, lbfgs_memory [10]:
      the keys of `erythro relax`'s settings table (docs/cli.md), checked by it.
    sensitivities: parameter names (docs/model.md, "Sensitivities": "p", "L0", "k_bend", ...,
      "force" with tweezers_force) whose derivatives of the shape's observables and of each
      energy term the result's "sensitivities" gives at a verified minimum, per unit of the
      flag; "tangents" then maps each name to dx/dtheta, (N, 3) nm per unit.
    Other arguments as for Energy; progress prints the solver's lines on stderr.

    Returns the `erythro relax` summary.json as a dict (energy by term, solver report:
    converged, minimum ("verified", "saddle", "unverified"), lowest_eigenvalue_pN_per_nm,
    iterations, estimates; shape metrics in um; stopping), with "vertices" (N, 3) nm,
    "triangles" and "relaxed" (an erythro.Mesh). Ctrl-C raises KeyboardInterrupt.
    """
    options = {"parameters": parameters, "solver": solver, "accuracy": accuracy,
               "residual_pN": residual_pN, "decrement_kBT": decrement_kBT, "verify": verify,
               "reference_mesh": _mesh_arg(reference_mesh),
               "tweezers_force_pN": float(tweezers_force),
               "coarse_grain": bool(coarse_grain), "newton": newton,
               "residual_max_pN": residual_max_pN, "energy_rel": energy_rel,
               "max_iterations": max_iterations, "time_limit_s": time_limit_s,
               "lbfgs_memory": lbfgs_memory, "sensitivities": sensitivities,
               "progress": bool(progress)}
    options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
    return _erythro._relax(_mesh_arg(mesh), options, keywords)


def tweezers_ramp(mesh=None, parameters=None, *, scene=None, reference_mesh=None, level=None,
                  vertices=None, seed=None, shape=None, coarse_grain=None, force_max_pN=None,
                  steps=None, snapshots_pN=None, solver=None, accuracy=None, residual_pN=None,
                  decrement_kBT=None, verify=None, experiment=None, sensitivities=None,
                  out=None, resume=False, progress=False, mesh_units=None,
                  scale_to_area_um2=None, skip_scale_check=None, **keywords):
    """The optical-tweezers force ramp of `erythro stretch` (paper Figs. 6-8): F from 0 to
    force_max_pN [200] in `steps` [10] quasi-static Newton steps on the 5% of vertices at each
    end along x, each step a certified equilibrium.

    The network: `mesh` (a Mesh or a path; reference_mesh its reference geometry), else the
    scene's [network], else generated: level [6], vertices [28673], seed [1], shape
    ["biconcave"] (stress-free where it starts: reference="per_link" unless given), and
    coarse-grained to its mean link when that is off L0 by more than 5% (coarse_grain
    overrides). scene: a stretch scene file (e.g. studies/scenes/fig8.toml); keywords override
    its keys, which have the same names ([stretch] force_max_pN, steps, ...; [parameters]).
    experiment: a tweezers CSV (e.g. erythro.MILLS2004) to compare with. out: a directory
    for tweezers.csv, snapshots and the checkpoint (resume=True continues an interrupted ramp
    there) [a temporary one]. Stopping as for relax. sensitivities: parameter names, as for
    relax: every step's "sensitivities" then has d_axial_um, d_transverse_um and d_width_um
    per unit of each.

    Returns a dict: "curve" (numpy arrays force_pN, axial_um, axial_err_um, transverse_um,
    transverse_err_um), "steps" (per step: the relax summary with force and diameters),
    "converged", "parameters", "network", "snapshots" {F: (N, 3) vertices}, "start" (Mesh),
    "triangles", and "experiment" (the comparison) when given. Ctrl-C raises
    KeyboardInterrupt (with `out`, the steps done are in its checkpoint).
    """
    options = dict(scene=scene, mesh=_mesh_arg(mesh), reference_mesh=_mesh_arg(reference_mesh),
                   level=level, vertices=vertices, seed=seed, shape=shape,
                   coarse_grain=coarse_grain, force_max_pN=force_max_pN, steps=steps,
                   snapshots_pN=snapshots_pN, solver=solver, accuracy=accuracy,
                   residual_pN=residual_pN, decrement_kBT=decrement_kBT, verify=verify,
                   experiment=experiment, sensitivities=sensitivities,
                   out=_path_or_none(out), resume=bool(resume),
                   progress=bool(progress), parameters=parameters)
    options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
    return _erythro._tweezers_ramp(options, keywords)


def calibrate(mesh=None, parameters=None, *, scene=None, reference_mesh=None, level=None,
              vertices=None, seed=None, shape=None, coarse_grain=None, fit=None, lower=None,
              upper=None, prior_sd=None, experiment=None, heldout=None, steps=None,
              max_iterations=None, tolerance=None, chi2_tolerance=None, presolve_levels=None,
              method=None, transverse=None, accuracy=None, residual_pN=None,
              decrement_kBT=None, verify=None, out=None, progress=False, mesh_units=None,
              scale_to_area_um2=None, skip_scale_check=None, **keywords):
    """The calibration of `erythro calibrate`: model parameters fitted to optical-tweezers data
    by weighted least squares over the diameters (Levenberg-Marquardt, Ceres, on the
    implicit-function Jacobian of each force ramp), with the Laplace covariance and a held-out
    prediction.

    fit: the model parameters fitted (the [calibrate] key `parameters`, the program's --fit)
    [["p", "lmax_ratio"]], started at the parameter keywords' values (p=..., lmax_ratio=...;
    the tweezers preset). lower, upper, prior_sd: one per fitted parameter [positive,
    unbounded, no priors]. experiment: the tweezers CSV fitted; heldout: one predicted, never
    fitted. steps [12]: load steps of each ramp, up to the data's largest force.
    max_iterations [20], tolerance [1e-4], chi2_tolerance [0.01: stop where the Gauss-Newton
    step would lower chi2 by less; 0: off], presolve_levels [none: icosahedron levels of
    coarser networks fitted first, each from the last one's optimum], method
    ["levenberg_marquardt" or "bobyqa"].
    transverse ["width": the projected width in the image plane, as the microscope sees it, or
    "paper": the paper's D_T]: the model's transverse diameter compared with the data. The
    network and `scene` (a calibrate scene, e.g. studies/scenes/calibrate_mills.toml; keywords
    override its keys) as for tweezers_ramp; stopping as for relax. out: a directory for
    calibration.json, calibration.csv and ramp/ [a temporary one].

    Returns calibration.json as a dict ("parameters": per fitted one value, sd, start, unit,
    lower, upper; "correlation", "fisher_relative", "chi2", "converged", "message", "fit",
    "heldout", "ramps", "wall_s", ...) with "curve" (numpy arrays of calibration.csv: force_pN,
    axial_um, axial_sd_um, transverse_um, transverse_sd_um). A fit that does not converge is
    returned with converged False. Ctrl-C raises KeyboardInterrupt.
    """
    if isinstance(parameters, (str, list, tuple)):
        raise Error("parameters: an erythro.Parameters; the parameters fitted are fit=[...]")
    settings = dict(parameters=fit, lower=lower, upper=upper, prior_sd=prior_sd,
                    experiment=experiment, heldout=heldout, steps=steps,
                    max_iterations=max_iterations, tolerance=tolerance,
                    chi2_tolerance=chi2_tolerance, presolve_levels=presolve_levels,
                    method=method, transverse=transverse)
    network = dict(level=level, vertices=vertices, seed=seed, shape=shape,
                   coarse_grain=coarse_grain)
    stopping = dict(accuracy=accuracy, residual_pN=residual_pN, decrement_kBT=decrement_kBT,
                    verify=verify)
    options = _study_options(mesh, parameters, scene, out, progress,
                             (mesh_units, scale_to_area_um2, skip_scale_check), network, stopping)
    options["reference_mesh"] = _mesh_arg(reference_mesh)
    return _erythro._calibrate(options, settings, keywords)


def deflation(mesh=None, parameters=None, *, scene=None, level=None, vertices=None, seed=None,
              coarse_grain=None, k_bend_kBT=None, inplane_scaled_k_bend_kBT=None,
              inplane_scale=None, area_um2=None, final_volume_fraction=None, steps=None,
              start_perturbation_nm=None, mode_perturbation_nm=None, eigenvalues=None,
              stability=None, continuation_points=None, continuation_step=None, solver=None,
              accuracy=None,
              residual_pN=None, decrement_kBT=None, verify=None, final_residual_pN=None,
              out=None, progress=False, mesh_units=None, scale_to_area_um2=None,
              skip_scale_check=None, **keywords):
    """The volume-deflation study of `erythro deflate` (paper Fig. 5, Eqs. 16-17): a spherical
    network scaled to area_um2 [134.1], its in-plane energy referenced to the sphere, deflated
    at fixed area to final_volume_fraction [0.65] of its volume in `steps` [10], for each
    bending constant in k_bend_kBT [69, 200, 1000, 4000] and, with the in-plane energy scaled
    by inplane_scale [0.01], each in inplane_scaled_k_bend_kBT [69]. The biconcave branch is
    started from the Eq. 14 shape; end states are classified and their lowest `eigenvalues`
    [4] Hessian eigenvalues found (stability [True]); for Eq. 17 the discocyte and stomatocyte
    branches continued in k_bend, continuation_points [40] at most each, first step
    continuation_step [0.15] in ln k_bend.

    The network: `mesh` (a Mesh or a path), else the scene's [network], else generated on
    the sphere: level [6], vertices [28673], seed [1]; the preset defaults to "deflation".
    scene: a deflate scene (studies/scenes/fig5.toml); keywords override its keys. out: a
    directory for deflation.json and the end-state meshes [a temporary one].

    Returns deflation.json as a dict ("cases": per case the ground state's shape, energy,
    reduced volume, diameters, and "branches", each with its "vertices" (N, 3) nm), with
    "sphere" (the start Mesh) and "triangles". Ctrl-C raises KeyboardInterrupt.
    """
    options = dict(scene=scene, mesh=_mesh_arg(mesh), reference_mesh=None, level=level,
                   vertices=vertices, seed=seed, shape=None, coarse_grain=coarse_grain,
                   k_bend_kBT=k_bend_kBT, inplane_scaled_k_bend_kBT=inplane_scaled_k_bend_kBT,
                   inplane_scale=inplane_scale, area_um2=area_um2,
                   final_volume_fraction=final_volume_fraction, steps=steps,
                   start_perturbation_nm=start_perturbation_nm,
                   mode_perturbation_nm=mode_perturbation_nm, eigenvalues=eigenvalues,
                   stability=stability, continuation_points=continuation_points,
                   continuation_step=continuation_step, solver=solver,
                   accuracy=accuracy, residual_pN=residual_pN, decrement_kBT=decrement_kBT,
                   verify=verify, final_residual_pN=final_residual_pN, out=_path_or_none(out),
                   progress=bool(progress), parameters=parameters)
    options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
    return _erythro._deflation(options, keywords)


def _study_options(mesh, parameters, scene, out, progress, units, network, settings):
    options = dict(scene=scene, mesh=_mesh_arg(mesh), reference_mesh=None, out=_path_or_none(out),
                   progress=bool(progress), parameters=parameters, **network, **settings)
    options.update(_units(*units))
    return options


def md(mesh=None, parameters=None, *, scene=None, level=None, vertices=None, seed=None,
       shape=None, coarse_grain=None, steps=None, tweezers_force_pN=None, relax=None,
       residual_pN=None, temperature_K=None, thermostat_steps=None, mass_Da=None, dt_ns=None,
       omega_dt=None, velocity_seed=None, sample_every=None, initial_temperature_K=None,
       checkpoint_every=None, equilibration_steps=None, out=None, resume=False, progress=False,
       mesh_units=None, scale_to_area_um2=None, skip_scale_check=None, **keywords):
    """Thermal CGMD of `erythro md` (paper Eq. 13): the Gear predictor-corrector with the
    Berendsen thermostat at temperature_K [300] (tau = thermostat_steps [300]), fictitious mass
    mass_Da [1e7], for `steps` [10000], optionally under the tweezers force tweezers_force_pN
    [0] on the 5% of vertices at each end along x. relax ["unloaded"]: "none", "unloaded"
    (Newton at F = 0 first) or "loaded" (Newton at F). The keywords are the [md] keys of
    docs/cli.md (initial_temperature_K defaults to temperature_K, equilibration_steps to half
    the run); the network and `scene` as for tweezers_ramp. out: a directory for md.csv,
    md.json, final.ply and the checkpoint (resume=True continues it) [a temporary one].

    Returns md.json as a dict ("averages", "dt_ns", "completed", "failure", ...), with
    "samples" (numpy arrays: step, time_ns, temperature_K, energy_pN_nm, kinetic_pN_nm,
    residual_rms_pN, and under load axial_um, transverse_um), "final" and "mean" ((N, 3)
    positions at the end and time-averaged), "start" (Mesh) and "triangles". Ctrl-C raises
    KeyboardInterrupt (with `out`, the steps done are in its checkpoint).
    """
    settings = dict(steps=steps, tweezers_force_pN=tweezers_force_pN, relax=relax,
                    residual_pN=residual_pN, temperature_K=temperature_K,
                    thermostat_steps=thermostat_steps, mass_Da=mass_Da, dt_ns=dt_ns,
                    omega_dt=omega_dt, velocity_seed=velocity_seed, sample_every=sample_every,
                    initial_temperature_K=initial_temperature_K,
                    checkpoint_every=checkpoint_every, equilibration_steps=equilibration_steps)
    network = dict(level=level, vertices=vertices, seed=seed, shape=shape,
                   coarse_grain=coarse_grain)
    options = _study_options(mesh, parameters, scene, out, progress,
                             (mesh_units, scale_to_area_um2, skip_scale_check), network, settings)
    options["resume"] = bool(resume)
    return _erythro._md(options, keywords)


def md_check(mesh=None, parameters=None, *, scene=None, level=None, vertices=None, seed=None,
             shape=None, coarse_grain=None, forces_pN=None, newton_residual_pN=None,
             damped_residual_pN=None, damped_max_steps=None, accuracy=None, thermal_steps=None,
             thermal_start=None, equilibration_steps=None, temperature_K=None,
             thermostat_steps=None, mass_Da=None, dt_ns=None, omega_dt=None, velocity_seed=None,
             sample_every=None, out=None, progress=False, mesh_units=None,
             scale_to_area_um2=None, skip_scale_check=None, **keywords):
    """CGMD against Newton on the tweezers stretch, as `erythro md-check`: at each force in
    forces_pN [0, 50, 100, 200], Newton (the reference), the damped CGMD run and FIRE (do they
    reach Newton's minimum, and how fast) and thermal CGMD for thermal_steps [200000] (time
    averages against Newton's diameters). The keywords are the [md_check] keys of docs/cli.md;
    the network defaults to the coarse-grained 1,793-vertex one (level 4). out: a directory
    for md_check.csv and the runs of each force [a temporary one].

    Returns md_check.json as a dict ("forces": per force "newton", "damped", "fire", "md";
    "settings", "vertices").
    """
    settings = dict(forces_pN=forces_pN, newton_residual_pN=newton_residual_pN,
                    damped_residual_pN=damped_residual_pN, damped_max_steps=damped_max_steps,
                    accuracy=accuracy, thermal_steps=thermal_steps, thermal_start=thermal_start,
                    equilibration_steps=equilibration_steps, temperature_K=temperature_K,
                    thermostat_steps=thermostat_steps, mass_Da=mass_Da, dt_ns=dt_ns,
                    omega_dt=omega_dt, velocity_seed=velocity_seed, sample_every=sample_every)
    network = dict(level=level, vertices=vertices, seed=seed, shape=shape,
                   coarse_grain=coarse_grain)
    options = _study_options(mesh, parameters, scene, out, progress,
                             (mesh_units, scale_to_area_um2, skip_scale_check), network, settings)
    return _erythro._md_check(options, keywords)


def generate(scene=None, *, mesh=None, out=None, progress=False, mesh_units=None,
             scale_to_area_um2=None, skip_scale_check=None, **settings):
    """A liquefied random network, as `erythro generate` (paper Figs. 2-3): a Lennard-Jones or
    Stillinger-Weber liquid held on a surface, melted and quenched, its triangulation kept
    Delaunay by edge flips.

    scene: a generate scene (e.g. studies/scenes/fig2a.toml) [none: the defaults]. settings:
      keywords over its keys, named by the key and its table (docs/cli.md, `erythro
      generate`): start_from, start_icosahedron_level, start_delete, start_seed,
      liquid_potential, surface_shape, surface_radius_end_nm, schedule_kT_start,
      schedule_equilibrate_steps, statistics_r_c_nm, ...; an unknown keyword is an error.
    mesh: a network file to re-liquefy on its own shape (the start and the surface), as --mesh.
    out: a directory for network.ply, stats.json, ... [a temporary one]. The network is also
      stored in the cache ($ERYTHRO_CACHE_DIR, else ~/.cache/erythro). progress prints the
      stages on stderr. Runs to the end (Ctrl-C is seen after it).

    Returns stats.json as a dict (degree histograms, link lengths, area, volume, kT_melt,
    quench, settings, ...) with "mesh", the network as an erythro.Mesh.
    """
    options = dict(scene=_path_or_none(scene), mesh=_path_or_none(mesh), out=_path_or_none(out),
                   progress=bool(progress))
    options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
    settings = {k: (_os.fspath(v) if isinstance(v, _os.PathLike) else v)
                for k, v in settings.items()}
    settings["statistics_plot"] = False  # figures are the caller's
    return _erythro._generate(options, settings)


def fig4(mesh=None, parameters=None, *, level=None, vertices=None, seed=None, solver=None,
         accuracy=None, residual_pN=None, decrement_kBT=None, verify=None, out=None,
         progress=False, mesh_units=None, scale_to_area_um2=None, skip_scale_check=False,
         **keywords):
    """Paper Fig. 4, as `erythro fig4`: a network on the analytic biconcave surface (Eq. 14),
    relaxed with Eq. 4 and with Eq. 15 bending; how far each relaxed shape is from the surface
    and from the other.

    mesh: a network file on the biconcave surface (e.g. erythro.generate's network.ply of
      studies/scenes/fig3a.toml) [generated: level 6, vertices 28673, seed 1, mapped onto
      Eq. 14 by equal areas]. solver ["newton"], stopping (accuracy, ...) as for relax.
      Parameters as for Energy (the tweezers set; reference="per_link" unless given).
    out: a directory for fig4.json and the relaxed meshes [a temporary one].

    Returns fig4.json as a dict ("analytic", "start", "eq4", "eq15", "eq4_vs_eq15",
    "network"), each relaxation's with "relaxed" (an erythro.Mesh). Raises erythro.Error when
    a relaxation ends without a verified minimum.
    """
    options = dict(mesh=_path_or_none(mesh), level=level, vertices=vertices, seed=seed,
                   solver=solver, accuracy=accuracy, residual_pN=residual_pN,
                   decrement_kBT=decrement_kBT, verify=verify, out=_path_or_none(out),
                   progress=bool(progress), parameters=parameters)
    options.update(_units(mesh_units, scale_to_area_um2, skip_scale_check))
    return _erythro._fig4(options, keywords)


def _path_or_none(p):
    return None if p is None else _os.fspath(p)
