// Linux port, serial (the posix-private line behind port_bus): raw byte stream over a pty pair (what hostsim offers),
// reads and writes against absolute deadlines, rate fallback, hang-up.
#include <gtest/gtest.h>

#include "pty_pair.hpp"

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstring>
#include <string>

extern "C" {
#include "jaco/port/clock.h"
#include "jaco/port/posix/serial.h"
}

namespace {

TEST(PortSerial, OpensPtyRawAndReportsIt)
{
  Pty p;
  ASSERT_GE(p.master, 0);
  port_serial_t s;
  ASSERT_EQ(port_serial_open(&s, p.slave_path.c_str(), 3000000u), PORT_OK);
  EXPECT_TRUE(s.info.is_pty);
  EXPECT_FALSE(s.info.low_latency);  // a pty has no serial_struct
  EXPECT_NE(s.info.low_latency_errno, 0);
  char d[512];
  port_serial_describe(&s, d, sizeof d);
  EXPECT_NE(std::string(d).find("pty"), std::string::npos);

  // Raw: bytes that a line discipline would eat (CR, ^C, ^S, 0x00) pass unchanged.
  const uint8_t out[] = {0x0d, 0x03, 0x13, 0x00, 0x0a, 0xff, 0x7f, 0x11};
  size_t n = 0;
  ASSERT_EQ(port_serial_write_until(&s, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_OK);
  EXPECT_EQ(n, sizeof out);
  uint8_t in[16];
  ssize_t r = 0;
  int64_t until = port_clock_now_ns() + 500000000;
  size_t got = 0;
  while (got < sizeof out && port_clock_now_ns() < until) {
    r = read(p.master, in + got, sizeof in - got);
    if (r > 0) got += (size_t)r;
  }
  ASSERT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out));

  // And the other way.
  ASSERT_EQ(write(p.master, out, sizeof out), (ssize_t)sizeof out);
  ASSERT_EQ(port_serial_read_until(&s, in, sizeof in, sizeof out, port_clock_now_ns() + 500000000, &got), PORT_OK);
  EXPECT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out));
  EXPECT_EQ(s.counters.bytes_tx, sizeof out);
  EXPECT_EQ(s.counters.bytes_rx, sizeof out);
  port_serial_close(&s);
  EXPECT_EQ(s.fd, -1);
}

TEST(PortSerial, ReadHonoursTheAbsoluteDeadline)
{
  Pty p;
  ASSERT_GE(p.master, 0);
  port_serial_t s;
  ASSERT_EQ(port_serial_open(&s, p.slave_path.c_str(), 115200u), PORT_OK);
  uint8_t in[20];
  size_t got = 99;
  int64_t t0 = port_clock_now_ns();
  int64_t deadline = t0 + 3000000;  // 3 ms
  EXPECT_EQ(port_serial_read_until(&s, in, sizeof in, 20, deadline, &got), PORT_ERR_TIMEOUT);
  int64_t t1 = port_clock_now_ns();
  EXPECT_EQ(got, 0u);
  EXPECT_GE(t1, deadline);
  EXPECT_LT(t1 - deadline, 20000000);  // woke within 20 ms of it even on a loaded VM
  EXPECT_EQ(s.counters.read_timeouts, 1u);

  // A partial message: what arrived is returned with the timeout.
  const uint8_t half[7] = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_EQ(write(p.master, half, sizeof half), (ssize_t)sizeof half);
  EXPECT_EQ(port_serial_read_until(&s, in, sizeof in, 20, port_clock_now_ns() + 20000000, &got), PORT_ERR_TIMEOUT);
  EXPECT_EQ(got, sizeof half);

  // A deadline in the past still collects what is already there.
  ASSERT_EQ(write(p.master, half, sizeof half), (ssize_t)sizeof half);
  usleep(2000);
  EXPECT_EQ(port_serial_read_until(&s, in, sizeof in, 1, port_clock_now_ns() - 1000, &got), PORT_OK);
  EXPECT_EQ(got, sizeof half);
  port_serial_close(&s);
}

TEST(PortSerial, HangUpOfTheOtherEndIsReported)
{
  Pty p;
  ASSERT_GE(p.master, 0);
  port_serial_t s;
  ASSERT_EQ(port_serial_open(&s, p.slave_path.c_str(), 2000000u), PORT_OK);
  close(p.master);
  p.master = -1;
  uint8_t in[4];
  size_t got = 0;
  port_status_t st = port_serial_read_until(&s, in, sizeof in, 4, port_clock_now_ns() + 50000000, &got);
  EXPECT_EQ(st, PORT_ERR_CLOSED) << port_status_str(st);
  port_serial_close(&s);
}

TEST(PortSerial, BadArgumentsAndPathsAreRejected)
{
  port_serial_t s;
  EXPECT_EQ(port_serial_open(&s, "/nonexistent/ttyUSB9", 115200u), PORT_ERR_OPEN);
  EXPECT_EQ(s.fd, -1);
  EXPECT_NE(s.last_errno, 0);
  EXPECT_EQ(port_serial_open(&s, "/dev/null", 115200u), PORT_ERR_NOT_TTY);
  EXPECT_EQ(port_serial_open(&s, "", 115200u), PORT_ERR_ARG);
  Pty p;
  ASSERT_GE(p.master, 0);
  EXPECT_EQ(port_serial_open(&s, p.slave_path.c_str(), 0u), PORT_ERR_ARG);
  uint8_t b[4] = {0};
  size_t n = 0;
  port_serial_t closed;
  memset(&closed, 0, sizeof closed);
  closed.fd = -1;
  EXPECT_EQ(port_serial_write_until(&closed, b, 4, 0, &n), PORT_ERR_ARG);
  EXPECT_EQ(port_serial_read_until(&closed, b, 4, 1, 0, &n), PORT_ERR_ARG);
}

}  // namespace
