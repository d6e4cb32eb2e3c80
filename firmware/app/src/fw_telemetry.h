/* jaco-fw telemetry on Linux: the sink that publishes the records' LCM
 * messages (fw_telem_record.h) with lcm_publish and prints supervisor
 * transitions to stderr. The cycle only copies a record into the port's SPSC
 * ring; everything else happens on the publisher thread. */
#ifndef JACO_FW_TELEMETRY_H
#define JACO_FW_TELEMETRY_H

#include <stdbool.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "fw_telem_record.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 4096 records = 8 s at 500 Hz (3 MB, locked): the publisher may stall that
 * long (a slow disk under file://) before the cycle starts to drop. */
#define FW_TELEM_RING_LEN 4096u

typedef struct fw_telem_sink {
  lcm_t *lcm;                   /* NULL: no publishing (url "none"), events still printed */
  lcm_t *live;                  /* NULL: none; else every message again, for watching ([lcm] live_url) */
  bool print_events;
  uint8_t buf[FW_TELEM_MSG_MAX];
  uint64_t publish_errors;      /* on lcm: the log's losses, in the run's report */
  uint64_t live_errors;         /* on live: a viewer's losses, never the log's */
} fw_telem_sink;

/* port_telem_sink_fn for fw_telem_rec. */
int fw_telem_sink_fn(void *ctx, const void *rec);

#ifdef __cplusplus
}
#endif
#endif
