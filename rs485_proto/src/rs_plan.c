/* rs_plan.c - bus plan of one cycle and its time budget (integer math). */
#include "rs485/rs_plan.h"

#include <string.h>

#define NS_PER_S 1000000000ull

rs_status_t rs_plan_init(rs_plan_t *plan) {
  if (plan == NULL) return RS_ERR_NULL;
  memset(plan, 0, sizeof *plan);
  return RS_OK;
}

int rs_plan_find(const rs_plan_t *plan, uint8_t addr) {
  if (plan == NULL) return -1;
  for (size_t i = 0; i < plan->n_entries && i < RS_PLAN_MAX_ENTRIES; ++i) {
    if (plan->entry[i].addr == addr) return (int)i;
  }
  return -1;
}

bool rs_plan_expects(const rs_plan_t *plan, uint8_t addr, uint16_t reply_cmd, unsigned *slot_out) {
  const int i = rs_plan_find(plan, addr);
  if (i < 0) return false;
  const rs_plan_entry_t *e = &plan->entry[(size_t)i];
  for (unsigned k = 0; k < e->n_replies && k < RS_PLAN_MAX_REPLIES; ++k) {
    if (e->reply_cmd[k] == reply_cmd) {
      if (slot_out != NULL) *slot_out = k;
      return true;
    }
  }
  return false;
}

rs_status_t rs_plan_add(rs_plan_t *plan, uint8_t addr, uint16_t cmd, const uint16_t *reply_cmd,
                        size_t n_replies) {
  if (plan == NULL) return RS_ERR_NULL;
  if (n_replies > 0u && reply_cmd == NULL) return RS_ERR_NULL;
  if (plan->n_entries >= RS_PLAN_MAX_ENTRIES) return RS_ERR_FULL;
  if (n_replies > RS_PLAN_MAX_REPLIES) return RS_ERR_ARG;
  if (!rs_addr_is_actuator(addr)) return RS_ERR_ADDR_DST;
  if (rs_plan_find(plan, addr) >= 0) return RS_ERR_ARG;
  const rs_cmd_info_t *c = rs_cmd_find(cmd);
  if (c == NULL) return RS_ERR_CMD_UNKNOWN;
  if (c->dir == RS_DIR_FROM_ACTUATOR) return RS_ERR_DIRECTION;
  for (size_t i = 0; i < n_replies; ++i) {
    const rs_cmd_info_t *r = rs_cmd_find(reply_cmd[i]);
    if (r == NULL) return RS_ERR_CMD_UNKNOWN;
    if (r->dir == RS_DIR_TO_ACTUATOR) return RS_ERR_DIRECTION;
  }
  rs_plan_entry_t *e = &plan->entry[plan->n_entries];
  memset(e, 0, sizeof *e);
  e->addr = addr;
  e->cmd = cmd;
  e->n_replies = (uint8_t)n_replies;
  for (size_t i = 0; i < n_replies; ++i) e->reply_cmd[i] = reply_cmd[i];
  plan->n_entries++;
  return RS_OK;
}

rs_status_t rs_plan_torque(rs_plan_t *plan, unsigned n_replies) {
  static const uint16_t k_replies[3] = {RS_CMD_SEND_ALL_VALUES_1, RS_CMD_SEND_ALL_VALUES_2,
                                        RS_CMD_SEND_ALL_VALUES_3};
  if (plan == NULL) return RS_ERR_NULL;
  if (n_replies != 2u && n_replies != 3u) return RS_ERR_ARG;
  rs_status_t st = rs_plan_init(plan);
  for (unsigned j = 0; j < RS_NUM_JOINTS && st == RS_OK; ++j) {
    st = rs_plan_add(plan, (uint8_t)(RS_ADDR_JOINT_FIRST + j), RS_CMD_GET_POSITION_COMMAND_ALL_VALUES,
                     k_replies, n_replies);
  }
  return st;
}

size_t rs_plan_msg_count(const rs_plan_t *plan) {
  if (plan == NULL) return 0;
  size_t n = 0;
  for (size_t i = 0; i < plan->n_entries && i < RS_PLAN_MAX_ENTRIES; ++i) {
    n += 1u + plan->entry[i].n_replies;
  }
  return n;
}

unsigned rs_uart_bits_per_byte(rs_uart_format_t fmt) {
  switch (fmt) {
    case RS_UART_8N1: return 10u; /* start + 8 data + stop */
    case RS_UART_8E1: return 11u; /* start + 8 data + parity + stop */
    case RS_UART_8N2: return 11u; /* start + 8 data + 2 stop */
  }
  return 0u;
}

const char *rs_uart_format_name(rs_uart_format_t fmt) {
  switch (fmt) {
    case RS_UART_8N1: return "8N1";
    case RS_UART_8E1: return "8E1";
    case RS_UART_8N2: return "8N2";
  }
  return "invalid";
}

rs_status_t rs_uart_format_from_name(const char *name, rs_uart_format_t *out) {
  if (name == NULL || out == NULL) return RS_ERR_NULL;
  if (strcmp(name, "8N1") == 0) {
    *out = RS_UART_8N1;
  } else if (strcmp(name, "8E1") == 0) {
    *out = RS_UART_8E1;
  } else if (strcmp(name, "8N2") == 0) {
    *out = RS_UART_8N2;
  } else {
    return RS_ERR_PARSE;
  }
  return RS_OK;
}

void rs_budget_params_default(rs_budget_params_t *p) {
  if (p == NULL) return;
  p->baud = 0;
  p->format = RS_UART_8N1;
  p->framing = RS_FRAMING_RAW;
  p->rate_Hz = 500u;
  p->margin_permille = 200u;
  p->gap_ns_per_msg = 0u;
}

static uint64_t div_ceil_u64(uint64_t a, uint64_t b) { return a / b + ((a % b) != 0u ? 1u : 0u); }

rs_status_t rs_budget_compute(const rs_plan_t *plan, const rs_budget_params_t *p, rs_budget_t *out) {
  if (plan == NULL || p == NULL || out == NULL) return RS_ERR_NULL;
  const unsigned bpb = rs_uart_bits_per_byte(p->format);
  const size_t fsize = rs_frame_size(p->framing);
  if (p->baud == 0u || p->rate_Hz == 0u || p->margin_permille >= 1000u || bpb == 0u || fsize == 0u)
    return RS_ERR_ARG;
  if (plan->n_entries > RS_PLAN_MAX_ENTRIES) return RS_ERR_ARG;

  memset(out, 0, sizeof *out);
  const size_t msgs = rs_plan_msg_count(plan);
  out->msgs_per_cycle = (uint32_t)msgs;
  out->bytes_per_cycle = (uint32_t)(msgs * fsize);
  out->bits_per_cycle = out->bytes_per_cycle * bpb;

  const uint64_t bits = out->bits_per_cycle;
  const uint64_t gaps_ns = (uint64_t)msgs * p->gap_ns_per_msg;
  const uint64_t wire_ns = div_ceil_u64(bits * NS_PER_S, p->baud);
  out->bus_time_ns = wire_ns + gaps_ns;
  out->period_ns = NS_PER_S / p->rate_Hz;
  out->allowed_ns = out->period_ns * (1000u - p->margin_permille) / 1000u;
  out->headroom_ns = (int64_t)out->allowed_ns - (int64_t)out->bus_time_ns;
  out->fits = out->bus_time_ns <= out->allowed_ns;
  const uint64_t load = div_ceil_u64(out->bus_time_ns * 1000u, out->period_ns);
  out->load_permille = load > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)load;
  out->bits_per_s = bits * p->rate_Hz;

  /* Least baud with bits / baud <= allowed - gaps. */
  if (out->allowed_ns > gaps_ns) {
    const uint64_t mb = div_ceil_u64(bits * NS_PER_S, out->allowed_ns - gaps_ns);
    out->min_baud = mb > 0xFFFFFFFFu ? 0u : (uint32_t)mb;
  } else {
    out->min_baud = 0u;
  }
  return RS_OK;
}
