// A pty pair for the port tests: the master end stays with the test (non-blocking), the
// slave's path is what the port opens, as jaco-fw opens hostsim's link.
#pragma once

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

extern "C" {
#include "jaco/port/clock.h"
}

struct Pty {
  int master = -1;
  std::string slave_path;
  Pty()
  {
    int slave = -1;
    char name[256];
    if (openpty(&master, &slave, name, nullptr, nullptr) == 0) {
      slave_path = name;
      close(slave);  // the port opens it by path, like jaco-fw does
      fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    }
  }
  ~Pty()
  {
    if (master >= 0) close(master);
  }
  // Reads from the master until n bytes or 500 ms.
  std::vector<uint8_t> take(size_t n) const
  {
    std::vector<uint8_t> v(n);
    size_t got = 0;
    int64_t until = port_clock_now_ns() + 500000000;
    while (got < n && port_clock_now_ns() < until) {
      ssize_t r = read(master, v.data() + got, n - got);
      if (r > 0) got += (size_t)r;
    }
    v.resize(got);
    return v;
  }
};
