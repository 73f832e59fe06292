// Loads a plan, plans it, samples it (and its feet) at 1 kHz and replans in a loop from a
// perturbed state, printing timings: what a C++ walking controller does with the planner.
//   replan_loop PLAN.yaml [OUT.csv [FEET.csv]]
// OUT.csv: the first plan, as `dcm-plan plan` writes it; FEET.csv: its feet at 1 kHz, the
// columns of `dcm-plan plan --feet --rate 1000`.
#include <dcm_planner.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Samples the dense output at 1 kHz; returns the number of instants.
std::size_t sample_at_1khz(const dcm::TrajectoryView &trajectory) {
  std::size_t samples = 0;
  for (double t = trajectory.start_time(); t <= trajectory.end_time(); t += 1e-3, ++samples) {
    trajectory.sample(t);
  }
  return samples;
}

// Every foot at 1 kHz, where the whole-body controller puts each sole; written to `path` (if
// not empty) with the columns of `dcm-plan plan --feet --rate 1000`. Returns the number of
// foot-instants in the air.
std::size_t feet_at_1khz(const dcm::Plan &plan, const dcm::TrajectoryView &trajectory,
                         const std::string &path) {
  std::unique_ptr<FILE, int (*)(FILE *)> csv(path.empty() ? nullptr : std::fopen(path.c_str(), "w"),
                                             [](FILE *f) { return f ? std::fclose(f) : 0; });
  if (!path.empty() && !csv) {
    throw std::runtime_error("cannot write " + path);
  }
  const std::size_t feet = plan.foot_count();
  if (csv) {
    std::fprintf(csv.get(), "t");
    const char *suffixes[] = {"x", "y", "z", "yaw", "vx", "vy", "vz", "yaw_rate", "ax", "ay", "az", "contact"};
    for (std::size_t f = 0; f < feet; ++f) {
      for (const char *suffix : suffixes) std::fprintf(csv.get(), ",%s_%s", plan.foot_name(f).c_str(), suffix);
    }
    std::fprintf(csv.get(), "\n");
  }
  std::size_t airborne = 0;
  const double t0 = trajectory.start_time();
  const auto rows = static_cast<std::size_t>(std::floor((trajectory.end_time() - t0) * 1000.0 + 1e-9));
  for (std::size_t j = 0; j <= rows; ++j) {
    // The command's times: t0 + j/1000 rounded to the picosecond.
    const double t = std::round((t0 + static_cast<double>(j) / 1000.0) * 1e12) / 1e12;
    if (csv) std::fprintf(csv.get(), "%.17g", t);
    for (std::size_t f = 0; f < feet; ++f) {
      const DcmFootState foot = trajectory.foot(f, t);
      airborne += foot.in_contact ? 0 : 1;
      if (csv) {
        const double numbers[] = {foot.position[0], foot.position[1], foot.position[2], foot.yaw,
                                  foot.velocity[0], foot.velocity[1], foot.velocity[2], foot.yaw_rate,
                                  foot.acceleration[0], foot.acceleration[1], foot.acceleration[2]};
        for (double v : numbers) std::fprintf(csv.get(), ",%.17g", v);
        std::fprintf(csv.get(), ",%d", foot.in_contact);
      }
    }
    if (csv) std::fprintf(csv.get(), "\n");
  }
  return airborne;
}

// Replans every 50 ms from the plan's CoM 3 mm forward (a measured state near the plan, as a
// robot's estimator reports it); returns the number of failed replans.
int replan_every_50ms(const dcm::Plan &plan, const dcm::TrajectoryView &trajectory) {
  dcm::Replanner replanner(plan);
  std::vector<double> times;
  std::vector<double> iterations;
  int failures = 0;
  int warm = 0;
  for (double t = trajectory.start_time() + 0.05; t < trajectory.end_time() - 0.25; t += 0.05) {
    const DcmState s = trajectory.sample(t);
    const auto start = std::chrono::steady_clock::now();
    try {
      replanner.replan_at(t, {s.com[0] + 0.003, s.com[1], s.com[2]},
                          {s.com_velocity[0], s.com_velocity[1], s.com_velocity[2]});
    } catch (const dcm::Error &e) {
      ++failures;  // the plan in force stays in force
      std::fprintf(stderr, "replan at %.3f s (code %d): %s\n", t, e.code(), e.what());
    }
    times.push_back(ms_since(start));
    const DcmReplanInfo info = replanner.last();  // how it went, even when it threw
    if (info.iterations >= 0) iterations.push_back(static_cast<double>(info.iterations));
    warm += info.warm;
  }
  std::printf("%zu replans (%d failed, %d warm), median %.3f ms, max %.3f ms, median %.0f iterations\n",
              times.size(), failures, warm, median(times), *std::max_element(times.begin(), times.end()),
              median(iterations));
  // Beyond the lent plan's end a controller samples the replanner: the plan it follows.
  const DcmState end = replanner.sample(trajectory.end_time() + 1.0);
  if (!std::isfinite(end.dcm[0])) {
    std::fprintf(stderr, "the replanner's state past the end is not finite\n");
    ++failures;
  }
  return failures;
}

// Pushed forward 0.2 m/s a quarter into the plan, a replanner that may move the footholds not
// yet on the ground says where the feet should land; a foot in the air carries on from where
// it is to its new landing, without a jump. Returns whether none jumped.
bool step_after_a_push(const dcm::Plan &plan, const dcm::TrajectoryView &trajectory) {
  dcm::Replanner stepper(plan);
  stepper.set_step_adjustment(true);
  const double t_push =
      trajectory.start_time() + 0.25 * (trajectory.end_time() - trajectory.start_time());
  const DcmState s = trajectory.sample(t_push);
  std::vector<DcmFootState> before;
  for (std::size_t f = 0; f < plan.foot_count(); ++f) {
    before.push_back(stepper.trajectory().foot(f, t_push));
  }
  stepper.replan_at(t_push, {s.com[0], s.com[1], s.com[2]},
                    {s.com_velocity[0] + 0.2, s.com_velocity[1], s.com_velocity[2]});
  bool smooth = true;
  for (std::size_t f = 0; f < plan.foot_count(); ++f) {
    const DcmFootState after = stepper.trajectory().foot(f, t_push);
    for (int i = 0; i < 3; ++i) {
      if (std::fabs(after.position[i] - before[f].position[i]) > 1e-9 ||
          std::fabs(after.velocity[i] - before[f].velocity[i]) > 1e-9 ||
          std::fabs(after.acceleration[i] - before[f].acceleration[i]) > 1e-9) {
        std::fprintf(stderr, "foot %s jumps at the replan\n", plan.foot_name(f).c_str());
        smooth = false;
      }
    }
  }
  for (const DcmFoothold &f : stepper.footholds()) {
    if (f.activation > t_push) {
      std::printf("foot %zu, contact %zu at %.2f s lands at (%.3f, %.3f, %.3f)\n", f.foot, f.index,
                  f.activation, f.position[0], f.position[1], f.position[2]);
    }
  }
  return smooth;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s PLAN.yaml [OUT.csv [FEET.csv]]\n", argv[0]);
    return 2;
  }
  std::printf("dcm_planner %s\n", dcm_version());
  try {
    const dcm::Plan plan = dcm::Plan::load(argv[1]);
    const auto start = std::chrono::steady_clock::now();
    const dcm::Trajectory trajectory = plan.solve();
    std::printf("planned %zu nodes in %.2f ms\n", trajectory.size(), ms_since(start));
    if (argc >= 3) {
      trajectory.write_csv(argv[2]);
    }
    const auto sampling = std::chrono::steady_clock::now();
    const std::size_t samples = sample_at_1khz(trajectory);
    std::printf("sampled %zu instants at 1 kHz in %.3f ms\n", samples, ms_since(sampling));
    const auto feet_start = std::chrono::steady_clock::now();
    const std::size_t airborne = feet_at_1khz(plan, trajectory, argc == 4 ? argv[3] : "");
    std::printf("%zu feet at 1 kHz in %.3f ms (%zu foot-instants in the air)\n", plan.foot_count(),
                ms_since(feet_start), airborne);
    const int failures = replan_every_50ms(plan, trajectory);
    const bool smooth = step_after_a_push(plan, trajectory);
    return failures == 0 && smooth ? 0 : 1;
  } catch (const dcm::Error &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.code() == DCM_INVALID ? 2 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
