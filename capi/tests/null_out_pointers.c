/* A valid plan loaded or parsed for a NULL out-pointer is refused with DCM_INVALID and
 * leaks nothing (run under valgrind by capi/test.sh). Usage: null_out_pointers PLAN.yaml */
#include <dcm_planner.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int expect_invalid(const char *what, int code) {
  if (code != DCM_INVALID) {
    fprintf(stderr, "%s: expected DCM_INVALID, got %d (%s)\n", what, code, dcm_last_error());
    return 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s PLAN.yaml\n", argv[0]);
    return 2;
  }
  FILE *f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 2;
  }
  static char yaml[1 << 20];
  size_t n = fread(yaml, 1, sizeof yaml - 1, f);
  fclose(f);
  yaml[n] = '\0';
  int failed = expect_invalid("dcm_plan_load(path, NULL)", dcm_plan_load(argv[1], NULL)) +
               expect_invalid("dcm_plan_parse(yaml, NULL)", dcm_plan_parse(yaml, NULL));
  /* The same plan with an out-pointer is valid: the refusals above were for NULL alone. */
  struct DcmPlan *plan = NULL;
  if (dcm_plan_parse(yaml, &plan) != DCM_OK) {
    fprintf(stderr, "dcm_plan_parse: %s\n", dcm_last_error());
    failed++;
  }
  dcm_plan_free(plan);
  return failed ? 1 : 0;
}
