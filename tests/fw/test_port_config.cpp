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

}  // namespace
