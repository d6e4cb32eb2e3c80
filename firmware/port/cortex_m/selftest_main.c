/* Model self-test on a Cortex-M under QEMU: prints the golden set through semihosting;
   exit code 0 on success (tests/cross compares the output with the host's). */
#include <stdio.h>

#include "model_golden.h"

static void emit_line(void *ctx, const char *line) {
  (void)ctx;
  fputs(line, stdout);
  fputc('\n', stdout);
}

int main(void) {
  int n = jcm_golden_run(emit_line, NULL);
  fflush(stdout);
  return n > 0 ? 0 : 1;
}
