// The Cortex-M port's UART services under qemu-system-arm, from the other
// end of both UARTs: jaco-port-uart-selftest.elf runs with uart0 (the bus) and
// uart1 (the telemetry) on Unix sockets this test listens on, and the two
// sides walk through the steps the ELF marks on the bus (see
// firmware/port/cortex_m/port_uart_selftest_main.c): a 64 KiB echo through
// port_bus_read_until / write_until, a read that must time out at its
// deadline with the bytes it had, telemetry frames that must decode here with
// telem_frame_decoder (every frame, sequence without gaps, the payloads the
// ELF made), and stop frames (broken ones ignored, a good one seen once).
// A second test checks the image links no allocator.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

extern "C" {
#include "jaco/port/telem_frame.h"
}

namespace {

constexpr size_t kEchoBytes = 65536;
// Bytes sent ahead of the echo. QEMU's UART takes bytes as fast as the
// receive interrupt empties it, with no baud pacing and no flow control, so a
// host further ahead than the ELF's receive ring (1024 B) overflows it
// whenever the ELF's writes back wait; a bus client is never that far ahead
// (a cycle's replies are 240 B).
constexpr size_t kEchoLead = 512;
constexpr int kStepMs = 60000;  // one step's wait, generous on a loaded host
constexpr size_t kStopBadBytes = 40;

int listen_unix(const std::string &path)
{
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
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

int accept_within(int lfd, int ms)
{
  pollfd p{lfd, POLLIN, 0};
  if (poll(&p, 1, ms) != 1) return -1;
  return accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
}

void send_all(int fd, const uint8_t *p, size_t n)
{
  while (n > 0) {
    ssize_t w = send(fd, p, n, MSG_NOSIGNAL);
    if (w <= 0) return;
    p += w;
    n -= static_cast<size_t>(w);
  }
}

std::vector<uint8_t> stop_frame(uint16_t seq)
{
  std::vector<uint8_t> f(TELEM_FRAME_HEADER + TELEM_FRAME_CRC);
  size_t n = 0;
  EXPECT_EQ(telem_frame_encode(f.data(), f.size(), &n, TELEM_FRAME_STOP, seq, "", 0, nullptr, 0), TELEM_FRAME_OK);
  f.resize(n);
  return f;
}

uint32_t xorshift32(uint32_t *s)
{
  uint32_t x = *s;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  *s = x;
  return x;
}

// The ELF's payload for record i (payload_of there).
std::vector<uint8_t> payload_of(uint32_t i)
{
  std::vector<uint8_t> p(4u + (i * 37u) % 700u);
  p[0] = static_cast<uint8_t>(i);
  p[1] = static_cast<uint8_t>(i >> 8);
  p[2] = static_cast<uint8_t>(i >> 16);
  p[3] = static_cast<uint8_t>(i >> 24);
  for (size_t j = 4; j < p.size(); j++) p[j] = static_cast<uint8_t>(i + j * 7u);
  return p;
}

struct Qemu {
  pid_t pid = -1;
  int out_fd = -1;
  std::string out;  // semihosting console
  std::thread reader;
  int rc = -1;

  bool start(const std::string &bus, const std::string &tel)
  {
    int p[2];
    if (pipe2(p, O_CLOEXEC) != 0) return false;
    pid = fork();
    if (pid == 0) {
      // QEMU 7.2 writes SYS_WRITE0 (the ELF's console) to its stderr.
      dup2(p[1], 1);
      dup2(p[1], 2);
      const std::string cb = "socket,id=bus,path=" + bus, ct = "socket,id=tel,path=" + tel;
      execl(JCU_QEMU, JCU_QEMU, "-M", JCU_MACHINE, "-nographic", "-monitor", "none", "-semihosting-config",
            "enable=on,target=native", "-chardev", cb.c_str(), "-serial", "chardev:bus", "-chardev", ct.c_str(),
            "-serial", "chardev:tel", "-kernel", JCU_ELF, static_cast<char *>(nullptr));
      _exit(127);
    }
    close(p[1]);
    out_fd = p[0];
    reader = std::thread([this] {
      char buf[4096];
      ssize_t r;
      while ((r = read(out_fd, buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(r));
    });
    return pid > 0;
  }

  // Waits up to ms for the exit; kills QEMU past it.
  void finish(int ms)
  {
    if (pid <= 0) return;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    int st = 0;
    while (waitpid(pid, &st, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        break;
      }
      usleep(10000);
    }
    rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    pid = -1;
    if (reader.joinable()) reader.join();
    close(out_fd);
  }

  ~Qemu() { finish(0); }
};

// One line of the ELF's output that starts with prefix, or "".
std::string line_of(const std::string &all, const std::string &prefix)
{
  size_t at = all.find(prefix);
  if (at == std::string::npos) return "";
  size_t end = all.find('\n', at);
  return all.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

class CrossUart : public ::testing::Test {
 protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/jaco-cross-uart-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    bus_l_ = listen_unix(dir_ + "/bus.sock");
    tel_l_ = listen_unix(dir_ + "/tel.sock");
    ASSERT_GE(bus_l_, 0);
    ASSERT_GE(tel_l_, 0);
  }
  void TearDown() override
  {
    for (int fd : {bus_, tel_, bus_l_, tel_l_})
      if (fd >= 0) close(fd);
    unlink((dir_ + "/bus.sock").c_str());
    unlink((dir_ + "/tel.sock").c_str());
    rmdir(dir_.c_str());
  }

  // The next byte on the bus (after what the echo over-read), -1 on timeout.
  int bus_byte(int ms)
  {
    if (!pending_.empty()) {
      int c = pending_.front();
      pending_.erase(pending_.begin());
      return c;
    }
    pollfd p{bus_, POLLIN, 0};
    if (poll(&p, 1, ms) != 1) return -1;
    uint8_t c;
    return recv(bus_, &c, 1, 0) == 1 ? c : -1;
  }

  std::string dir_;
  int bus_l_ = -1, tel_l_ = -1, bus_ = -1, tel_ = -1;
  std::vector<uint8_t> pending_;
};

TEST_F(CrossUart, BusTelemetryAndStopOverBothUarts)
{
  Qemu q;
  ASSERT_TRUE(q.start(dir_ + "/bus.sock", dir_ + "/tel.sock"));
  bus_ = accept_within(bus_l_, 20000);
  ASSERT_GE(bus_, 0) << "QEMU did not connect uart0";
  tel_ = accept_within(tel_l_, 20000);
  ASSERT_GE(tel_, 0) << "QEMU did not connect uart1";

  std::vector<uint8_t> tel_in;
  std::thread tel_reader([&] {
    uint8_t buf[8192];
    ssize_t r;
    while ((r = recv(tel_, buf, sizeof buf, 0)) > 0) tel_in.insert(tel_in.end(), buf, buf + r);
  });

  ASSERT_EQ(bus_byte(kStepMs), 'R') << q.out;

  // Echo: write and read at once (QEMU's UART takes one byte at a time).
  std::vector<uint8_t> data(kEchoBytes), echo;
  uint32_t s = 1;
  for (auto &b : data) b = static_cast<uint8_t>(xorshift32(&s) & 0xFFu);
  size_t sent = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (echo.size() < kEchoBytes) {
    const size_t room = kEchoLead - std::min(kEchoLead, sent - std::min(sent, echo.size()));
    const bool can_send = sent < kEchoBytes && room > 0;
    pollfd p{bus_, static_cast<short>(POLLIN | (can_send ? POLLOUT : 0)), 0};
    ASSERT_EQ(poll(&p, 1, kStepMs), 1) << "echo stalled at " << sent << " sent, " << echo.size() << " back";
    if (can_send && (p.revents & POLLOUT) != 0) {
      ssize_t w = send(bus_, data.data() + sent, std::min(room, kEchoBytes - sent), MSG_DONTWAIT | MSG_NOSIGNAL);
      if (w > 0) sent += static_cast<size_t>(w);
    }
    if ((p.revents & POLLIN) != 0) {
      uint8_t buf[4096];
      ssize_t r = recv(bus_, buf, sizeof buf, MSG_DONTWAIT);
      if (r == 0) {
        q.finish(kStepMs);
        FAIL() << "QEMU closed the bus with " << sent << " bytes sent and " << echo.size() << " back; its console:\n"
               << q.out;
      }
      if (r > 0) echo.insert(echo.end(), buf, buf + r);
    }
  }
  const double echo_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  pending_.assign(echo.begin() + kEchoBytes, echo.end());
  echo.resize(kEchoBytes);
  EXPECT_TRUE(echo == data) << "the echo differs from what was sent";

  ASSERT_EQ(bus_byte(kStepMs), 'T');
  const uint8_t three[3] = {0x11, 0x22, 0x33};
  send_all(bus_, three, sizeof three);

  ASSERT_EQ(bus_byte(kStepMs), 'L');
  ASSERT_EQ(bus_byte(kStepMs), 'S');
  // Garbage, a stop frame with one CRC bit flipped, an LCM-kind header, a
  // stop header with a payload length: exactly kStopBadBytes, none a stop.
  std::vector<uint8_t> bad = {0x00, TELEM_FRAME_SYNC0, TELEM_FRAME_SYNC1, TELEM_FRAME_SYNC0};
  std::vector<uint8_t> flipped = stop_frame(1);
  flipped.back() ^= 0x01;
  bad.insert(bad.end(), flipped.begin(), flipped.end());
  std::vector<uint8_t> lcm_kind = stop_frame(2);
  lcm_kind[2] = TELEM_FRAME_LCM;
  bad.insert(bad.end(), lcm_kind.begin(), lcm_kind.end());
  const uint8_t with_len[8] = {TELEM_FRAME_SYNC0, TELEM_FRAME_SYNC1, TELEM_FRAME_STOP, 0, 1, 0, 0, 0};
  bad.insert(bad.end(), with_len, with_len + sizeof with_len);
  ASSERT_LE(bad.size(), kStopBadBytes);
  bad.resize(kStopBadBytes, 0x00);
  send_all(tel_, bad.data(), bad.size());
  ASSERT_EQ(bus_byte(kStepMs), 'G');
  std::vector<uint8_t> good = {TELEM_FRAME_SYNC0};  // a stray sync first: 13 bytes
  std::vector<uint8_t> f = stop_frame(3);
  good.insert(good.end(), f.begin(), f.end());
  send_all(tel_, good.data(), good.size());
  ASSERT_EQ(bus_byte(kStepMs), 'E');

  q.finish(kStepMs);
  shutdown(tel_, SHUT_RDWR);
  tel_reader.join();
  const std::string &out = q.out;
  std::printf("%s(%s, echo %.2f s: %.0f bytes/s each way)\n", out.c_str(), JCU_MACHINE, echo_s, kEchoBytes / echo_s);
  ASSERT_EQ(q.rc, 0) << out;
  EXPECT_NE(out.find("uart ok (0 failures)"), std::string::npos) << out;

  unsigned long got = 0, mism = 1, ovf = 1, hwo = 1, reads = 0;
  ASSERT_EQ(std::sscanf(line_of(out, "uart echo").c_str(), "uart echo bytes %lu mismatches %lu rx_overflow %lu hw_overrun %lu reads %lu",
                        &got, &mism, &ovf, &hwo, &reads), 5) << out;
  EXPECT_EQ(got, kEchoBytes);
  EXPECT_EQ(mism, 0u);
  EXPECT_EQ(ovf, 0u);
  EXPECT_EQ(hwo, 0u);

  // The read returned at its deadline, not before, and soon after it (a spin
  // on the port clock; QEMU on a loaded host may be descheduled for a while).
  unsigned long tgot = 0;
  long long late = -1, past = -1;
  ASSERT_EQ(std::sscanf(line_of(out, "uart timeout").c_str(), "uart timeout got %lu late_ns %lld past_ns %lld", &tgot, &late,
                        &past), 3) << out;
  EXPECT_EQ(tgot, 3u);
  EXPECT_GE(late, 0);
  EXPECT_LT(late, 20000000LL);
  EXPECT_LT(past, 5000000LL);

  // Every frame the ELF sent decodes, in sequence, with the payloads it made.
  unsigned long tsent = 0, tdrop = 0, tpub = 0, tfail = 0, tfill = 0;
  ASSERT_EQ(std::sscanf(line_of(out, "uart telem").c_str(), "uart telem sent %lu dropped %lu published %lu failures %lu fill %lu",
                        &tsent, &tdrop, &tpub, &tfail, &tfill), 5) << out;
  EXPECT_EQ(tsent, tpub + tfill);
  EXPECT_EQ(tdrop, tfail + 1u);
  EXPECT_GE(tpub, 300u);
  EXPECT_GE(tfill, 1u);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  unsigned long frames = 0, records = 0, fills = 0, bad_payloads = 0;
  long long last_i = -1;
  uint16_t next_seq = 0;
  bool seq_ok = true;
  for (uint8_t b : tel_in) {
    telem_frame fr;
    if (!telem_frame_push(&d, b, &fr)) continue;
    frames++;
    if (fr.kind != TELEM_FRAME_LCM || fr.seq != next_seq) seq_ok = false;
    next_seq = static_cast<uint16_t>(fr.seq + 1u);
    const std::string ch(fr.channel, fr.channel_len);
    const std::vector<uint8_t> pl(fr.payload, fr.payload + fr.payload_len);
    if (ch == "JACO_SELFTEST" && pl.size() >= 4) {
      const uint32_t i = pl[0] | (pl[1] << 8) | (pl[2] << 16) | (static_cast<uint32_t>(pl[3]) << 24);
      if (pl != payload_of(i) || static_cast<long long>(i) <= last_i) bad_payloads++;
      last_i = i;
      records++;
    } else if (ch == "JACO_SELFTEST_FILL" && pl.size() == 1000) {
      for (size_t j = 0; j < pl.size(); j++)
        if (pl[j] != static_cast<uint8_t>(j ^ 0x5Au)) {
          bad_payloads++;
          break;
        }
      fills++;
    } else {
      bad_payloads++;
    }
  }
  EXPECT_EQ(frames, tsent);
  EXPECT_EQ(records, tpub);
  EXPECT_EQ(fills, tfill);
  EXPECT_EQ(bad_payloads, 0u);
  EXPECT_TRUE(seq_ok) << "sequence numbers not 0, 1, 2, ...";
  EXPECT_EQ(d.c.seq_gaps, 0u);
  EXPECT_EQ(d.c.crc_errors, 0u);
  EXPECT_EQ(d.c.bad_headers, 0u);
  EXPECT_EQ(d.c.skipped_bytes, 0u);

  int sbad = -1, sgood = -1, scount = -1;
  ASSERT_EQ(std::sscanf(line_of(out, "uart stop").c_str(), "uart stop bad %d good %d count %d", &sbad, &sgood, &scount), 3)
      << out;
  EXPECT_EQ(sbad, 0);
  EXPECT_EQ(sgood, TELEM_FRAME_STOP);
  EXPECT_EQ(scount, 1);
  EXPECT_NE(line_of(out, "uart tick windows"), "") << out;
  EXPECT_NE(line_of(out, "uart stack high_water"), "") << out;
}

// Symbols of the allocator: the image must contain none (newlib's stdio
// would bring them; the port and this ELF use none of it).
TEST(CrossUartImage, LinksNoAllocator)
{
  FILE *p = popen((std::string(JCU_NM) + " " + JCU_ELF).c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[512];
  std::vector<std::string> found;
  size_t symbols = 0;
  while (std::fgets(line, sizeof line, p) != nullptr) {
    char addr[64], type[8], name[400];
    if (std::sscanf(line, "%63s %7s %399s", addr, type, name) != 3) continue;
    symbols++;
    const std::string n(name);
    for (const char *a : {"malloc", "_malloc_r", "free", "_free_r", "calloc", "_calloc_r", "realloc", "_realloc_r",
                          "_sbrk", "_sbrk_r"})
      if (n == a) found.push_back(n);
  }
  ASSERT_EQ(pclose(p), 0);
  EXPECT_GT(symbols, 50u) << "nm listed too little to judge";
  EXPECT_TRUE(found.empty()) << "allocator symbol in the image: " << found.front();
}

}  // namespace
