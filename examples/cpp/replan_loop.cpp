// Loads a plan, plans it, samples it (and its feet) at 1 kHz and replans in a loop from a
// perturbed state, printing timings: what a C++ walking controller does with the planner.
//   replan_loop PLAN.yaml [OUT.csv [FEET.csv]]
// OUT.csv: the first plan, as `dcm-plan plan` writes it; FEET.csv: its feet at 1 kHz, the
// columns of `dcm-plan plan --feet --rate 1000`.
#include <dcm_planner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

struct PlanFree { void operator()(DcmPlan *p) const { dcm_plan_free(p); } };
struct TrajectoryFree { void operator()(DcmTrajectory *t) const { dcm_trajectory_free(t); } };
struct ReplannerFree { void operator()(DcmReplanner *r) const { dcm_replanner_free(r); } };

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s PLAN.yaml [OUT.csv [FEET.csv]]\n", argv[0]);
    return 2;
  }
  std::printf("dcm_planner %s\n", dcm_version());
  DcmPlan *raw_plan = nullptr;
  if (dcm_plan_load(argv[1], &raw_plan) != DCM_OK) {
    std::fprintf(stderr, "%s\n", dcm_last_error());
    return 2;
  }
  std::unique_ptr<DcmPlan, PlanFree> plan(raw_plan);

  auto start = std::chrono::steady_clock::now();
  DcmTrajectory *raw_trajectory = nullptr;
  if (dcm_solve(plan.get(), nullptr, &raw_trajectory) != DCM_OK) {
    std::fprintf(stderr, "%s\n", dcm_last_error());
    return 1;
  }
  std::unique_ptr<DcmTrajectory, TrajectoryFree> trajectory(raw_trajectory);
  std::printf("planned %zu nodes in %.2f ms\n", dcm_trajectory_len(trajectory.get()), ms_since(start));
  if (argc >= 3 && dcm_trajectory_write_csv(trajectory.get(), argv[2]) != DCM_OK) {
    std::fprintf(stderr, "%s\n", dcm_last_error());
    return 1;
  }

  DcmState first{}, last{};
  dcm_trajectory_node(trajectory.get(), 0, &first);
  dcm_trajectory_node(trajectory.get(), dcm_trajectory_len(trajectory.get()) - 1, &last);

  // Sample the dense output at 1 kHz.
  start = std::chrono::steady_clock::now();
  size_t samples = 0;
  DcmState s{};
  for (double t = first.t; t <= last.t; t += 1e-3, ++samples) {
    if (dcm_trajectory_sample(trajectory.get(), t, &s) != DCM_OK) {
      std::fprintf(stderr, "%s\n", dcm_last_error());
      return 1;
    }
  }
  std::printf("sampled %zu instants at 1 kHz in %.3f ms\n", samples, ms_since(start));

  // Every foot at the same instants: where the whole-body controller puts each sole.
  const size_t feet = dcm_plan_foot_count(plan.get());
  std::unique_ptr<FILE, int (*)(FILE *)> feet_csv(argc == 4 ? std::fopen(argv[3], "w") : nullptr,
                                                 [](FILE *f) { return f ? std::fclose(f) : 0; });
  if (argc == 4 && !feet_csv) {
    std::perror(argv[3]);
    return 1;
  }
  if (feet_csv) {
    std::fprintf(feet_csv.get(), "t");
    const char *suffixes[] = {"x", "y", "z", "yaw", "vx", "vy", "vz", "yaw_rate", "ax", "ay", "az", "contact"};
    for (size_t f = 0; f < feet; ++f) {
      for (const char *suffix : suffixes) std::fprintf(feet_csv.get(), ",%s_%s", dcm_plan_foot_name(plan.get(), f), suffix);
    }
    std::fprintf(feet_csv.get(), "\n");
  }
  start = std::chrono::steady_clock::now();
  size_t airborne = 0;
  const size_t rows = static_cast<size_t>(std::floor((last.t - first.t) * 1000.0 + 1e-9));
  for (size_t j = 0; j <= rows; ++j) {
    // The command's times: t0 + j/1000 rounded to the picosecond.
    const double t = std::round((first.t + static_cast<double>(j) / 1000.0) * 1e12) / 1e12;
    if (feet_csv) std::fprintf(feet_csv.get(), "%.17g", t);
    for (size_t f = 0; f < feet; ++f) {
      DcmFootState foot{};
      if (dcm_trajectory_foot(trajectory.get(), f, t, &foot) != DCM_OK) {
        std::fprintf(stderr, "%s\n", dcm_last_error());
        return 1;
      }
      airborne += foot.in_contact ? 0 : 1;
      if (feet_csv) {
        const double numbers[] = {foot.position[0], foot.position[1], foot.position[2], foot.yaw,
                                  foot.velocity[0], foot.velocity[1], foot.velocity[2], foot.yaw_rate,
                                  foot.acceleration[0], foot.acceleration[1], foot.acceleration[2]};
        for (double v : numbers) std::fprintf(feet_csv.get(), ",%.17g", v);
        std::fprintf(feet_csv.get(), ",%d", foot.in_contact);
      }
    }
    if (feet_csv) std::fprintf(feet_csv.get(), "\n");
  }
  std::printf("%zu feet at 1 kHz in %.3f ms (%zu foot-instants in the air)\n", feet, ms_since(start),
              airborne);

  // Replan every 50 ms from the first plan's CoM 3 mm forward (a measured state near the
  // plan, as a robot's estimator reports it).
  DcmReplanner *raw_replanner = nullptr;
  if (dcm_replanner_new(plan.get(), nullptr, &raw_replanner) != DCM_OK) {
    std::fprintf(stderr, "%s\n", dcm_last_error());
    return 1;
  }
  std::unique_ptr<DcmReplanner, ReplannerFree> replanner(raw_replanner);
  std::vector<double> times;
  int failures = 0;
  for (double t = first.t + 0.05; t < last.t - 0.25; t += 0.05) {
    dcm_trajectory_sample(trajectory.get(), t, &s);
    const double com[3] = {s.com[0] + 0.003, s.com[1], s.com[2]};
    auto replan_start = std::chrono::steady_clock::now();
    const int code = dcm_replanner_replan_at(replanner.get(), t, com, s.com_velocity);
    times.push_back(ms_since(replan_start));
    if (code != DCM_OK) {
      ++failures;
      std::fprintf(stderr, "replan at %.3f s: %s\n", t, dcm_last_error());
    }
  }
  std::printf("%zu replans (%d failed), median %.3f ms, max %.3f ms\n", times.size(), failures,
              median(times), *std::max_element(times.begin(), times.end()));

  // Step adjustment (SPEC §12): pushed forward 0.2 m/s a quarter into the plan, a replanner
  // that may move the footholds not yet on the ground says where the feet should land.
  DcmReplanner *raw_stepper = nullptr;
  if (dcm_replanner_new(plan.get(), nullptr, &raw_stepper) != DCM_OK) {
    std::fprintf(stderr, "%s\n", dcm_last_error());
    return 1;
  }
  std::unique_ptr<DcmReplanner, ReplannerFree> stepper(raw_stepper);
  dcm_replanner_set_step_adjustment(stepper.get(), 1);
  const double t_push = first.t + 0.25 * (last.t - first.t);
  dcm_trajectory_sample(trajectory.get(), t_push, &s);
  const double pushed[3] = {s.com_velocity[0] + 0.2, s.com_velocity[1], s.com_velocity[2]};
  std::vector<DcmFootState> before(feet);
  for (size_t f = 0; f < feet; ++f) {
    dcm_trajectory_foot(dcm_replanner_trajectory(stepper.get()), f, t_push, &before[f]);
  }
  if (dcm_replanner_replan_at(stepper.get(), t_push, s.com, pushed) != DCM_OK) {
    std::fprintf(stderr, "step adjustment at %.3f s: %s\n", t_push, dcm_last_error());
    return 1;
  }
  // A foot in the air carries on from where it is to its new landing: no jump.
  for (size_t f = 0; f < feet; ++f) {
    DcmFootState after{};
    dcm_trajectory_foot(dcm_replanner_trajectory(stepper.get()), f, t_push, &after);
    for (int i = 0; i < 3; ++i) {
      if (std::fabs(after.position[i] - before[f].position[i]) > 1e-9 ||
          std::fabs(after.velocity[i] - before[f].velocity[i]) > 1e-9 ||
          std::fabs(after.acceleration[i] - before[f].acceleration[i]) > 1e-9) {
        std::fprintf(stderr, "foot %s jumps at the replan\n", dcm_plan_foot_name(plan.get(), f));
        return 1;
      }
    }
  }
  for (size_t i = 0; i < dcm_replanner_foothold_count(stepper.get()); ++i) {
    DcmFoothold f{};
    dcm_replanner_foothold(stepper.get(), i, &f);
    if (f.activation > t_push) {
      std::printf("foot %zu, contact %zu at %.2f s lands at (%.3f, %.3f, %.3f)\n", f.foot, f.index,
                  f.activation, f.position[0], f.position[1], f.position[2]);
    }
  }
  return failures == 0 ? 0 : 1;
}
