/* Teleoperation in jaco-fw (fw_teleop.h). */
#define _GNU_SOURCE
#include "fw_teleop.h"

#include <errno.h>
#include <inttypes.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "jaco/port/status.h"

static const char *const k_source_names[] = {"spnav", "pendant", "replay"};

const char *fw_teleop_source_name(fw_tp_source s)
{
  return (unsigned)s < 3u ? k_source_names[s] : "?";
}

static void set_err(char *err, size_t cap, const char *msg)
{
  if (err && cap) snprintf(err, cap, "%s", msg);
}

/* The directory of path ("." for a bare name) exists and this process may create
 * files in it. */
static bool dir_writable(const char *path, char *dir, size_t dir_cap)
{
  const char *slash = strrchr(path, '/');
  if (!slash) {
    snprintf(dir, dir_cap, ".");
  } else if (slash == path) {
    snprintf(dir, dir_cap, "/");
  } else {
    snprintf(dir, dir_cap, "%.*s", (int)(slash - path), path);
  }
  struct stat st;
  if (stat(dir, &st) != 0) return false;
  if (!S_ISDIR(st.st_mode)) {
    errno = ENOTDIR;
    return false;
  }
  return access(dir, W_OK | X_OK) == 0;
}

int fw_teleop_check(const fw_options *o, char *err, size_t err_cap)
{
  char msg[768];
  if (strcmp(o->trajectory, "teleop") != 0) return 0;
  const bool have_operator = strcmp(o->op_can_interface, "none") != 0;
  if (o->tp_source == FW_TP_SOURCE_PENDANT && !have_operator) {
    set_err(err, err_cap, "teleop.source (--teleop-source) pendant needs the operator bus: set [operator] "
                          "can_interface (--operator-can-interface)");
    return FW_EXIT_USAGE;
  }
  if (have_operator && !o->op_require_enable) {
    set_err(err, err_cap, "operator.require_enable (--operator-require-enable) false with --trajectory teleop: "
                          "with an operator bus, teleoperation moves the arm only while enabled");
    return FW_EXIT_USAGE;
  }
  if (o->tp_source == FW_TP_SOURCE_REPLAY && o->tp_replay[0] == '\0') {
    set_err(err, err_cap, "teleop.replay (--teleop-replay): source replay needs a session file");
    return FW_EXIT_USAGE;
  }
  if (o->tp_source != FW_TP_SOURCE_REPLAY && o->tp_replay[0] != '\0') {
    snprintf(msg, sizeof msg, "teleop.replay (--teleop-replay) '%s' is only read with teleop.source replay (it is %s)",
             o->tp_replay, fw_teleop_source_name((fw_tp_source)o->tp_source));
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  if (o->tp_record[0] != '\0') {
    if (o->tp_source != FW_TP_SOURCE_SPNAV) {
      snprintf(msg, sizeof msg, "teleop.record (--teleop-record): only source spnav records a session (it is %s)",
               fw_teleop_source_name((fw_tp_source)o->tp_source));
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
    char dir[256];
    if (!dir_writable(o->tp_record, dir, sizeof dir)) {
      snprintf(msg, sizeof msg, "teleop.record (--teleop-record) '%s': directory '%s' %s", o->tp_record, dir,
               errno == ENOENT ? "does not exist" : errno == ENOTDIR ? "is not a directory" : "is not writable");
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  }
  return 0;
}

int fw_teleop_open(fw_teleop *t, const fw_options *o, const jc_config *cfg, char *err, size_t err_cap)
{
  memset(t, 0, sizeof *t);
  t->source = (fw_tp_source)o->tp_source;
  t->button[0] = cfg->teleop.button_fingers;
  t->button[1] = cfg->teleop.button_mode;
  t->period_ns = cfg->period_ns;
  t->last_event_ns = -1;
  t->record_path = o->tp_record[0] ? o->tp_record : NULL;
  t->spnav_cfg.socket = o->tp_socket[0] ? o->tp_socket : NULL;
  t->spnav_cfg.record_path = t->record_path;
  t->spnav_cfg.max_age_ns = cfg->teleop.input_max_age_ns;
  t->spnav_cfg.retry_ns = 500000000;
  if (t->source == FW_TP_SOURCE_REPLAY) {
    if (fw_tp_session_load(o->tp_replay, &t->session, err, err_cap) != 0) return FW_EXIT_USAGE;
  }
  return 0;
}

int fw_teleop_start(fw_teleop *t, const fw_operator *op, char *err, size_t err_cap)
{
  t->op = op;
  if (t->source == FW_TP_SOURCE_PENDANT) return op ? 0 : FW_EXIT_SETUP;
  if (t->source != FW_TP_SOURCE_SPNAV) return 0;
  if (port_spnav_start(&t->spnav, &t->spnav_cfg, err, err_cap) != PORT_OK) return FW_EXIT_SETUP;
  return 0;
}

/* Fig 6.4's two buttons of a per-device-button state. */
static void pick_buttons(fw_teleop *t, const uint32_t *presses_dev, uint32_t held)
{
  t->in.buttons = 0u;
  for (unsigned k = 0; k < JC_TP_NBUTTONS; k++) {
    t->in.presses[k] = presses_dev[t->button[k]];
    if (held & (1u << t->button[k])) t->in.buttons |= 1u << k;
  }
}

static void input_spnav(fw_teleop *t, int64_t now_ns)
{
  (void)now_ns;
  /* A read that found the writer busy every time keeps the previous copy. */
  (void)port_spnav_read(t->spnav, &t->snap);
  for (unsigned i = 0; i < JC_TP_NAXES; i++) t->in.axis[i] = t->snap.axis[i];
  pick_buttons(t, t->snap.presses, t->snap.buttons);
  t->in.t_ns = t->snap.t_ns;
  t->in.connected = t->snap.connected;
}

static void input_replay(fw_teleop *t, const jc_runtime *rt, int64_t now_ns)
{
  if (rt->seq.phase != JC_PHASE_RUN) {
    /* Until RUNNING: a connected device at rest (the FSM's baseline). */
    memset(t->in.axis, 0, sizeof t->in.axis);
    pick_buttons(t, t->presses_dev, t->buttons_dev);
    t->in.t_ns = now_ns;
    t->in.connected = true;
    return;
  }
  if (!t->replay_started || rt->seq.run_cycle0 != t->run_cycle0) {
    /* A new RUN (the first, or after a re-arm): the session from its start. */
    t->replay_started = true;
    t->run_cycle0 = rt->seq.run_cycle0;
    t->next = 0;
    t->last_event_ns = -1;
    t->buttons_dev = 0u;
    memset(t->in.axis, 0, sizeof t->in.axis);
  }
  /* Session time of the cycle about to run: 0 at the first RUN cycle, which thereby
   * sees the baseline and no event. */
  const int64_t t_run = (int64_t)(rt->seq.cycle - rt->seq.run_cycle0) * t->period_ns;
  while (t->next < t->session.n && t->session.ev[t->next].t_ns < t_run) {
    const fw_tp_event *e = &t->session.ev[t->next++];
    if (e->kind == FW_TP_EV_MOTION) {
      for (unsigned i = 0; i < JC_TP_NAXES; i++) t->in.axis[i] = e->axis[i];
    } else if (e->kind == FW_TP_EV_PRESS) {
      t->presses_dev[e->bnum]++;
      t->buttons_dev |= 1u << e->bnum;
    } else {
      t->buttons_dev &= ~(1u << e->bnum);
    }
    t->last_event_ns = e->t_ns;
  }
  pick_buttons(t, t->presses_dev, t->buttons_dev);
  /* Dated so that its age is the session's. */
  t->in.t_ns = now_ns - (t_run - (t->last_event_ns >= 0 ? t->last_event_ns : 0));
  t->in.connected = true;
}

static void input_pendant(fw_teleop *t, int64_t now_ns)
{
  jc_op_input pi;
  jc_op_input_at(&t->op->op, now_ns, &pi);
  for (unsigned i = 0; i < JC_TP_NAXES; i++) t->in.axis[i] = pi.axes[i];
  /* Presses: 0 -> 1 changes of the buttons the cycle sees. */
  const uint16_t rising = (uint16_t)(pi.buttons & (uint16_t)~t->pendant_buttons);
  for (unsigned k = 0; k < JC_TP_NBUTTONS; k++) {
    if (t->button[k] < 16u && (rising & (1u << t->button[k]))) t->in.presses[k]++;
  }
  t->pendant_buttons = pi.buttons;
  t->in.buttons = 0u;
  for (unsigned k = 0; k < JC_TP_NBUTTONS; k++) {
    if (t->button[k] < 16u && (pi.buttons & (1u << t->button[k]))) t->in.buttons |= 1u << k;
  }
  t->in.connected = pi.age_ns != INT64_MAX;
  /* The operator's own age limit zeroed a stale sample already; the generator's ages
   * it again from here. */
  t->in.t_ns = t->in.connected ? now_ns - pi.age_ns : 0;
}

void fw_teleop_input(fw_teleop *t, jc_runtime *rt, int64_t now_ns)
{
  switch (t->source) {
  case FW_TP_SOURCE_SPNAV:
    if (!t->spnav) return;
    input_spnav(t, now_ns);
    break;
  case FW_TP_SOURCE_REPLAY: input_replay(t, rt, now_ns); break;
  case FW_TP_SOURCE_PENDANT:
    if (!t->op) return;
    input_pendant(t, now_ns);
    break;
  }
  t->samples++;
  if (t->op != NULL && t->op->op.state != JC_OP_STATE_ENABLED) {
    /* With an operator bus, motion only while its machine is ENABLED: whatever the
     * source says, the axes read zero (the presses still count, so the modes do not
     * jump when the permit returns). The machine's own stop acts besides. */
    jc_tp_input gated = t->in;
    memset(gated.axis, 0, sizeof gated.axis);
    t->gated++;
    jc_runtime_set_teleop_input(rt, &gated);
    return;
  }
  jc_runtime_set_teleop_input(rt, &t->in);
}

void fw_teleop_stop(fw_teleop *t)
{
  if (t->spnav) {
    const port_spnav_counters c = port_spnav_counters_get(t->spnav);
    t->snap.connected = false;
    port_spnav_stop(t->spnav);
    t->spnav = NULL;
    t->final = c;
    t->have_final = true;
  }
  t->session_events = t->session.n;
  fw_tp_session_free(&t->session);
}

static const char *mode_name(unsigned m) { return jc_tp_mode_name((jc_tp_mode)m); }

/* The generator's flags in the summary, by bit: JC_TP_F_* of jaco/teleop.h (0x80 LAG,
 * 0x100 JOINT_SPEED). */
static const struct {
  const char *name;
  unsigned bit;
} k_flag_names[] = {{"stale", 0}, {"dead band", 1}, {"accel", 2}, {"box", 3}, {"margin", 4},
                    {"saturated", 5}, {"finger limit", 6}, {"lag", 7}, {"joint speed", 8}};
_Static_assert(JC_TP_F_STALE == 1u << 0 && JC_TP_F_DEADBAND == 1u << 1 && JC_TP_F_ACCEL == 1u << 2 &&
                   JC_TP_F_BOX == 1u << 3 && JC_TP_F_MARGIN == 1u << 4 && JC_TP_F_SATURATED == 1u << 5 &&
                   JC_TP_F_FINGER_LIMIT == 1u << 6,
               "the summary names the flags by bit");
#ifdef JC_TP_F_LAG
_Static_assert(JC_TP_F_LAG == 1u << 7 && JC_TP_F_JOINT_SPEED == 1u << 8, "the summary names the flags by bit");
#endif

void fw_teleop_print_summary(const fw_teleop *t, const fw_stats *st, const jc_runtime *rt, FILE *out)
{
  const fw_tp_stats *s = &st->tp;
  const double period_s = (double)t->period_ns * 1e-9;
  fprintf(out, "teleop source          %s", fw_teleop_source_name(t->source));
  if (t->source == FW_TP_SOURCE_SPNAV) {
    const port_spnav_counters c = t->spnav ? port_spnav_counters_get(t->spnav) : t->final;
    fprintf(out, ": events motion %" PRIu64 ", press %" PRIu64 ", release %" PRIu64 ", ignored %" PRIu64
                 "; connects %" PRIu64 ", disconnects %" PRIu64 ", holds without repeats %" PRIu64,
            c.motion, c.press, c.release, c.ignored, c.connects, c.disconnects, c.stalls);
    if (t->record_path) fprintf(out, "; recorded to %s (%" PRIu64 " write errors)", t->record_path, c.record_errors);
  } else if (t->source == FW_TP_SOURCE_REPLAY) {
    fprintf(out, ": %zu events, %zu replayed", t->session.n ? t->session.n : t->session_events, t->next);
  }
  fputc('\n', out);
  fprintf(out, "teleop modes           %" PRIu64 " cycles:", s->cycles);
  for (unsigned m = 0; m < 4u; m++) {
    fprintf(out, " %s %.3f s", mode_name(m), (double)s->mode_cycles[m] * period_s);
  }
  fprintf(out, "; transitions %u\n", (unsigned)s->transitions);
  if (s->transitions > 0u) {
    fprintf(out, "teleop transitions    ");
    const unsigned n = s->transitions < FW_TP_TRANSITION_LOG ? s->transitions : FW_TP_TRANSITION_LOG;
    for (unsigned i = 0; i < n; i++) {
      fprintf(out, " %s->%s@%" PRIu64, mode_name(s->log[i].from), mode_name(s->log[i].to), s->log[i].cycle);
    }
    fprintf(out, "%s\n", s->transitions > n ? " ..." : "");
  }
  fprintf(out, "teleop limited cycles ");
  for (size_t i = 0; i < sizeof k_flag_names / sizeof k_flag_names[0]; i++) {
    fprintf(out, "%s %s %" PRIu64, i ? "," : "", k_flag_names[i].name, s->flag_cycles[k_flag_names[i].bit]);
  }
  fputc('\n', out);
  fprintf(out, "teleop reference max   |v| %.4f m/s, |w| %.4f rad/s\n", s->v_max_m_s, s->w_max_rad_s);
  if (rt->cfg.fingers) {
    const jc_rt_finger_data *f = &rt->fing;
    fprintf(out, "fingers                known 0x%x, lost 0x%x; missing %u %u %u, rejected %u %u %u\n",
            (unsigned)f->known_mask, (unsigned)f->lost_mask, (unsigned)f->missing[0], (unsigned)f->missing[1],
            (unsigned)f->missing[2], (unsigned)f->rejected[0], (unsigned)f->rejected[1], (unsigned)f->rejected[2]);
  } else {
    fprintf(out, "fingers                off\n");
  }
}
