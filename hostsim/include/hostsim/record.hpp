// hostsim record: the --record file, one JSON line per message the simulator received.
//
// Each line is the envelope {"t":T[,"mode":M],"msg":MESSAGE}: t the simulated time (s),
// mode the joint's control mode when the message arrived ("position" or "torque"; joints
// only), and MESSAGE the message as rs485_proto's rs_text_json prints it, the object every
// bus tool shares (docs/text-format.md).
#pragma once

#include <cstdio>
#include <string>

#include "hostsim/proto.hpp"

namespace hostsim {

class Record {
 public:
  Record() = default;
  ~Record();
  Record(const Record&) = delete;
  Record& operator=(const Record&) = delete;

  /// Creates (truncates) path. false and a readable message on error.
  bool open(const std::string& path, std::string* err);
  bool is_open() const { return f_ != nullptr; }
  /// Appends the line of message m received at t_s; mode is nullptr for no "mode" member.
  /// codec decodes the 0x14 fields as the simulator reads them.
  void write(double t_s, const char* mode, const rs_msg_t& m, const rs_codec_cfg_t& codec);
  /// Pushes buffered lines to the file.
  void flush();

 private:
  FILE* f_ = nullptr;
};

}  // namespace hostsim
