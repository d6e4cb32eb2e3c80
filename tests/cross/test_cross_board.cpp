// The netduinoplus2 board's own functions under qemu-system-arm: each of its
// two USARTs on a host Unix socket (qemu -chardev socket, the first -serial is
// USART1, the bus; the second USART2, telemetry). Per UART the ELF sends
// "U<n>\n", echoes a 64-byte block polled (XOR 0xFF) and one through its
// interrupt (XOR 0x55); here every byte is checked. Then the ELF times 10 s by
// QEMU's clock with nobody but the clock's heartbeat reading it: two wraps of
// TIM2's 32-bit counter, which the port's clock must count (within 1 %).
#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int listen_unix(const std::string &path)
{
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  if (bind(fd, reinterpret_cast<sockaddr *>(&a), sizeof a) != 0 || listen(fd, 1) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Waits for fd to be readable until the deadline; false on timeout.
bool wait_readable(int fd, Clock::time_point deadline)
{
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

std::vector<uint8_t> read_n(int fd, size_t n, Clock::time_point deadline)
{
  std::vector<uint8_t> out;
  while (out.size() < n && wait_readable(fd, deadline)) {
    uint8_t buf[256];
    const ssize_t got = read(fd, buf, std::min(sizeof buf, n - out.size()));
    if (got <= 0) break;
    out.insert(out.end(), buf, buf + got);
  }
  return out;
}

bool write_all(int fd, const std::vector<uint8_t> &b)
{
  size_t off = 0;
  while (off < b.size()) {
    const ssize_t w = write(fd, b.data() + off, b.size() - off);
    if (w <= 0) return false;
    off += static_cast<size_t>(w);
  }
  return true;
}

struct Qemu {
  pid_t pid = -1;
  int out_fd = -1;  // its stdout: the ELF's semihosting console
};

Qemu spawn(const std::vector<std::string> &args)
{
  Qemu q;
  int p[2];
  if (pipe(p) != 0) return q;
  q.pid = fork();
  if (q.pid == 0) {
    dup2(p[1], 1);
    close(p[0]);
    close(p[1]);
    std::vector<char *> argv;
    for (const auto &a : args) argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(p[1]);
  q.out_fd = p[0];
  return q;
}

std::string read_all(int fd, Clock::time_point deadline)
{
  std::string s;
  while (wait_readable(fd, deadline)) {
    char buf[512];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    s.append(buf, static_cast<size_t>(n));
  }
  return s;
}

TEST(CrossBoard, UartsRoundTripOverSocketsAndTheClockCountsWraps)
{
  char dir[] = "/tmp/jaco-cross-board-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string s0 = std::string(dir) + "/usart1", s1 = std::string(dir) + "/usart2";
  const int l0 = listen_unix(s0), l1 = listen_unix(s1);
  ASSERT_GE(l0, 0);
  ASSERT_GE(l1, 0);
  Qemu q = spawn({JCB_QEMU, "-M", JCB_MACHINE, "-nographic", "-monitor", "none", "-semihosting-config",
                  "enable=on,target=native", "-chardev", "socket,id=u0,path=" + s0, "-serial", "chardev:u0",
                  "-chardev", "socket,id=u1,path=" + s1, "-serial", "chardev:u1", "-kernel", JCB_ELF});
  ASSERT_GT(q.pid, 0);
  const auto t_end = Clock::now() + std::chrono::seconds(60);
  std::array<int, 2> conn{-1, -1};
  const std::array<int, 2> lis{l0, l1};
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(wait_readable(lis[i], t_end)) << "qemu did not connect USART" << i + 1;
    conn[i] = accept(lis[i], nullptr, nullptr);
    ASSERT_GE(conn[i], 0);
  }
  for (size_t i = 0; i < 2; ++i) {
    const auto d = Clock::now() + std::chrono::seconds(20);
    const auto hello = read_n(conn[i], 3, d);
    EXPECT_EQ(std::string(hello.begin(), hello.end()), "U" + std::to_string(i) + "\n");
    std::vector<uint8_t> a(64), b(64);
    for (size_t k = 0; k < 64; ++k) {
      a[k] = static_cast<uint8_t>(k * 7 + i);
      b[k] = static_cast<uint8_t>(k * 13 + 3 + i);
    }
    ASSERT_TRUE(write_all(conn[i], a));
    const auto ea = read_n(conn[i], 64, d);
    ASSERT_EQ(ea.size(), 64u) << "polled echo, USART" << i + 1;
    for (size_t k = 0; k < 64; ++k) EXPECT_EQ(ea[k], a[k] ^ 0xFFu) << "polled byte " << k;
    ASSERT_TRUE(write_all(conn[i], b));
    const auto eb = read_n(conn[i], 64, d);
    ASSERT_EQ(eb.size(), 64u) << "interrupt echo, USART" << i + 1;
    for (size_t k = 0; k < 64; ++k) EXPECT_EQ(eb[k], b[k] ^ 0x55u) << "interrupt byte " << k;
  }
  const std::string out = read_all(q.out_fd, t_end);
  // Its stdout closed: qemu is exiting; reap it (by the deadline).
  int status = 0;
  pid_t w = 0;
  while ((w = waitpid(q.pid, &status, WNOHANG)) == 0 && Clock::now() < t_end) usleep(10000);
  if (w == 0) {
    kill(q.pid, SIGKILL);
    waitpid(q.pid, &status, 0);
    ADD_FAILURE() << "qemu still running after 60 s";
  }
  for (int fd : {conn[0], conn[1], l0, l1, q.out_fd}) close(fd);
  unlink(s0.c_str());
  unlink(s1.c_str());
  rmdir(dir);
  std::printf("%s", out.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_NE(out.find("uart ok (0 failures) on netduinoplus2"), std::string::npos) << out;
  long long port_ns = -1, qemu_ns = -1;
  const auto at = out.find("clock wraps ");
  ASSERT_NE(at, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "clock wraps port_ns %lld qemu_ns %lld", &port_ns, &qemu_ns), 2);
  EXPECT_GE(qemu_ns, 10000000000LL);
  EXPECT_NEAR(static_cast<double>(port_ns), static_cast<double>(qemu_ns), 0.01 * static_cast<double>(qemu_ns));
}

}  // namespace
