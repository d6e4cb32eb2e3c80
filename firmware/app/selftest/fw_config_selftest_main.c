/* The compiled-in configuration on the MCU (or the host): converts and
 * validates it and prints the result (fw_config_dump.h); tests/cross
 * compares the two. Exit code 0 when the runtime accepted it. */
#include <stdio.h>

#include "fw_config_builtin.h"
#include "fw_config_dump.h"

int main(void)
{
  const int rc = fw_config_dump(&fw_config_builtin, fw_config_builtin_ini);
  fflush(stdout);
  return rc;
}
