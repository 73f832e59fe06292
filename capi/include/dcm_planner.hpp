// dcm_planner.hpp — the DCM planner for C++17: owning, move-only types over the C ABI in
// dcm_planner.h, and errors as exceptions carrying the C code and message. Header-only; link
// the same library as C callers do (pkg-config dcm-planner, or CMake's dcm_planner::dcm_planner).
//
//   dcm::Plan plan = dcm::Plan::load("examples/plans/paper_stairs.yaml");
//   dcm::Trajectory trajectory = plan.solve();
//   DcmState s = trajectory.sample(1.0);
//
// Every call that can fail throws dcm::Error; nothing here fails silently. A Replanner's
// trajectory() is a view that stays valid until the replanner's next replan;
// take_trajectory() is a copy of its own.
#ifndef DCM_PLANNER_HPP
#define DCM_PLANNER_HPP

#include <dcm_planner.h>

#include <array>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dcm {

// A failed call: `code()` is the C ABI's (DCM_NO_SOLUTION, DCM_INVALID, DCM_TIME_LIMIT,
// DCM_VERIFICATION, DCM_INTERNAL), `what()` its message from dcm_last_error().
class Error : public std::runtime_error {
 public:
  Error(int code, const std::string &message) : std::runtime_error(message), code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

namespace detail {

inline void check(int code) {
  if (code != DCM_OK) {
    const char *message = dcm_last_error();
    throw Error(code, message != nullptr ? message : "dcm_planner: unknown error");
  }
}

struct PlanFree {
  void operator()(DcmPlan *p) const noexcept { dcm_plan_free(p); }
};
struct TrajectoryFree {
  void operator()(DcmTrajectory *t) const noexcept { dcm_trajectory_free(t); }
};
struct ReplannerFree {
  void operator()(DcmReplanner *r) const noexcept { dcm_replanner_free(r); }
};

}  // namespace detail

using Vec3 = std::array<double, 3>;

// A trajectory's read side, shared by an owned Trajectory and a Replanner's plan in force.
class TrajectoryView {
 public:
  explicit TrajectoryView(const DcmTrajectory *raw) : raw_(raw) {}

  // The number of nodes.
  std::size_t size() const { return dcm_trajectory_len(raw_); }

  // The state at node k (0 ≤ k < size()).
  DcmState node(std::size_t k) const {
    DcmState s{};
    detail::check(dcm_trajectory_node(raw_, k, &s));
    return s;
  }

  // The dense output at time t (s), within the trajectory's time span.
  DcmState sample(double t) const {
    DcmState s{};
    detail::check(dcm_trajectory_sample(raw_, t, &s));
    return s;
  }

  // The first and last nodes' times, s.
  double start_time() const { return node(0).t; }
  double end_time() const { return node(size() - 1).t; }

  // Writes the nodes as `dcm-plan plan -o` does (atomically, through devices and links).
  void write_csv(const std::string &path) const {
    detail::check(dcm_trajectory_write_csv(raw_, path.c_str()));
  }

  // Foot `foot` (the plan's order of feet: Plan::foot_name) at any finite `t`: at rest on its
  // contact, or swinging between contacts.
  DcmFootState foot(std::size_t foot, double t) const {
    DcmFootState s{};
    detail::check(dcm_trajectory_foot(raw_, foot, t, &s));
    return s;
  }

  const DcmTrajectory *raw() const noexcept { return raw_; }

 private:
  const DcmTrajectory *raw_;
};

// A planned trajectory, owned.
class Trajectory : public TrajectoryView {
 public:
  explicit Trajectory(DcmTrajectory *raw) : TrajectoryView(raw), owned_(raw) {}

 private:
  std::unique_ptr<DcmTrajectory, detail::TrajectoryFree> owned_;
};

// How to solve: the C ABI's options with their defaults.
struct SolveOptions {
  double time_limit_s = 0.0;  // wall-time limit of a solve (of each replan), s; 0: none
  int linear_solver = 0;      // 0: the native solver, 1: MUMPS (its solves take turns)

  DcmSolveOptions to_c() const {
    DcmSolveOptions o = dcm_solve_options_default();
    o.time_limit_s = time_limit_s;
    o.linear_solver = linear_solver;
    return o;
  }
};

// A footstep plan, validated.
class Plan {
 public:
  // Loads a plan file (YAML); a bad file throws with its field, line and column.
  static Plan load(const std::string &path) {
    DcmPlan *raw = nullptr;
    detail::check(dcm_plan_load(path.c_str(), &raw));
    return Plan(raw);
  }

  // Parses a plan from YAML text.
  static Plan parse(const std::string &yaml) {
    DcmPlan *raw = nullptr;
    detail::check(dcm_plan_parse(yaml.c_str(), &raw));
    return Plan(raw);
  }

  // Plans the walk.
  Trajectory solve(const SolveOptions &options = {}) const {
    const DcmSolveOptions c = options.to_c();
    DcmTrajectory *raw = nullptr;
    detail::check(dcm_solve(raw_.get(), &c, &raw));
    return Trajectory(raw);
  }

  // The plan's feet, in the order Trajectory::foot takes them.
  std::size_t foot_count() const noexcept { return dcm_plan_foot_count(raw_.get()); }
  std::string foot_name(std::size_t foot) const {
    const char *name = dcm_plan_foot_name(raw_.get(), foot);
    if (name == nullptr) {
      throw Error(DCM_INVALID, "foot " + std::to_string(foot) + " is out of range (the plan has " +
                                   std::to_string(foot_count()) + " feet)");
    }
    return name;
  }

  const DcmPlan *raw() const noexcept { return raw_.get(); }

 private:
  explicit Plan(DcmPlan *raw) : raw_(raw) {}
  std::unique_ptr<DcmPlan, detail::PlanFree> raw_;
};

// A plan held and replanned from measured states, as a walking controller does.
class Replanner {
 public:
  explicit Replanner(const Plan &plan, const SolveOptions &options = {}) {
    const DcmSolveOptions c = options.to_c();
    DcmReplanner *raw = nullptr;
    detail::check(dcm_replanner_new(plan.raw(), &c, &raw));
    raw_.reset(raw);
  }

  // Replans from the CoM position (m) and velocity (m/s) and omega (1/s; NaN: the plan's)
  // measured at time t (s). On failure the plan in force stays in force (last() says why).
  void replan_at(double t, const Vec3 &com, const Vec3 &com_velocity,
                 double omega = std::numeric_limits<double>::quiet_NaN()) {
    detail::check(dcm_replanner_replan_at(raw_.get(), t, com.data(), com_velocity.data(), omega));
  }

  // Replans over a receding window of `horizon_s` seconds (0: the whole plan).
  void set_horizon(double horizon_s) { detail::check(dcm_replanner_set_horizon(raw_.get(), horizon_s)); }

  // Lets replans move the footholds not yet on the ground within the plan's boxes.
  void set_step_adjustment(bool on) {
    detail::check(dcm_replanner_set_step_adjustment(raw_.get(), on ? 1 : 0));
  }

  // Where every contact of the plan in force stands.
  std::vector<DcmFoothold> footholds() const {
    std::vector<DcmFoothold> all(dcm_replanner_foothold_count(raw_.get()));
    for (std::size_t i = 0; i < all.size(); ++i) {
      detail::check(dcm_replanner_foothold(raw_.get(), i, &all[i]));
    }
    return all;
  }

  // The plan in force; valid until the next replan.
  TrajectoryView trajectory() const { return TrajectoryView(dcm_replanner_trajectory(raw_.get())); }

  // A copy of the plan in force, owned by the caller: a replan does not touch it (take it
  // under the lock that serializes this replanner's calls, then sample it on another thread).
  Trajectory take_trajectory() const {
    DcmTrajectory *raw = nullptr;
    detail::check(dcm_replanner_take_trajectory(raw_.get(), &raw));
    return Trajectory(raw);
  }

  // The state to follow at time t (s): the plan in force within its window and, beyond a
  // window's end, the latest plan that reaches the plan's end.
  DcmState sample(double t) const {
    DcmState s{};
    detail::check(dcm_replanner_sample(raw_.get(), t, &s));
    return s;
  }

  // How the latest replan went (its code, even when it threw; Ipopt's status, iterations,
  // warm or cold, seconds); throws DCM_INVALID before the first replan.
  DcmReplanInfo last() const {
    DcmReplanInfo info{};
    detail::check(dcm_replanner_last(raw_.get(), &info));
    return info;
  }

  DcmReplanner *raw() noexcept { return raw_.get(); }

 private:
  std::unique_ptr<DcmReplanner, detail::ReplannerFree> raw_;
};

}  // namespace dcm

#endif  // DCM_PLANNER_HPP
