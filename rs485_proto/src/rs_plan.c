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

rs_status_t rs_plan_torque_0x200(rs_plan_t *plan) {
  static const uint16_t k_reply = RS_CMD_SEND_ALL_VALUES_1;
  if (plan == NULL) return RS_ERR_NULL;
  rs_status_t st = rs_plan_init(plan);
  for (unsigned j = 0; j < RS_NUM_JOINTS && st == RS_OK; ++j) {
    st = rs_plan_add(plan, (uint8_t)(RS_ADDR_JOINT_FIRST + j), RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND,
                     &k_reply, 1u);
  }
  return st;
}

rs_status_t rs_plan_round_robin(rs_plan_t *plan, unsigned rr_joint, unsigned n_replies) {
  static const uint16_t k_replies[3] = {RS_CMD_SEND_ALL_VALUES_1, RS_CMD_SEND_ALL_VALUES_2,
                                        RS_CMD_SEND_ALL_VALUES_3};
  if (plan == NULL) return RS_ERR_NULL;
  if (rr_joint >= RS_NUM_JOINTS || (n_replies != 2u && n_replies != 3u)) return RS_ERR_ARG;
  rs_status_t st = rs_plan_init(plan);
  for (unsigned j = 0; j < RS_NUM_JOINTS && st == RS_OK; ++j) {
    const uint8_t addr = (uint8_t)(RS_ADDR_JOINT_FIRST + j);
    if (j == rr_joint) {
      st = rs_plan_add(plan, addr, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, k_replies, n_replies);
    } else {
      st = rs_plan_add(plan, addr, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND, k_replies, 1u);
    }
  }
  return st;
}

rs_status_t rs_plan_add_finger(rs_plan_t *plan, unsigned finger) {
  static const uint16_t k_reply = RS_CMD_SEND_POSITION_CURRENT;
  if (plan == NULL) return RS_ERR_NULL;
  if (finger >= RS_NUM_FINGERS) return RS_ERR_ARG;
  return rs_plan_add(plan, (uint8_t)(RS_ADDR_FINGER_FIRST + finger), RS_CMD_GET_POSITION_COMMAND, &k_reply, 1u);
}

size_t rs_plan_cmd_count(const rs_plan_t *plan) {
  if (plan == NULL) return 0;
  return plan->n_entries < RS_PLAN_MAX_ENTRIES ? plan->n_entries : RS_PLAN_MAX_ENTRIES;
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

const char *rs_duplex_name(rs_duplex_t d) {
  switch (d) {
    case RS_DUPLEX_HALF: return "half";
    case RS_DUPLEX_FULL: return "full";
  }
  return "invalid";
}

rs_status_t rs_duplex_from_name(const char *name, rs_duplex_t *out) {
  if (name == NULL || out == NULL) return RS_ERR_NULL;
  if (strcmp(name, "half") == 0) {
    *out = RS_DUPLEX_HALF;
  } else if (strcmp(name, "full") == 0) {
    *out = RS_DUPLEX_FULL;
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
  p->duplex = RS_DUPLEX_HALF;
  p->latency_ns = 0u;
}

static uint64_t div_ceil_u64(uint64_t a, uint64_t b) { return a / b + ((a % b) != 0u ? 1u : 0u); }

/* Times below are kept in ns x baud ("scaled"): a bit is 1e9 scaled units
 * and a nanosecond is `baud` units, so wire time and fixed delays add up
 * exactly; the result is rounded up to whole ns once. The largest value,
 * 45 messages x (25 bytes x 11 bits x 1e9 + 1 s of gap x 1e8 baud) plus 1 s
 * of latency, is 4.6e18 < 2^64. */
static bool params_ok(const rs_plan_t *plan, const rs_budget_params_t *p) {
  return p->baud != 0u && p->baud <= RS_BUDGET_MAX_BAUD && p->gap_ns_per_msg <= RS_BUDGET_MAX_DELAY_NS &&
         p->latency_ns <= RS_BUDGET_MAX_DELAY_NS && rs_uart_bits_per_byte(p->format) != 0u && rs_frame_size(p->framing) != 0u &&
         (p->duplex == RS_DUPLEX_HALF || p->duplex == RS_DUPLEX_FULL) && plan->n_entries <= RS_PLAN_MAX_ENTRIES;
}

/* Cycle time of plan at baud (scaled units), and each direction's share. */
static uint64_t bus_time_scaled(const rs_plan_t *plan, const rs_budget_params_t *p, uint32_t baud,
                                uint64_t *out_scaled, uint64_t *in_scaled) {
  const uint64_t msg_bits = (uint64_t)rs_frame_size(p->framing) * rs_uart_bits_per_byte(p->format);
  const uint64_t msg = msg_bits * NS_PER_S + (uint64_t)p->gap_ns_per_msg * baud;
  const uint64_t latency = (uint64_t)p->latency_ns * baud;
  uint64_t cmd_end = 0u, reply_end = 0u, in_total = 0u;
  for (size_t i = 0; i < plan->n_entries; ++i) {
    const uint64_t replies = (uint64_t)plan->entry[i].n_replies * msg;
    cmd_end += msg;
    in_total += replies;
    if (replies == 0u) continue;
    /* Full duplex: this actuator starts once its own message is in (plus the
     * latency) and the return line is free. */
    const uint64_t start = cmd_end + latency > reply_end ? cmd_end + latency : reply_end;
    reply_end = start + replies;
  }
  if (out_scaled != NULL) *out_scaled = cmd_end;
  if (in_scaled != NULL) *in_scaled = in_total;
  if (p->duplex == RS_DUPLEX_HALF) return cmd_end + (in_total > 0u ? latency + in_total : 0u);
  return cmd_end > reply_end ? cmd_end : reply_end;
}

uint64_t rs_budget_bus_time_ns(const rs_plan_t *plan, const rs_budget_params_t *p) {
  if (plan == NULL || p == NULL || !params_ok(plan, p)) return 0u;
  return div_ceil_u64(bus_time_scaled(plan, p, p->baud, NULL, NULL), p->baud);
}

/* The allowed bus time of a rate with the margin, as rs_budget_compute has it. */
static uint64_t allowed_ns_at(uint64_t rate_Hz, uint32_t margin_permille) {
  return (NS_PER_S / rate_Hz) * (1000u - margin_permille) / 1000u;
}

rs_status_t rs_budget_compute(const rs_plan_t *plan, const rs_budget_params_t *p, rs_budget_t *out) {
  if (plan == NULL || p == NULL || out == NULL) return RS_ERR_NULL;
  if (p->rate_Hz == 0u || p->margin_permille >= 1000u || !params_ok(plan, p)) return RS_ERR_ARG;

  memset(out, 0, sizeof *out);
  const unsigned bpb = rs_uart_bits_per_byte(p->format);
  const size_t msgs = rs_plan_msg_count(plan);
  out->msgs_per_cycle = (uint32_t)msgs;
  out->bytes_per_cycle = (uint32_t)(msgs * rs_frame_size(p->framing));
  out->bits_per_cycle = out->bytes_per_cycle * bpb;

  uint64_t out_s = 0u, in_s = 0u;
  const uint64_t bus_s = bus_time_scaled(plan, p, p->baud, &out_s, &in_s);
  out->bus_time_ns = div_ceil_u64(bus_s, p->baud);
  out->out_ns = div_ceil_u64(out_s, p->baud);
  out->in_ns = div_ceil_u64(in_s, p->baud);
  out->period_ns = NS_PER_S / p->rate_Hz;
  out->allowed_ns = allowed_ns_at(p->rate_Hz, p->margin_permille);
  out->headroom_ns = (int64_t)out->allowed_ns - (int64_t)out->bus_time_ns;
  out->fits = out->bus_time_ns <= out->allowed_ns;
  const uint64_t load = div_ceil_u64(out->bus_time_ns * 1000u, out->period_ns);
  out->load_permille = load > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)load;
  out->bits_per_s = (uint64_t)out->bits_per_cycle * p->rate_Hz;

  /* Least baud that fits: the bus time only falls as the baud rises, so a
   * bisection over the baud finds it (exact for either duplex model). */
  if (div_ceil_u64(bus_time_scaled(plan, p, RS_BUDGET_MAX_BAUD, NULL, NULL), RS_BUDGET_MAX_BAUD) >
      out->allowed_ns) {
    out->min_baud = 0u;
  } else {
    uint32_t lo = 1u, hi = RS_BUDGET_MAX_BAUD; /* hi fits */
    while (lo < hi) {
      const uint32_t mid = lo + (hi - lo) / 2u;
      if (div_ceil_u64(bus_time_scaled(plan, p, mid, NULL, NULL), mid) <= out->allowed_ns) {
        hi = mid;
      } else {
        lo = mid + 1u;
      }
    }
    out->min_baud = hi;
  }

  /* Highest whole rate whose allowed time still holds the bus time. */
  if (out->bus_time_ns == 0u) {
    out->max_rate_Hz = 0xFFFFFFFFu;
  } else {
    uint64_t r = NS_PER_S * (1000u - p->margin_permille) / (1000u * out->bus_time_ns);
    while (r > 0u && allowed_ns_at(r, p->margin_permille) < out->bus_time_ns) r--;
    while (r < NS_PER_S && allowed_ns_at(r + 1u, p->margin_permille) >= out->bus_time_ns) r++;
    out->max_rate_Hz = (uint32_t)r;
  }
  return RS_OK;
}
