// hostsim render: off-screen pictures of the arm with OSMesa (no display needed).
// Ground grid (10 cm cells, 1 m lines darker), base-frame axes, links as shaded cylinders
// between joint origins, joints as spheres colored by mode (blue position, orange torque,
// red latched error), camera looking at the arm from front-left above.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hostsim/arm.hpp"

namespace hostsim {

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  bool init(int width, int height, std::string* err);
  /// Draws the arm; joint_state[j]: 0 position, 1 torque, 2 error. Returns render time (ms).
  double render(const Arm& arm, const std::array<int, 6>& joint_state);
  /// Writes the last render as an RGB PNG (rows flipped: GL is bottom-up).
  bool write_png(const std::string& path, std::string* err) const;
  const std::vector<uint8_t>& rgba() const { return buf_; }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  void* ctx_ = nullptr;
  void* quad_ = nullptr;
  int w_ = 0, h_ = 0;
  std::vector<uint8_t> buf_;
};

}  // namespace hostsim
