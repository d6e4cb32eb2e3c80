// hostsim record: envelope around rs_text_json, one line per received message.
#include "hostsim/record.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

namespace hostsim {

Record::~Record() {
  if (f_) std::fclose(f_);
}

bool Record::open(const std::string& path, std::string* err) {
  if (f_) std::fclose(f_);
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) {
    *err = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

void Record::write(double t_s, const char* mode, const rs_msg_t& m, const rs_codec_cfg_t& codec) {
  if (!f_) return;
  char msg[RS_TEXT_JSON_MAX];
  // RS_TEXT_JSON_MAX holds every message; a failure would be a library bug, and the line
  // is then kept with the message part null rather than lost.
  const bool ok = rs_text_json(&m, &codec, msg, sizeof msg, nullptr) == RS_OK;
  // Simulated time with nine significant digits.
  char t[40] = "null";
  if (std::isfinite(t_s)) std::snprintf(t, sizeof t, "%.9g", t_s);
  if (mode)
    std::fprintf(f_, "{\"t\":%s,\"mode\":\"%s\",\"msg\":%s}\n", t, mode, ok ? msg : "null");
  else
    std::fprintf(f_, "{\"t\":%s,\"msg\":%s}\n", t, ok ? msg : "null");
}

void Record::flush() {
  if (f_) std::fflush(f_);
}

}  // namespace hostsim
