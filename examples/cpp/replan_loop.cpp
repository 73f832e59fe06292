// Loads a plan, plans it, samples it at 1 kHz and replans in a loop from a perturbed state,
// printing timings: what a C++ walking controller does with the planner.
//   replan_loop PLAN.yaml [OUT.csv]    (OUT.csv: the first plan, as `dcm-plan plan` writes it)
#include <dcm_planner.h>

#include <algorithm>
#include <chrono>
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
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s PLAN.yaml [OUT.csv]\n", argv[0]);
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
  if (argc == 3 && dcm_trajectory_write_csv(trajectory.get(), argv[2]) != DCM_OK) {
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
  if (dcm_replanner_replan_at(stepper.get(), t_push, s.com, pushed) != DCM_OK) {
    std::fprintf(stderr, "step adjustment at %.3f s: %s\n", t_push, dcm_last_error());
    return 1;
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
