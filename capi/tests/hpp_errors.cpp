// The C++ header's contract, run by capi/test.sh: every failure is a dcm::Error with the C
// ABI's code and message, and the owning types free what they hold (valgrind checks).
//   hpp_errors PLAN.yaml
#include <dcm_planner.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace {

int failures = 0;

void expect(bool ok, const char *what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "FAILED: %s\n", what);
  }
}

template <class F>
void expect_error(int code, const std::string &needle, F &&call, const char *what) {
  try {
    call();
    expect(false, what);
  } catch (const dcm::Error &e) {
    const bool ok = e.code() == code && std::string(e.what()).find(needle) != std::string::npos;
    if (!ok) {
      std::fprintf(stderr, "  got code %d: %s\n", e.code(), e.what());
    }
    expect(ok, what);
  }
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PLAN.yaml\n", argv[0]);
    return 2;
  }
  expect_error(DCM_INVALID, "no/such/plan.yaml", [] { dcm::Plan::load("no/such/plan.yaml"); },
               "a missing file throws DCM_INVALID naming it");
  expect_error(DCM_INVALID, "sampling_time", [] { dcm::Plan::parse("com_height: 0.5\n"); },
               "a plan without sampling_time throws naming the field");

  dcm::Plan plan = dcm::Plan::load(argv[1]);
  dcm::Trajectory trajectory = plan.solve();
  expect(trajectory.size() > 1, "a solved plan has nodes");
  expect(trajectory.node(0).t == trajectory.start_time(), "start_time is node 0's time");
  expect_error(DCM_INVALID, "", [&] { trajectory.node(trajectory.size()); },
               "a node past the end throws DCM_INVALID");
  expect_error(DCM_INVALID, "", [&] { trajectory.sample(std::nan("")); },
               "sampling at NaN throws DCM_INVALID");
  dcm::SolveOptions bad;
  bad.time_limit_s = -1.0;
  expect_error(DCM_INVALID, "", [&] { plan.solve(bad); }, "a negative time limit throws DCM_INVALID");
  dcm::SolveOptions tiny;
  tiny.time_limit_s = 1e-6;
  expect_error(DCM_TIME_LIMIT, "time limit", [&] { plan.solve(tiny); },
               "a deadline that passes throws DCM_TIME_LIMIT");

  dcm::Trajectory moved = std::move(trajectory);  // the new owner frees it, once
  expect(moved.size() > 1, "a moved trajectory keeps its nodes");

  dcm::Replanner replanner(plan);
  expect_error(DCM_INVALID, "no replan yet", [&] { replanner.last(); },
               "last() before any replan throws DCM_INVALID");
  expect_error(DCM_INVALID, "", [&] { replanner.set_horizon(-1.0); },
               "a negative horizon throws DCM_INVALID");
  const DcmState s = replanner.trajectory().sample(0.5);
  replanner.replan_at(0.5, {s.com[0], s.com[1], s.com[2]},
                      {s.com_velocity[0], s.com_velocity[1], s.com_velocity[2]});
  expect(!replanner.footholds().empty(), "a replanner reports its footholds");
  expect(replanner.last().code == DCM_OK && replanner.last().ipopt_status == 0 &&
             replanner.last().iterations > 0 && replanner.last().seconds > 0.0,
         "last() reports a replan that took over");
  {
    const dcm::Trajectory copy = replanner.take_trajectory();  // the caller's, freed once
    expect(copy.size() == replanner.trajectory().size() && copy.raw() != replanner.trajectory().raw(),
           "take_trajectory() is a copy of the plan in force");
    expect(replanner.sample(0.7).t == 0.7 && replanner.sample(0.7).com[0] == copy.sample(0.7).com[0],
           "the replanner samples its plan in force");
  }
  expect_error(DCM_INVALID, "", [&] {
    replanner.replan_at(std::nan(""), {s.com[0], s.com[1], s.com[2]}, {0.0, 0.0, 0.0});
  }, "a replan at NaN throws DCM_INVALID");
  expect(replanner.last().code == DCM_INVALID && replanner.last().ipopt_status == DCM_NO_IPOPT_STATUS &&
             replanner.last().iterations == -1,
         "last() reports the refused replan");
  expect_error(DCM_INVALID, "", [&] { replanner.sample(std::nan("")); },
               "sampling the replanner at NaN throws DCM_INVALID");
  expect_error(DCM_INVALID, "omega", [&] {
    replanner.replan_at(0.6, {s.com[0], s.com[1], s.com[2]}, {0.0, 0.0, 0.0}, -1.0);
  }, "a negative measured omega throws DCM_INVALID");
  {
    const DcmState at = replanner.sample(0.6);
    replanner.replan_at(0.6, {at.com[0], at.com[1], at.com[2]},
                        {at.com_velocity[0], at.com_velocity[1], at.com_velocity[2]}, at.omega);
    expect(replanner.last().code == DCM_OK, "a replan from a measured omega");
    expect(at.contacts != 0 && (at.contacts >> plan.foot_count()) == 0,
           "a state's contacts are bits of the plan's feet");
  }

  std::printf("C++ header: %s\n", failures == 0 ? "ok" : "FAILED");
  return failures == 0 ? 0 : 1;
}
