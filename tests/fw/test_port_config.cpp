// Linux port, configuration: the strict INI/CLI key table. Every rejection
// names the key (or option) and, for files, the line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" {
#include "jaco/port/config.h"
}

namespace {

struct Values {
  char device[64] = "/dev/ttyUSB0";
  uint32_t baud = 3000000;
  int framing = 0;
  double kp = 100.0;
  int misses = 3;
  bool flag = false;
};

const char *const kFraming[] = {"raw", "framed", nullptr};

class PortConfig : public ::testing::Test {
 protected:
  Values v;
  port_cfg_key_t keys[6] = {
      {"link", "device", "device", PORT_CFG_STRING, 1, 0, v.device, sizeof v.device, nullptr, "tty"},
      {"link", "baud", "baud", PORT_CFG_UINT32, 9600, 12000000, &v.baud, 0, nullptr, "bit/s"},
      {"link", "framing", "framing", PORT_CFG_ENUM, 0, 0, &v.framing, 0, kFraming, "wire framing"},
      {"control", "kp", nullptr, PORT_CFG_DOUBLE, 0, 1e4, &v.kp, 0, nullptr, "1/s^2"},
      {"limits", "max_missed_cycles", nullptr, PORT_CFG_INT, 1, 100, &v.misses, 0, nullptr, "cycles"},
      {"rt", "allow_non_rt", nullptr, PORT_CFG_BOOL, 0, 0, &v.flag, 0, nullptr, ""},
  };
  port_cfg_t c;
  std::string path;

  void SetUp() override
  {
    ASSERT_EQ(port_cfg_init(&c, keys, 6), PORT_OK);
    char tmpl[] = "/tmp/jaco-cfg-XXXXXX";
    int fd = mkstemp(tmpl);
    ASSERT_GE(fd, 0);
    close(fd);
    path = tmpl;
  }
  void TearDown() override { unlink(path.c_str()); }
  void write_file(const std::string &text)
  {
    FILE *f = fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    fputs(text.c_str(), f);
    fclose(f);
  }
  std::string err() const { return c.err; }
};

TEST_F(PortConfig, LoadsAValidFile)
{
  write_file("; comment\n[link]\ndevice = /tmp/sim/tty\nbaud = 2000000\nframing = framed\n"
             "[control]\nkp = 25.5 ; inline comment\n[limits]\nmax_missed_cycles=5\n[rt]\nallow_non_rt = yes\n");
  ASSERT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_OK) << err();
  EXPECT_STREQ(v.device, "/tmp/sim/tty");
  EXPECT_EQ(v.baud, 2000000u);
  EXPECT_EQ(v.framing, 1);
  EXPECT_DOUBLE_EQ(v.kp, 25.5);
  EXPECT_EQ(v.misses, 5);
  EXPECT_TRUE(v.flag);
}

TEST_F(PortConfig, UnknownKeyNamesKeyAndLine)
{
  write_file("[link]\nbaud = 115200\nbuad = 3\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_NE(err().find(path + ":3"), std::string::npos) << err();
  EXPECT_NE(err().find("buad"), std::string::npos) << err();
}

TEST_F(PortConfig, UnknownSectionIsRejected)
{
  write_file("[lnik]\nbaud = 115200\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("[lnik]"), std::string::npos) << err();
  EXPECT_NE(err().find(":2"), std::string::npos) << err();
}

TEST_F(PortConfig, BadNumbersAreRejected)
{
  const char *bad[] = {"nan", "inf", "-inf", "12abc", "", "1e999", "0x"};
  for (const char *b : bad) {
    double before = v.kp;
    EXPECT_EQ(port_cfg_set(&c, "control", "kp", b, "--control-kp"), PORT_ERR_CONFIG) << b;
    EXPECT_NE(err().find("--control-kp"), std::string::npos) << err();
    EXPECT_EQ(v.kp, before) << "value changed on error: " << b;
  }
  EXPECT_EQ(port_cfg_set(&c, "control", "kp", "1e5", "--control-kp"), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("out of range"), std::string::npos) << err();
  EXPECT_EQ(port_cfg_set(&c, "link", "baud", "115200.5", "--baud"), PORT_ERR_CONFIG);
  EXPECT_EQ(port_cfg_set(&c, "link", "baud", "-1", "--baud"), PORT_ERR_CONFIG);
  EXPECT_EQ(port_cfg_set(&c, "limits", "max_missed_cycles", "0", "x"), PORT_ERR_CONFIG);
  EXPECT_EQ(port_cfg_set(&c, "limits", "max_missed_cycles", "100", "x"), PORT_OK);
  EXPECT_EQ(v.misses, 100);
}

TEST_F(PortConfig, EnumsBoolsAndStrings)
{
  EXPECT_EQ(port_cfg_set(&c, "link", "framing", "hdlc", "--framing"), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("raw|framed"), std::string::npos) << err();
  EXPECT_EQ(port_cfg_set(&c, "rt", "allow_non_rt", "maybe", "x"), PORT_ERR_CONFIG);
  std::string longpath(200, 'a');
  EXPECT_EQ(port_cfg_set(&c, "link", "device", longpath.c_str(), "--device"), PORT_ERR_CONFIG);
  EXPECT_STREQ(v.device, "/dev/ttyUSB0");
}

TEST_F(PortConfig, DuplicateKeyAndKeyOutsideSection)
{
  write_file("[link]\nbaud = 115200\n\n[link]\nbaud = 230400\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("twice"), std::string::npos) << err();
  EXPECT_NE(err().find(":5"), std::string::npos) << err();
  write_file("baud = 115200\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("outside"), std::string::npos) << err();
  write_file("[link\nbaud = 115200\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_NE(err().find(":1"), std::string::npos) << err();
}

TEST_F(PortConfig, MissingFile)
{
  EXPECT_EQ(port_cfg_load_ini(&c, "/nonexistent/jaco.ini"), PORT_ERR_CONFIG);
  EXPECT_NE(err().find("/nonexistent/jaco.ini"), std::string::npos);
}

TEST_F(PortConfig, OptionNamesAndAliases)
{
  EXPECT_EQ(port_cfg_find_option(&c, "baud"), &keys[1]);
  EXPECT_EQ(port_cfg_find_option(&c, "link-baud"), &keys[1]);
  EXPECT_EQ(port_cfg_find_option(&c, "limits-max-missed-cycles"), &keys[4]);
  EXPECT_EQ(port_cfg_find_option(&c, "limits-max_missed_cycles"), nullptr);
  EXPECT_EQ(port_cfg_find_option(&c, "nope"), nullptr);
}

TEST_F(PortConfig, PrintedIniLoadsBackIdentically)
{
  v.kp = 0.1 + 0.2;  // not representable in short decimal: must round-trip exactly
  v.baud = 1234567;
  FILE *f = fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  port_cfg_print_ini(&c, f);
  fclose(f);
  Values before = v;
  v = Values{};
  ASSERT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_OK) << err();
  EXPECT_EQ(v.kp, before.kp);
  EXPECT_EQ(v.baud, before.baud);
  EXPECT_STREQ(v.device, before.device);
}

// The messages users read, word for word (jaco-fw passes them through).
TEST_F(PortConfig, MessagesAreStable)
{
  EXPECT_EQ(port_cfg_set(&c, "control", "kp", "2e4", "option --control-kp"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "option --control-kp: [control] kp: 20000 is out of range [0, 10000]");
  EXPECT_EQ(port_cfg_set(&c, "control", "kp", "x", "f.ini"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "f.ini: [control] kp: 'x' is not a finite number");
  EXPECT_EQ(port_cfg_set(&c, "limits", "max_missed_cycles", "101", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: [limits] max_missed_cycles: 101 is out of range [1, 100]");
  EXPECT_EQ(port_cfg_set(&c, "link", "baud", "1.5", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: [link] baud: '1.5' is not an integer");
  EXPECT_EQ(port_cfg_set(&c, "rt", "allow_non_rt", "2", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: [rt] allow_non_rt: '2' is not a boolean (true/false)");
  EXPECT_EQ(port_cfg_set(&c, "link", "device", "", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: [link] device: value must be 1..63 characters");
  EXPECT_EQ(port_cfg_set(&c, "link", "framing", "x", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: [link] framing: 'x' is not one of raw|framed");
  EXPECT_EQ(port_cfg_set(&c, "link", "nope", "1", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: unknown key 'nope' in [link]");
  EXPECT_EQ(port_cfg_set(&c, "nope", "baud", "1", "o"), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), "o: unknown section [nope]");
  write_file("[link]\nbaud = 9600\nbaud = 9600\n");
  EXPECT_EQ(port_cfg_load_ini(&c, path.c_str()), PORT_ERR_CONFIG);
  EXPECT_EQ(err(), path + ":3: [link] baud given twice");
}

TEST_F(PortConfig, HelpAndIniLines)
{
  char *buf = nullptr;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  port_cfg_print_help(&c, f);
  fclose(f);
  std::string help(buf, len);
  free(buf);
  EXPECT_NE(help.find("\n  [link]\n  --link-device, --device  (device = ..., text; default /dev/ttyUSB0)\n      tty\n"
                      "  --link-baud, --baud  (baud = ..., integer in [9600, 12000000]; default 3000000)\n"
                      "      bit/s\n"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("  --control-kp  (kp = ..., number in [0, 10000]; default 100)\n      1/s^2\n"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("  --link-framing, --framing  (framing = ..., raw|framed; default raw)\n"), std::string::npos)
      << help;
  f = open_memstream(&buf, &len);
  port_cfg_print_ini(&c, f);
  fclose(f);
  std::string ini(buf, len);
  free(buf);
  EXPECT_EQ(ini.rfind("[link]\n; tty\ndevice = /dev/ttyUSB0\n", 0), 0u) << ini;
  EXPECT_NE(ini.find("\n\n[rt]\nallow_non_rt = false\n"), std::string::npos) << ini;  // no help, no comment
}

}  // namespace
