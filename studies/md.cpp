#include "studies/md.hpp"

#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "mesh/io.hpp"
#include "studies/checkpoint.hpp"
#include "studies/interrupt.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

Average block_average(const std::vector<double>& values) {
  Average a;
  a.samples = static_cast<int>(values.size());
  if (values.empty()) return a;
  double sum = 0;
  for (double v : values) sum += v;
  a.mean = sum / a.samples;
  std::vector<double> block = values;
  for (int size = 1; block.size() >= 16; size *= 2) {
    const double n = static_cast<double>(block.size());
    double var = 0;
    for (double v : block) var += (v - a.mean) * (v - a.mean);
    const double error = std::sqrt(var / (n * (n - 1)));
    if (error >= a.error) {
      a.error = error;
      a.block = size;
    }
    std::vector<double> half(block.size() / 2);
    for (size_t i = 0; i < half.size(); ++i) half[i] = 0.5 * (block[2 * i] + block[2 * i + 1]);
    block.swap(half);
  }
  return a;
}

namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json to_json(const MdSample& s) {
  return {s.step,          s.time_ns,         s.temperature_K, s.energy_pN_nm,
          s.kinetic_pN_nm, s.residual_rms_pN, s.axial_um,      s.transverse_um};
}

MdSample sample_from_json(const nlohmann::json& j) {
  MdSample s;
  s.step = j.at(0).get<int64_t>();
  s.time_ns = j.at(1).get<double>();
  s.temperature_K = j.at(2).get<double>();
  s.energy_pN_nm = j.at(3).get<double>();
  s.kinetic_pN_nm = j.at(4).get<double>();
  s.residual_rms_pN = j.at(5).get<double>();
  s.axial_um = j.at(6).get<double>();
  s.transverse_um = j.at(7).get<double>();
  return s;
}

void write_csv(const std::string& path, const std::vector<MdSample>& samples, bool loaded) {
  write_atomically(path, [&](std::ostream& os) {
    os << "step,time_ns,temperature_K,energy_pN_nm,kinetic_pN_nm,total_pN_nm,residual_rms_pN"
       << (loaded ? ",axial_um,transverse_um" : "") << '\n';
    char line[400];
    for (const MdSample& s : samples) {
      int n =
          std::snprintf(line, sizeof line, "%lld,%.10g,%.8g,%.12g,%.10g,%.12g,%.6g",
                        static_cast<long long>(s.step), s.time_ns, s.temperature_K, s.energy_pN_nm,
                        s.kinetic_pN_nm, s.energy_pN_nm + s.kinetic_pN_nm, s.residual_rms_pN);
      if (loaded)
        std::snprintf(line + n, sizeof line - n, ",%.10g,%.10g", s.axial_um, s.transverse_um);
      os << line << '\n';
    }
  });
}

// x turned rigidly about its centroid onto `ref` (least squares, Kabsch), centroid kept.
mesh::Points aligned(const mesh::Points& x, const mesh::Points& ref) {
  const Eigen::Vector3d cx = x.rowwise().mean(), cr = ref.rowwise().mean();
  const mesh::Points X = x.colwise() - cx, R = ref.colwise() - cr;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R * X.transpose(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d rotation = svd.matrixU() * D * svd.matrixV().transpose();
  return (rotation * X).colwise() + cx;
}

// x turned about the axis through its centroid along x onto `ref` (least squares in the y-z
// plane), for a cell under dead loads along x, which leave only that turn free.
mesh::Points aligned_about_x(const mesh::Points& x, const mesh::Points& ref) {
  const Eigen::Vector3d cx = x.rowwise().mean(), cr = ref.rowwise().mean();
  double cross = 0, dot = 0;
  for (int v = 0; v < x.cols(); ++v) {
    const double py = x(1, v) - cx.y(), pz = x(2, v) - cx.z();
    const double qy = ref(1, v) - cr.y(), qz = ref(2, v) - cr.z();
    cross += py * qz - pz * qy;
    dot += py * qy + pz * qz;
  }
  const double c = std::cos(std::atan2(cross, dot)), s = std::sin(std::atan2(cross, dot));
  mesh::Points y = x;
  for (int v = 0; v < x.cols(); ++v) {
    const double py = x(1, v) - cx.y(), pz = x(2, v) - cx.z();
    y(1, v) = cx.y() + c * py - s * pz;
    y(2, v) = cx.z() + s * py + c * pz;
  }
  return y;
}

nlohmann::json average_json(const Average& a) {
  return {{"mean", a.mean}, {"error", a.error}, {"samples", a.samples}, {"block", a.block}};
}

}  // namespace

minimizers::CgmdSettings CgmdKeys::cgmd() const {
  minimizers::CgmdSettings c;
  c.temperature_K = temperature_K;
  c.thermostat_steps = thermostat_steps;
  c.mass_Da = mass_Da;
  c.dt_ns = dt_ns;
  c.omega_dt = omega_dt;
  c.seed = velocity_seed;
  return c;
}

MdResult run_md(const core::Energy& energy, const mesh::Surface& start, const MdRunSettings& s,
                const std::string& dir, bool resume, const nlohmann::json& fingerprint) {
  if (s.sample_every < 1) throw Error("md: sample_every must be at least 1");
  if (s.checkpoint_every < 1) throw Error("md: checkpoint_every must be at least 1");
  if (s.steps < 0) throw Error("md: steps must be at least 0");
  const minimizers::EnergyProblem problem(energy);
  const std::string checkpoint = dir + "/md.checkpoint";
  const std::vector<core::PointLoad>& loads =
      s.diameter_loads.empty() ? energy.loads() : s.diameter_loads;
  const bool loaded = !loads.empty();
  bool free_cell = true;  // no external force: the cell may turn any way
  for (const core::PointLoad& l : energy.loads()) free_cell = free_cell && l.force.isZero();
  MdResult out;
  double wall_before = 0;  // of the runs this one continues
  std::unique_ptr<minimizers::Cgmd> md;
  double omega_max = 0;
  const int64_t eq = s.equilibration_steps >= 0 ? s.equilibration_steps : s.steps / 2;
  // Sum of the positions at the samples from step mean_from on, for the mean shape. A resumed
  // run keeps the mean_from of the run it continues (its sum holds those samples), even if a
  // new step count moves `eq`; md.json reports it.
  Eigen::VectorXd position_sum = Eigen::VectorXd::Zero(problem.dimension());
  int64_t position_count = 0, mean_from = eq;
  if (resume && std::filesystem::exists(checkpoint)) {
    std::string text;
    minimizers::GearState state =
        minimizers::read_checkpoint(checkpoint, problem.dimension(), &text);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
      for (const auto& row : j.at("samples")) out.samples.push_back(sample_from_json(row));
      wall_before = j.at("wall_s").get<double>();
      omega_max = j.at("omega_max_per_ns").get<double>();
      const std::vector<double> sum = j.at("position_sum").get<std::vector<double>>();
      if (static_cast<int>(sum.size()) != problem.dimension())
        throw Error(checkpoint + ": corrupt checkpoint (position_sum has the wrong size)");
      position_sum = Eigen::Map<const Eigen::VectorXd>(sum.data(), problem.dimension());
      position_count = j.at("position_count").get<int64_t>();
      mean_from = j.at("mean_from_step").get<int64_t>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(checkpoint + ": corrupt checkpoint (" + e.what() + ")");
    }
    require_same_settings(checkpoint, j.at("fingerprint"), fingerprint);
    md = std::make_unique<minimizers::Cgmd>(problem, std::move(state), s.cgmd);
    if (s.progress)
      std::fprintf(stderr, "md: resuming %s at step %lld\n", checkpoint.c_str(),
                   static_cast<long long>(md->steps()));
  } else {
    const Eigen::VectorXd x0 = minimizers::flat(start.x);
    md = std::make_unique<minimizers::Cgmd>(problem, x0, s.cgmd);
    omega_max = s.cgmd.omega_dt / md->dt_ns();
    if (s.cgmd.dt_ns > 0)
      omega_max = std::sqrt(minimizers::largest_hessian_eigenvalue(problem, x0) / md->mass());
  }
  auto take_sample = [&] {
    MdSample m;
    m.step = md->steps();
    m.time_ns = md->time_ns();
    m.temperature_K = md->temperature_K();
    minimizers::Residual r;
    m.energy_pN_nm = md->potential_energy(&r);
    m.residual_rms_pN = r.rms;
    m.kinetic_pN_nm = md->kinetic_energy();
    // A free cell (no loads) turns by thermal rotational diffusion: its samples are turned back
    // onto the start before they are measured or averaged. Dead loads along x fix the
    // orientation up to turns about x, which change neither diameter but would smear the
    // mean shape: those are turned back too.
    const mesh::Points p = minimizers::points(md->positions());
    const Eigen::VectorXd x =
        minimizers::flat(free_cell ? aligned(p, start.x) : aligned_about_x(p, start.x));
    if (loaded) {
      const Diameters d = tweezers_diameters(minimizers::points(x), loads);
      m.axial_um = d.axial_um;
      m.transverse_um = d.transverse_um;
    }
    out.samples.push_back(m);
    if (m.step >= mean_from && m.step > 0 && m.step % s.sample_every == 0) {
      position_sum += x;
      ++position_count;
    }
  };
  if (out.samples.empty()) take_sample();  // step 0

  const auto t0 = Clock::now();
  auto wall = [&] {
    return wall_before + std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const int64_t first_step = md->steps();
  auto save = [&] {
    const nlohmann::json j = {
        {"fingerprint", fingerprint},
        {"wall_s", wall()},
        {"omega_max_per_ns", omega_max},
        {"position_count", position_count},
        {"mean_from_step", mean_from},
        {"position_sum",
         std::vector<double>(position_sum.data(), position_sum.data() + position_sum.size())},
        {"samples", [&] {
           // Only the samples on the grid of sample_every: the one an
           // interrupted run adds where it stopped is not part of the
           // trajectory's record, so a resumed run's md.csv is that of
           // a run without the interruption.
           nlohmann::json a = nlohmann::json::array();
           for (const MdSample& m : out.samples)
             if (m.step % s.sample_every == 0) a.push_back(to_json(m));
           return a;
         }()}};
    minimizers::write_checkpoint(checkpoint, md->state(), j.dump());
    write_csv(dir + "/md.csv", out.samples, loaded);
  };
  catch_interrupts();
  auto last_progress = Clock::now();
  while (md->steps() < s.steps) {
    if (!md->step()) {
      out.failure = md->failure();
      break;
    }
    if (md->steps() % s.sample_every == 0) take_sample();
    if (md->steps() % s.checkpoint_every == 0) save();
    if (interrupted()) {
      out.interrupted = true;
      break;
    }
    if (s.progress &&
        std::chrono::duration<double>(Clock::now() - last_progress).count() > s.progress_every_s) {
      last_progress = Clock::now();
      const double rate = (md->steps() - first_step) / (wall() - wall_before);
      char line[300];
      int n =
          std::snprintf(line, sizeof line, "md step %lld/%lld  t %.4g ns  T %.1f K  E %.8e pN nm",
                        static_cast<long long>(md->steps()), static_cast<long long>(s.steps),
                        md->time_ns(), md->temperature_K(), md->predicted_potential_energy());
      if (loaded) {
        const MdSample& m = out.samples.back();
        n += std::snprintf(line + n, sizeof line - n, "  axial %.4f um  transverse %.4f um",
                           m.axial_um, m.transverse_um);
      }
      std::snprintf(line + n, sizeof line - n, "  %.0f steps/s, %.0f s left\n", rate,
                    (s.steps - md->steps()) / rate);
      std::fputs(line, stderr);
    }
  }
  if (out.samples.back().step != md->steps()) take_sample();
  save();
  out.completed = md->steps() >= s.steps;
  out.x = md->positions();
  mesh::write_ply(dir + "/final.ply", {start.topology, minimizers::points(out.x)});

  if (position_count > 0) {
    out.mean_x = position_sum / static_cast<double>(position_count);
    mesh::write_ply(dir + "/mean.ply", {start.topology, minimizers::points(out.mean_x)});
  }
  // Averages over the samples after equilibration.
  std::vector<double> T, E, ax, tr;
  for (const MdSample& m : out.samples)
    if (m.step >= eq && m.step > 0) {
      T.push_back(m.temperature_K);
      E.push_back(m.energy_pN_nm);
      ax.push_back(m.axial_um);
      tr.push_back(m.transverse_um);
    }
  nlohmann::json averages = {{"temperature_K", average_json(block_average(T))},
                             {"energy_pN_nm", average_json(block_average(E))}};
  if (loaded) {
    averages["axial_um"] = average_json(block_average(ax));
    averages["transverse_um"] = average_json(block_average(tr));
    if (position_count > 0) {
      const Diameters d = tweezers_diameters(minimizers::points(out.mean_x), loads);
      averages["mean_shape"] = {{"axial_um", d.axial_um},
                                {"transverse_um", d.transverse_um},
                                {"samples", position_count},
                                {"from_step", mean_from}};
    }
  }
  const double total_wall = wall();
  out.summary = {
      {"steps", md->steps()},
      {"steps_requested", s.steps},
      {"dt_ns", md->dt_ns()},
      {"time_ns", md->time_ns()},
      {"omega_max_per_ns", omega_max},
      {"omega_max_dt", omega_max * md->dt_ns()},
      {"mass_pN_ns2_per_nm", md->mass()},
      {"degrees_of_freedom", md->degrees_of_freedom()},
      {"equilibration_steps", eq},
      {"averages", averages},
      {"completed", out.completed},
      {"interrupted", out.interrupted},
      {"failure", out.failure},
      {"wall_s", total_wall},
      {"steps_per_s", (md->steps() - first_step) / std::max(1e-9, total_wall - wall_before)},
      {"settings", fingerprint}};
  write_atomically(dir + "/md.json", [&](std::ostream& os) { os << out.summary.dump(2) << '\n'; });
  return out;
}

}  // namespace erythro::studies
