/* The SocketCAN operator bus (firmware/port/posix/src/port_opbus.c) against a
 * real kernel: run inside the test VM (vm_port_opbus, vcan0 and vcan1 up), and
 * on the build machine's kernel (port_opbus_no_af_can).
 * Linked statically: the VM has no C library of its own.
 *
 *   test_port_opbus [LOG_PATH]     the VM test; LOG_PATH: the port's candump log
 *   test_port_opbus no-af-can      open must fail with the AF_CAN message
 *   test_port_opbus host-kernel    no-af-can on a kernel without AF_CAN, else the
 *                                  missing-interface message
 */
#define _GNU_SOURCE
#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "jaco/port/clock.h"
#include "jaco/port/opbus.h"

static int g_pass, g_fail;

#define CHECK(cond)                                                              \
  do {                                                                           \
    if (cond) {                                                                  \
      g_pass++;                                                                  \
    } else {                                                                     \
      g_fail++;                                                                  \
      printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                     \
    }                                                                            \
  } while (0)

#define CHECK_EQ_U(a, b)                                                         \
  do {                                                                           \
    unsigned long long a_ = (unsigned long long)(a), b_ = (unsigned long long)(b); \
    if (a_ == b_) {                                                              \
      g_pass++;                                                                  \
    } else {                                                                     \
      g_fail++;                                                                  \
      printf("FAIL %s:%d: %s == %s (%llu != %llu)\n", __FILE__, __LINE__, #a, #b, a_, b_); \
    }                                                                            \
  } while (0)

static const uint32_t k_ids[] = {0x181, 0x701};

static void sleep_ms(long ms)
{
  struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
  nanosleep(&ts, NULL);
}

/* A second raw socket on the same interface: the other node of the bus. */
static int peer_open(const char *ifname, bool errors_too)
{
  int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    return -1;
  }
  if (errors_too) {
    can_err_mask_t m = CAN_ERR_MASK;
    setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof m);
  }
  struct sockaddr_can a;
  memset(&a, 0, sizeof a);
  a.can_family = AF_CAN;
  a.can_ifindex = (int)if_nametoindex(ifname);
  if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

static bool peer_send(int fd, canid_t id, uint8_t len, const uint8_t *data)
{
  struct can_frame cf;
  memset(&cf, 0, sizeof cf);
  cf.can_id = id;
  cf.len = len;
  if (data) {
    memcpy(cf.data, data, len);
  }
  for (int tries = 0; tries < 1000; tries++) {
    if (write(fd, &cf, sizeof cf) == (ssize_t)sizeof cf) {
      return true;
    }
    if (errno != ENOBUFS && errno != EAGAIN) {
      return false;
    }
    sleep_ms(1);
  }
  return false;
}

/* The next frame the peer reads within timeout_ms; false if none. */
static bool peer_recv(int fd, struct can_frame *cf, int timeout_ms)
{
  struct pollfd p = {fd, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) {
    return false;
  }
  return read(fd, cf, sizeof *cf) == (ssize_t)sizeof *cf;
}

/* Receives until n frames arrived or timeout_ms passed; returns how many. */
static size_t wait_rx(port_opbus *b, port_can_frame *out, size_t n, int timeout_ms)
{
  size_t got = 0;
  int64_t end = port_clock_now_ns() + (int64_t)timeout_ms * 1000000LL;
  while (got < n && port_clock_now_ns() < end) {
    got += port_opbus_receive(b, out + got, n - got);
    if (got < n) {
      sleep_ms(1);
    }
  }
  return got;
}

static port_can_state wait_state(port_opbus *b, port_can_state want, int timeout_ms)
{
  int64_t end = port_clock_now_ns() + (int64_t)timeout_ms * 1000000LL;
  port_can_state s;
  while ((s = port_opbus_state(b, NULL)) != want && port_clock_now_ns() < end) {
    sleep_ms(1);
  }
  return s;
}

static port_opbus *open_bus(const char *ifname, const char *log_path)
{
  port_opbus_config cfg = {ifname, k_ids, 2, log_path};
  port_opbus *b = NULL;
  char why[256];
  port_status_t st = port_opbus_open(&b, &cfg, why, sizeof why);
  if (st != PORT_OK) {
    printf("open %s: %s\n", ifname, why);
  }
  return b;
}

static int cmp_i64(const void *a, const void *b)
{
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

/* Admitted ids arrive with their data and a receive time; other ids, extended
 * and remote frames are kept out by the kernel's filter. */
static void test_filters(port_opbus *b, int peer)
{
  const uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  int64_t t0 = port_clock_now_ns();
  CHECK(peer_send(peer, 0x182, 2, d));                       /* not admitted */
  CHECK(peer_send(peer, 0x181 | CAN_EFF_FLAG, 8, d));        /* extended, same low bits */
  CHECK(peer_send(peer, 0x181 | CAN_RTR_FLAG, 0, NULL));     /* remote */
  CHECK(peer_send(peer, 0x701 | CAN_RTR_FLAG, 1, NULL));     /* remote */
  CHECK(peer_send(peer, 0x181, 8, d));
  CHECK(peer_send(peer, 0x701, 1, d + 4));
  CHECK(peer_send(peer, 0x180, 0, NULL));                    /* not admitted */
  port_can_frame f[4];
  size_t n = wait_rx(b, f, 2, 2000);
  sleep_ms(50);
  n += port_opbus_receive(b, f + n, 4 - n);
  int64_t t1 = port_clock_now_ns();
  CHECK_EQ_U(n, 2);
  if (n >= 2) {
    CHECK_EQ_U(f[0].id, 0x181);
    CHECK_EQ_U(f[0].len, 8);
    CHECK(memcmp(f[0].data, d, 8) == 0);
    CHECK(f[0].t_ns >= t0 && f[0].t_ns <= t1);
    CHECK_EQ_U(f[1].id, 0x701);
    CHECK_EQ_U(f[1].len, 1);
    CHECK_EQ_U(f[1].data[0], 5);
    CHECK(f[1].t_ns >= f[0].t_ns && f[1].t_ns <= t1);
  }
  CHECK_EQ_U(port_opbus_counters_get(b).rx_frames, 2);
}

/* Frame written by the peer -> t_ns in the ring: the port's receive latency. */
static void test_latency(port_opbus *b, int peer)
{
  enum { N = 200 };
  static int64_t lat[N];
  size_t ok = 0;
  for (int i = 0; i < N; i++) {
    uint8_t d = (uint8_t)i;
    int64_t t0 = port_clock_now_ns();
    if (!peer_send(peer, 0x181, 1, &d)) {
      continue;
    }
    port_can_frame f;
    if (wait_rx(b, &f, 1, 1000) == 1 && f.data[0] == d) {
      lat[ok++] = f.t_ns - t0;
    }
  }
  CHECK_EQ_U(ok, N);
  if (ok > 0) {
    qsort(lat, ok, sizeof lat[0], cmp_i64);
    printf("receive latency (peer write -> t_ns), %zu frames: median %.1f us, p99 %.1f us, max %.1f us\n", ok,
           (double)lat[ok / 2] / 1e3, (double)lat[ok * 99 / 100] / 1e3, (double)lat[ok - 1] / 1e3);
    CHECK(lat[0] > 0);
  }
}

/* What the cycle queues reaches the other node; our own frames do not come
 * back into our ring (RECV_OWN_MSGS off) even on an admitted id. */
static void test_send(port_opbus *b, int peer)
{
  port_opbus_counters c0 = port_opbus_counters_get(b);
  port_can_frame f = {0x281, 3, {0xA, 0xB, 0xC}, 0};
  CHECK(port_opbus_send(b, &f));
  port_can_frame own = {0x181, 1, {0x55}, 0};
  CHECK(port_opbus_send(b, &own));
  struct can_frame cf;
  CHECK(peer_recv(peer, &cf, 2000));
  CHECK_EQ_U(cf.can_id, 0x281);
  CHECK_EQ_U(cf.len, 3);
  CHECK(cf.data[0] == 0xA && cf.data[1] == 0xB && cf.data[2] == 0xC);
  CHECK(peer_recv(peer, &cf, 2000));
  CHECK_EQ_U(cf.can_id, 0x181);
  /* The peer can read a frame before the port's thread counts its write. */
  int64_t end = port_clock_now_ns() + 2000000000LL;
  while (port_opbus_counters_get(b).tx_frames - c0.tx_frames < 2 && port_clock_now_ns() < end) {
    sleep_ms(2);
  }
  sleep_ms(50);
  port_can_frame back[2];
  CHECK_EQ_U(port_opbus_receive(b, back, 2), 0);
  port_opbus_counters c1 = port_opbus_counters_get(b);
  CHECK_EQ_U(c1.tx_frames - c0.tx_frames, 2);
  CHECK_EQ_U(c1.rx_frames - c0.rx_frames, 0);
}

/* 300 frames with nobody consuming: the ring keeps the oldest 256 and counts
 * the rest as rx_dropped. */
static void test_ring_full(port_opbus *b, int peer)
{
  port_opbus_counters c0 = port_opbus_counters_get(b);
  enum { N = 300, RING = 256 };
  for (int i = 0; i < N; i++) {
    uint8_t d[2] = {(uint8_t)(i & 0xFF), (uint8_t)(i >> 8)};
    if (!peer_send(peer, 0x181, 2, d)) {
      printf("peer send %d failed: %s\n", i, strerror(errno));
      break;
    }
  }
  int64_t end = port_clock_now_ns() + 3000000000LL;
  while (port_opbus_counters_get(b).rx_frames - c0.rx_frames < N && port_clock_now_ns() < end) {
    sleep_ms(2);
  }
  static port_can_frame f[N];
  size_t n = port_opbus_receive(b, f, N);
  port_opbus_counters c1 = port_opbus_counters_get(b);
  CHECK_EQ_U(c1.rx_frames - c0.rx_frames, N);
  CHECK_EQ_U(n, RING);
  CHECK_EQ_U(c1.rx_dropped - c0.rx_dropped, N - RING);
  bool in_order = true;
  for (size_t i = 0; i < n; i++) {
    in_order = in_order && (f[i].data[0] | (f[i].data[1] << 8)) == (int)i;
  }
  CHECK(in_order);
  CHECK_EQ_U(port_opbus_receive(b, f, N), 0);
}

static bool send_error(int peer, canid_t cls, uint8_t crtl)
{
  uint8_t d[CAN_ERR_DLC] = {0, crtl, 0, 0, 0, 0, 0, 0};
  return peer_send(peer, CAN_ERR_FLAG | cls, CAN_ERR_DLC, d);
}

/* Error reports written by the peer (a raw socket may send an id with
 * CAN_ERR_FLAG; vcan delivers it as the controller's report). */
static void test_error_frames(port_opbus *b, int peer)
{
  port_opbus_counters c0 = port_opbus_counters_get(b);
  int64_t t_before;
  CHECK(port_opbus_state(b, &t_before) == PORT_CAN_ACTIVE);
  CHECK_EQ_U(t_before, 0);

  CHECK(send_error(peer, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING));
  CHECK(wait_state(b, PORT_CAN_WARNING, 2000) == PORT_CAN_WARNING);
  CHECK(send_error(peer, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  CHECK(wait_state(b, PORT_CAN_PASSIVE, 2000) == PORT_CAN_PASSIVE);
  int64_t t_passive;
  (void)port_opbus_state(b, &t_passive);
  CHECK(t_passive > 0);
  /* A class the error filter leaves out: no report, no change. */
  CHECK(send_error(peer, CAN_ERR_PROT | CAN_ERR_BUSERROR, 0));
  CHECK(send_error(peer, CAN_ERR_BUSOFF, 0));
  CHECK(wait_state(b, PORT_CAN_BUS_OFF, 2000) == PORT_CAN_BUS_OFF);
  int64_t t_off;
  (void)port_opbus_state(b, &t_off);
  CHECK(t_off >= t_passive);
  /* The same state again is no new entry into bus-off. */
  CHECK(send_error(peer, CAN_ERR_BUSOFF, 0));
  CHECK(send_error(peer, CAN_ERR_RESTARTED, 0));
  CHECK(wait_state(b, PORT_CAN_ACTIVE, 2000) == PORT_CAN_ACTIVE);
#ifdef CAN_ERR_CRTL_ACTIVE
  CHECK(send_error(peer, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE));
  CHECK(wait_state(b, PORT_CAN_PASSIVE, 2000) == PORT_CAN_PASSIVE);
  CHECK(send_error(peer, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE));
  CHECK(wait_state(b, PORT_CAN_ACTIVE, 2000) == PORT_CAN_ACTIVE);
  const unsigned n_err = 7;
#else
  const unsigned n_err = 5;
#endif
  sleep_ms(50);
  port_opbus_counters c1 = port_opbus_counters_get(b);
  CHECK_EQ_U(c1.error_frames - c0.error_frames, n_err);
  CHECK_EQ_U(c1.bus_off - c0.bus_off, 1);
  CHECK_EQ_U(c1.rx_frames - c0.rx_frames, 0);
  port_can_frame f;
  CHECK_EQ_U(port_opbus_receive(b, &f, 1), 0);
}

/* Frames queued just before close are still sent. */
static void test_close_drains(int peer)
{
  port_opbus *b = open_bus("vcan0", NULL);
  CHECK(b != NULL);
  if (!b) {
    return;
  }
  for (uint8_t i = 0; i < 20; i++) {
    port_can_frame f = {0x381, 1, {i}, 0};
    CHECK(port_opbus_send(b, &f));
  }
  port_opbus_close(b);
  int got = 0;
  struct can_frame cf;
  while (peer_recv(peer, &cf, 500)) {
    if (cf.can_id == 0x381 && cf.data[0] == got) {
      got++;
    }
  }
  CHECK_EQ_U(got, 20);
}

static void test_bad_open(void)
{
  char why[256];
  port_opbus *b = (port_opbus *)&why;
  port_opbus_config cfg = {"vcan9", k_ids, 2, NULL};
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) == PORT_ERR_OPEN);
  CHECK(b == NULL);
  printf("unknown interface: %s\n", why);
  CHECK(strstr(why, "no network interface \"vcan9\"") != NULL);

  cfg.interface = "lo";
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) == PORT_ERR_OPEN);
  printf("not CAN: %s\n", why);
  CHECK(strstr(why, "lo is not a CAN interface") != NULL);

  cfg.interface = "vcan0";
  cfg.log_path = "/nonexistent/dir/opbus.log";
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) == PORT_ERR_OPEN);
  CHECK(b == NULL);
  printf("bad log: %s\n", why);
  CHECK(strstr(why, "/nonexistent/dir/opbus.log") != NULL);

  cfg.log_path = NULL;
  uint32_t bad_id = 0x800;
  cfg.rx_ids = &bad_id;
  cfg.n_rx_ids = 1;
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) == PORT_ERR_ARG);
  cfg.rx_ids = k_ids;
  cfg.n_rx_ids = 0;
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) == PORT_ERR_ARG);
  port_opbus_close(NULL);
}

/* The interface goes down under the port: writes are refused and counted, the
 * thread keeps running, and sending works again once it is back up. */
static void test_interface_down(void)
{
  port_opbus *b = open_bus("vcan1", NULL);
  CHECK(b != NULL);
  if (!b) {
    return;
  }
  CHECK(system("ip link set vcan1 down") == 0);
  for (uint8_t i = 0; i < 5; i++) {
    port_can_frame f = {0x281, 1, {i}, 0};
    CHECK(port_opbus_send(b, &f));
  }
  int64_t end = port_clock_now_ns() + 2000000000LL;
  while (port_opbus_counters_get(b).tx_errors < 5 && port_clock_now_ns() < end) {
    sleep_ms(2);
  }
  port_opbus_counters c = port_opbus_counters_get(b);
  CHECK_EQ_U(c.tx_errors, 5);
  CHECK_EQ_U(c.tx_frames, 0);
  CHECK(system("ip link set vcan1 up") == 0);
  int peer = peer_open("vcan1", false);
  CHECK(peer >= 0);
  port_can_frame f = {0x281, 1, {9}, 0};
  CHECK(port_opbus_send(b, &f));
  struct can_frame cf;
  CHECK(peer >= 0 && peer_recv(peer, &cf, 2000) && cf.can_id == 0x281 && cf.data[0] == 9);
  /* The peer can read the frame before the port's thread counts its write. */
  end = port_clock_now_ns() + 2000000000LL;
  while (port_opbus_counters_get(b).tx_frames < 1 && port_clock_now_ns() < end) {
    sleep_ms(2);
  }
  CHECK_EQ_U(port_opbus_counters_get(b).tx_frames, 1);
  if (peer >= 0) {
    close(peer);
  }
  port_opbus_close(b);
}

static int no_af_can(void)
{
  char why[256];
  port_opbus *b = NULL;
  port_opbus_config cfg = {"vcan0", k_ids, 2, NULL};
  port_status_t st = port_opbus_open(&b, &cfg, why, sizeof why);
  printf("open on this kernel: status %d, %s\n", (int)st, why);
  CHECK(st == PORT_ERR_NOT_SUPPORTED);
  CHECK(b == NULL);
  CHECK(strstr(why, "this kernel has no AF_CAN: modprobe can-raw, or a kernel with CONFIG_CAN") != NULL);
  printf("%d passed, %d failed\n", g_pass, g_fail);
  return g_fail == 0 && g_pass > 0 ? 0 : 1;
}

/* The build machine's own kernel: without AF_CAN (these machines) the AF_CAN
 * message; with it, the missing-interface one (the AF_CAN text is then still
 * checked in the VM, with the CAN modules unloaded). */
static int host_kernel(void)
{
  int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0 && errno == EAFNOSUPPORT) {
    return no_af_can();
  }
  if (fd >= 0) {
    close(fd);
  }
  printf("this kernel has AF_CAN: checking the missing-interface message instead\n");
  char why[256];
  port_opbus *b = NULL;
  port_opbus_config cfg = {"jaco-none0", k_ids, 2, NULL};
  CHECK(port_opbus_open(&b, &cfg, why, sizeof why) != PORT_OK);
  CHECK(b == NULL);
  CHECK(strstr(why, "\"jaco-none0\"") != NULL);
  printf("%d passed, %d failed\n", g_pass, g_fail);
  return g_fail == 0 && g_pass > 0 ? 0 : 1;
}

int main(int argc, char **argv)
{
  setvbuf(stdout, NULL, _IOLBF, 0);
  if (argc > 1 && strcmp(argv[1], "no-af-can") == 0) {
    return no_af_can();
  }
  if (argc > 1 && strcmp(argv[1], "host-kernel") == 0) {
    return host_kernel();
  }
  const char *log_path = argc > 1 ? argv[1] : NULL;
  int peer = peer_open("vcan0", false);
  CHECK(peer >= 0);
  if (peer < 0) {
    printf("no raw CAN socket on vcan0: %s\n", strerror(errno));
    printf("%d passed, %d failed\n", g_pass, g_fail);
    return 1;
  }
  port_opbus *b = open_bus("vcan0", log_path);
  CHECK(b != NULL);
  if (b) {
    test_filters(b, peer);
    test_latency(b, peer);
    test_send(b, peer);
    test_ring_full(b, peer);
    test_error_frames(b, peer);
    CHECK_EQ_U(port_opbus_counters_get(b).log_errors, 0);
    port_opbus_close(b);
  }
  test_close_drains(peer);
  test_bad_open();
  test_interface_down();
  close(peer);
  printf("%d passed, %d failed\n", g_pass, g_fail);
  return g_fail == 0 && g_pass > 0 ? 0 : 1;
}
