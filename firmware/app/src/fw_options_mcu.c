/* fw_options_to_core on the MCU: its bus is the board's UART, so link.device
 * names nothing there (jaco-fw-config-gen checked it as jaco-fw does). */
#include "fw_options.h"

int fw_options_to_core(const fw_options *o, jc_config *cfg, char *err, size_t err_cap)
{
  return fw_options_convert(o, cfg, err, err_cap);
}
