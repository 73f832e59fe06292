/* A controller's two threads on one replanner, in C: a replanning worker, and a sampling
 * thread that samples its own copy of the plan in force (dcm_replanner_take_trajectory, taken
 * under the lock that serializes the replanner's calls) 10 000 times; then each new code and
 * dcm_replanner_last from C. Run under valgrind's helgrind (no data race) and memcheck by
 * capi/test.sh. Usage: threads PLAN.yaml */
#include <dcm_planner.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

static DcmReplanner *replanner;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static int done;  /* guarded by `lock` */
static int failures;  /* written by the main thread only, after the joins */
static int replan_failures, sample_failures;

static void *replanning(void *unused) {
  (void)unused;
  for (int j = 0; j < 5; ++j) {
    const double t = 1.0 + 0.1 * j;
    pthread_mutex_lock(&lock);
    DcmState s;
    if (dcm_replanner_sample(replanner, t, &s) != DCM_OK) ++replan_failures;
    const double com[3] = {s.com[0] + 0.002, s.com[1], s.com[2]};
    if (dcm_replanner_replan_at(replanner, t, com, s.com_velocity, NAN) != DCM_OK) {
      fprintf(stderr, "replan at %g: %s\n", t, dcm_last_error());
      ++replan_failures;
    }
    pthread_mutex_unlock(&lock);
  }
  pthread_mutex_lock(&lock);
  done = 1;
  pthread_mutex_unlock(&lock);
  return NULL;
}

static void *sampling(void *unused) {
  (void)unused;
  long samples = 0;
  for (;;) {
    DcmTrajectory *copy = NULL;
    pthread_mutex_lock(&lock);
    const int finished = done;
    if (dcm_replanner_take_trajectory(replanner, &copy) != DCM_OK) ++sample_failures;
    pthread_mutex_unlock(&lock);
    for (int i = 0; i < 100; ++i, ++samples) {
      DcmState s;
      const double t = 1.0 + (double)(samples % 3000) * 1e-3;
      if (dcm_trajectory_sample(copy, t, &s) != DCM_OK || !isfinite(s.dcm[0])) ++sample_failures;
    }
    dcm_trajectory_free(copy);
    if (finished && samples >= 10000) break;
  }
  return NULL;
}

static void expect(int ok, const char *what) {
  if (!ok) {
    fprintf(stderr, "FAILED: %s (%s)\n", what, dcm_last_error());
    ++failures;
  }
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s PLAN.yaml\n", argv[0]);
    return 2;
  }
  DcmPlan *plan = NULL;
  if (dcm_plan_load(argv[1], &plan) != DCM_OK) {
    fprintf(stderr, "%s\n", dcm_last_error());
    return 2;
  }
  DcmSolveOptions options = dcm_solve_options_default();
  expect(dcm_replanner_new(plan, &options, &replanner) == DCM_OK, "a replanner");
  DcmReplanInfo info;
  expect(dcm_replanner_last(replanner, &info) == DCM_INVALID, "no replan yet: DCM_INVALID");

  pthread_t a, b;
  pthread_create(&a, NULL, replanning, NULL);
  pthread_create(&b, NULL, sampling, NULL);
  pthread_join(a, NULL);
  pthread_join(b, NULL);
  expect(replan_failures == 0, "every replan took over");
  expect(sample_failures == 0, "every sample of the copies");

  expect(dcm_replanner_last(replanner, &info) == DCM_OK && info.code == DCM_OK &&
             info.ipopt_status == 0 && info.iterations > 0 && info.warm == 1 && info.seconds > 0.0,
         "the last replan's figures");
  DcmState s;
  expect(dcm_replanner_sample(replanner, 1e6, &s) == DCM_OK && isfinite(s.dcm[0]),
         "the replanner sampled past the end");
  const double com[3] = {s.com[0], s.com[1], s.com[2]};
  expect(dcm_replanner_replan_at(replanner, 1.5, NULL, com, NAN) == DCM_INVALID,
         "a NULL CoM: DCM_INVALID");
  expect(dcm_replanner_last(replanner, &info) == DCM_OK && info.code == DCM_INVALID &&
             info.ipopt_status == DCM_NO_IPOPT_STATUS && info.iterations == -1,
         "the refused replan's figures");
  dcm_replanner_free(replanner);

  /* A deadline that passes, and options of the wrong size. */
  DcmTrajectory *tr = NULL;
  options.time_limit_s = 1e-6;
  expect(dcm_solve(plan, &options, &tr) == DCM_TIME_LIMIT && tr == NULL, "DCM_TIME_LIMIT");
  options = dcm_solve_options_default();
  options.size = sizeof options - 1;
  expect(dcm_solve(plan, &options, &tr) == DCM_INVALID && tr == NULL, "a wrong size: DCM_INVALID");
  dcm_plan_free(plan);
  printf("threads: %s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
