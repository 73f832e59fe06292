// Loads a plan, plans it, samples it at 1 kHz and replans in a loop from a perturbed state,
// printing timings: what a C++ walking controller does with the planner.
//   replan_loop PLAN.yaml [OUT.csv]    (OUT.csv: the first plan, as `dcm-plan plan` writes it)
#include <dcm_planner.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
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

// Replans every 50 ms from the plan's CoM 3 mm forward (a measured state near the plan, as a
// robot's estimator reports it); returns the number of failed replans.
int replan_every_50ms(const dcm::Plan &plan, const dcm::TrajectoryView &trajectory) {
  dcm::Replanner replanner(plan);
  std::vector<double> times;
  int failures = 0;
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
  }
  std::printf("%zu replans (%d failed), median %.3f ms, max %.3f ms\n", times.size(), failures,
              median(times), *std::max_element(times.begin(), times.end()));
  return failures;
}

// Pushed forward 0.2 m/s a quarter into the plan, a replanner that may move the footholds not
// yet on the ground says where the feet should land.
void step_after_a_push(const dcm::Plan &plan, const dcm::TrajectoryView &trajectory) {
  dcm::Replanner stepper(plan);
  stepper.set_step_adjustment(true);
  const double t_push =
      trajectory.start_time() + 0.25 * (trajectory.end_time() - trajectory.start_time());
  const DcmState s = trajectory.sample(t_push);
  stepper.replan_at(t_push, {s.com[0], s.com[1], s.com[2]},
                    {s.com_velocity[0] + 0.2, s.com_velocity[1], s.com_velocity[2]});
  for (const DcmFoothold &f : stepper.footholds()) {
    if (f.activation > t_push) {
      std::printf("foot %zu, contact %zu at %.2f s lands at (%.3f, %.3f, %.3f)\n", f.foot, f.index,
                  f.activation, f.position[0], f.position[1], f.position[2]);
    }
  }
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s PLAN.yaml [OUT.csv]\n", argv[0]);
    return 2;
  }
  std::printf("dcm_planner %s\n", dcm_version());
  try {
    const dcm::Plan plan = dcm::Plan::load(argv[1]);
    const auto start = std::chrono::steady_clock::now();
    const dcm::Trajectory trajectory = plan.solve();
    std::printf("planned %zu nodes in %.2f ms\n", trajectory.size(), ms_since(start));
    if (argc == 3) {
      trajectory.write_csv(argv[2]);
    }
    const auto sampling = std::chrono::steady_clock::now();
    const std::size_t samples = sample_at_1khz(trajectory);
    std::printf("sampled %zu instants at 1 kHz in %.3f ms\n", samples, ms_since(sampling));
    const int failures = replan_every_50ms(plan, trajectory);
    step_after_a_push(plan, trajectory);
    return failures == 0 ? 0 : 1;
  } catch (const dcm::Error &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.code() == DCM_INVALID ? 2 : 1;
  }
}
