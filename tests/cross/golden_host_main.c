/* Host side of the cross golden test: prints the same golden set as the Cortex-M self-test. */
#include <stdio.h>

#include "model_golden.h"

static void emit_line(void *ctx, const char *line) {
  (void)ctx;
  fputs(line, stdout);
  fputc('\n', stdout);
}

int main(void) { return jcm_golden_run(emit_line, NULL) > 0 ? 0 : 1; }
