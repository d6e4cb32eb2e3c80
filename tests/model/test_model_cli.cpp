// jaco-model CLI: JSON lines in and out, errors with line numbers, exit codes.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

struct Result {
  std::vector<nlohmann::json> out;
  std::string err, raw;
  int rc = -1;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// out_path: where stdout goes (default a temporary file read back into raw/out).
Result run(const std::string& args, const std::string& input, const std::string& out_path = "") {
  const std::string base = "/tmp/jaco_model_cli_" + std::to_string(getpid());
  {
    std::ofstream f(base + ".in");
    f << input;
  }
  const std::string out_file = out_path.empty() ? base + ".out" : out_path;
  const std::string cmd =
      std::string(JCM_CLI) + " " + args + " < " + base + ".in > " + out_file + " 2> " + base + ".err";
  Result r;
  const int st = std::system(cmd.c_str());
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.raw = slurp(base + ".out");
  std::istringstream out(r.raw);
  std::string line;
  while (std::getline(out, line)) {
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded()) r.out.push_back(j);
  }
  r.err = slurp(base + ".err");
  std::remove((base + ".in").c_str());
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

const char* kRefLine =
    R"({"q":[0.3,-0.5,0.7,1.1,-0.4,0.9],"qd":[0.1,-0.2,0.3,-0.4,0.5,-0.6],"qdd":[0.5,0.4,-0.3,0.2,-0.1,0.6]})"
    "\n";
const double kTauRef[6] = {0.070505, 5.183596, 5.191902, 0.801055, 0.456588, -0.018919};
const double kGRef[6] = {0, 5.071131, 5.232393, 0.808746, 0.462636, -0.019408};

TEST(ModelCli, AnswersReferenceStateInEachScalar) {
  for (const char* s : {"double", "float", "fixed"}) {
    const Result r = run(std::string("--scalar ") + s, kRefLine);
    ASSERT_EQ(r.rc, 0) << s << ": " << r.err;
    ASSERT_EQ(r.out.size(), 1u);
    const auto& o = r.out[0];
    for (const char* k : {"T", "J", "M", "g", "c", "tau"}) ASSERT_TRUE(o.contains(k)) << k;
    ASSERT_EQ(o["T"].size(), 16u);
    ASSERT_EQ(o["J"].size(), 36u);
    ASSERT_EQ(o["M"].size(), 36u);
    const double tol = std::string(s) == "double" ? 1e-6 : std::string(s) == "float" ? 1e-4 : 2e-3;
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(o["tau"][i].get<double>(), kTauRef[i], tol) << s << " tau " << i;
      EXPECT_NEAR(o["g"][i].get<double>(), kGRef[i], tol) << s << " g " << i;
      // tau = M qdd + c + g
      double sum = o["c"][i].get<double>() + o["g"][i].get<double>();
      const double qdd[6] = {0.5, 0.4, -0.3, 0.2, -0.1, 0.6};
      for (int k = 0; k < 6; ++k) sum += o["M"][6 * i + k].get<double>() * qdd[k];
      EXPECT_NEAR(sum, o["tau"][i].get<double>(), 10 * tol) << s;
    }
    EXPECT_EQ(o["T"][15].get<double>(), 1.0);
  }
}

TEST(ModelCli, EveryLineIsAnsweredInOrderBadOnesWithAnErrorObject) {
  const std::string in = std::string(kRefLine) + "{\"q\":[1,2]}\n" + "not json\n" + "\n" + kRefLine +
                         "{\"q\":[0,0,0,0,0,0],\"angles\":\"grad\"}\n";
  const Result r = run("", in);
  EXPECT_EQ(r.rc, 1);
  // Output line N answers input line N: six lines, the blank one blank.
  std::vector<std::string> lines;
  std::istringstream ss(r.raw);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 6u) << r.raw;
  EXPECT_TRUE(lines[3].empty());
  ASSERT_EQ(r.out.size(), 5u);
  const int want_line[5] = {0, 2, 3, 0, 6};  // 0: a result
  for (size_t i = 0; i < 5; ++i) {
    const auto& o = r.out[i];
    if (want_line[i] == 0) {
      EXPECT_TRUE(o.contains("tau") && !o.contains("error")) << i;
    } else {
      ASSERT_TRUE(o.contains("error") && o["error"].is_string()) << o.dump();
      EXPECT_EQ(o["line"].get<int>(), want_line[i]) << o.dump();
      EXPECT_FALSE(o.contains("tau"));
    }
  }
  EXPECT_NE(r.out[1]["error"].get<std::string>().find("\"q\""), std::string::npos) << r.out[1].dump();
  EXPECT_NE(r.err.find("line 2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 6:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("line 1:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("line 5:"), std::string::npos) << r.err;
}

TEST(ModelCli, RobotAnglesFollowTable34) {
  // Robot (180, 180, 180, 0, 180, 90) deg is DH (-180, 90, -90, 0, 0, 180) deg; 540 = 180 unwrapped.
  const std::string robot = R"({"q":[540,180,180,0,180,90],"angles":"robot"})" "\n";
  const std::string dh = R"({"q":[-3.141592653589793,1.5707963267948966,-1.5707963267948966,0,0,3.141592653589793]})" "\n";
  const Result a = run("", robot), b = run("", dh);
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(a.out[0]["T"][i].get<double>(), b.out[0]["T"][i].get<double>(), 1e-12);
}

TEST(ModelCli, PayloadRaisesGravityTorque) {
  const Result a = run("", kRefLine), b = run("--payload 1.5 --payload-com 0,0,0.05", kRefLine);
  ASSERT_EQ(a.rc, 0);
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_GT(std::abs(b.out[0]["g"][1].get<double>()), std::abs(a.out[0]["g"][1].get<double>()) + 1.0);
}

TEST(ModelCli, ArgumentsAndHelp) {
  const Result h = run("--help", "");
  EXPECT_EQ(h.rc, 0);
  EXPECT_NE(h.raw.find("usage: jaco-model"), std::string::npos);
  EXPECT_NE(h.raw.find("Exit: 0"), std::string::npos);
  EXPECT_NE(h.raw.find("3 stdout could not be written"), std::string::npos);
  EXPECT_EQ(run("--scalar quad", "").rc, 2);
  EXPECT_EQ(run("--payload heavy", "").rc, 2);
  EXPECT_EQ(run("--payload 9", "").rc, 2);  // above the rated payload
  EXPECT_EQ(run("--payload-com 1,2", "").rc, 2);
  EXPECT_EQ(run("--frobnicate", "").rc, 2);
  EXPECT_EQ(run("--scalar", "").rc, 2);
}

TEST(ModelCli, FixedReportsOutOfRangeInput) {
  const Result r = run("--scalar fixed", R"({"q":[0,0,0,0,0,0],"qd":[3000,0,0,0,0,0]})" "\n");
  EXPECT_EQ(r.rc, 1);
  ASSERT_EQ(r.out.size(), 1u);
  EXPECT_EQ(r.out[0]["line"].get<int>(), 1);
  EXPECT_NE(r.out[0]["error"].get<std::string>().find("fixed-point"), std::string::npos);
  EXPECT_NE(r.err.find("line 1:"), std::string::npos);
}

TEST(ModelCli, AllGoodLinesExitZero) {
  const Result r = run("", std::string(kRefLine) + kRefLine);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.size(), 2u);
}

// A full device: the answers are lost, so the exit code must say so (3) with a message.
TEST(ModelCli, WriteErrorOnAFullDeviceExitsThree) {
  std::string in;
  for (int i = 0; i < 200; ++i) in += kRefLine;  // more than one stdio buffer
  const Result r = run("", in, "/dev/full");
  EXPECT_EQ(r.rc, 3) << r.err;
  EXPECT_NE(r.err.find("cannot write stdout"), std::string::npos) << r.err;
  const Result one = run("", kRefLine, "/dev/full");  // caught at the final flush
  EXPECT_EQ(one.rc, 3) << one.err;
  const Result bad = run("", "nonsense\n", "/dev/full");  // error objects are output too
  EXPECT_EQ(bad.rc, 3) << bad.err;
  EXPECT_EQ(run("--help", "", "/dev/full").rc, 3);
}

}  // namespace
