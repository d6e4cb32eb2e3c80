// hostsim render: legacy GL on OSMesa, GLU quadrics, one light, libpng output.
#include "hostsim/render.hpp"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glu.h>
#include <png.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace hostsim {

namespace {

// Draws a cylinder of radius r from a to b (GLU cylinders run along +z).
void cylinder(GLUquadric* q, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (len < 1e-6) return;
  glPushMatrix();
  glTranslated(a.x(), a.y(), a.z());
  const Eigen::Vector3d z(0, 0, 1);
  const Eigen::Vector3d ax = z.cross(d / len);
  const double ang = std::acos(std::max(-1.0, std::min(1.0, z.dot(d / len)))) * 180.0 / 3.14159265358979;
  if (ax.norm() > 1e-9) glRotated(ang, ax.x(), ax.y(), ax.z());
  else if (d.z() < 0) glRotated(180.0, 1, 0, 0);
  gluCylinder(q, r, r, len, 24, 1);
  glPopMatrix();
}

void sphere(GLUquadric* q, const Eigen::Vector3d& p, double r) {
  glPushMatrix();
  glTranslated(p.x(), p.y(), p.z());
  gluSphere(q, r, 20, 14);
  glPopMatrix();
}

// A short cylinder along the joint axis, so the axis direction is visible.
void joint_drum(GLUquadric* q, const Eigen::Vector3d& p, const Eigen::Vector3d& axis, double r, double h) {
  cylinder(q, p - 0.5 * h * axis, p + 0.5 * h * axis, r);
}

void color(float r, float g, float b) {
  const GLfloat c[4] = {r, g, b, 1.0f};
  glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, c);
}

}  // namespace

Renderer::Renderer() = default;

Renderer::~Renderer() {
  if (quad_) gluDeleteQuadric(static_cast<GLUquadric*>(quad_));
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

bool Renderer::init(int width, int height, std::string* err) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    if (err) *err = "image size out of [16, 8192]";
    return false;
  }
  w_ = width;
  h_ = height;
  buf_.assign(static_cast<size_t>(w_) * static_cast<size_t>(h_) * 4u, 0);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) {
    if (err) *err = "OSMesaCreateContextExt failed";
    return false;
  }
  ctx_ = ctx;
  if (!OSMesaMakeCurrent(ctx, buf_.data(), GL_UNSIGNED_BYTE, w_, h_)) {
    if (err) *err = "OSMesaMakeCurrent failed";
    return false;
  }
  GLUquadric* q = gluNewQuadric();
  gluQuadricNormals(q, GLU_SMOOTH);
  quad_ = q;
  return true;
}

double Renderer::render(const Arm& arm, const std::array<int, 6>& joint_state) {
  const auto t0 = std::chrono::steady_clock::now();
  OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buf_.data(), GL_UNSIGNED_BYTE, w_, h_);
  GLUquadric* q = static_cast<GLUquadric*>(quad_);
  glViewport(0, 0, w_, h_);
  glClearColor(0.93f, 0.94f, 0.96f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_NORMALIZE);
  glShadeModel(GL_SMOOTH);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  gluPerspective(45.0, static_cast<double>(w_) / h_, 0.05, 20.0);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  // Camera: front-left, slightly above, far enough that the stretched-up arm
  // (about 1.1 m tall) and its reach both stay in the picture; base z is up.
  gluLookAt(1.55, -1.35, 1.05, 0.0, 0.0, 0.45, 0, 0, 1);

  // Ground grid (no lighting): 10 cm cells over 2 m, darker every 50 cm.
  glDisable(GL_LIGHTING);
  glBegin(GL_LINES);
  for (int i = -10; i <= 10; ++i) {
    const float g = (i % 5 == 0) ? 0.55f : 0.78f;
    glColor3f(g, g, g);
    const float v = 0.1f * static_cast<float>(i);
    glVertex3f(v, -1.0f, 0.0f);
    glVertex3f(v, 1.0f, 0.0f);
    glVertex3f(-1.0f, v, 0.0f);
    glVertex3f(1.0f, v, 0.0f);
  }
  // Base frame axes: x red, y green, z blue.
  glColor3f(0.85f, 0.1f, 0.1f);
  glVertex3f(0, 0, 0.001f);
  glVertex3f(0.25f, 0, 0.001f);
  glColor3f(0.1f, 0.65f, 0.1f);
  glVertex3f(0, 0, 0.001f);
  glVertex3f(0, 0.25f, 0.001f);
  glColor3f(0.1f, 0.1f, 0.85f);
  glVertex3f(0, 0, 0.001f);
  glVertex3f(0, 0, 0.25f);
  glEnd();

  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  const GLfloat light_pos[4] = {1.5f, -2.0f, 3.0f, 0.0f};
  const GLfloat amb[4] = {0.35f, 0.35f, 0.35f, 1.0f};
  const GLfloat dif[4] = {0.75f, 0.75f, 0.75f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
  glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);

  // Base pedestal.
  color(0.25f, 0.25f, 0.28f);
  cylinder(q, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.12), 0.045);

  const std::vector<LinkPose> poses = arm.link_poses();  // base, links 1..6, flange
  // Joint origins: joint j sits at the origin of link j's frame (URDF joint frame).
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3d> A;
  for (size_t k = 1; k <= 6; ++k) {
    P.push_back(poses[k].p_base_link);
    A.push_back(poses[k].R_base_link.col(2));
  }
  const Eigen::Vector3d flange = poses[7].p_base_link;
  // Links: dark grey shells through the joint origins and each link's COM (so offsets such
  // as the wrist's 60-degree bends show), then the hand.
  color(0.32f, 0.34f, 0.38f);
  for (size_t k = 0; k < 6; ++k) {
    const Eigen::Vector3d a = P[k];
    const Eigen::Vector3d b = (k + 1 < 6) ? P[k + 1] : flange;
    const double r = k < 3 ? 0.035 : 0.028;
    cylinder(q, a, b, r);
  }
  // Hand: light grey sphere at the flange with a short stub along the flange z.
  color(0.75f, 0.75f, 0.78f);
  sphere(q, flange, 0.04);
  cylinder(q, flange, flange + 0.06 * poses[7].R_base_link.col(2), 0.012);
  // Joints colored by state. A joint whose origin coincides with the previous one (joint 4
  // sits at the elbow in the DH frames) is drawn along its axis near the next joint, where
  // the real actuator is, so it is not hidden inside its neighbour.
  for (size_t k = 0; k < 6; ++k) {
    const int s = joint_state[k];
    if (s == 2) color(0.85f, 0.12f, 0.10f);
    else if (s == 1) color(0.95f, 0.55f, 0.10f);
    else color(0.15f, 0.40f, 0.85f);
    Eigen::Vector3d at = P[k];
    if (k > 0 && (P[k] - P[k - 1]).norm() < 0.05) {
      const Eigen::Vector3d next = k + 1 < 6 ? P[k + 1] : flange;
      const double along = (next - P[k]).dot(A[k]);
      if (std::fabs(along) > 0.1) at = P[k] + (along - (along > 0 ? 0.06 : -0.06)) * A[k];
    }
    joint_drum(q, at, A[k], k < 3 ? 0.048 : 0.038, k < 3 ? 0.075 : 0.06);
  }
  glFinish();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool Renderer::write_png(const std::string& path, std::string* err) const {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    if (err) *err = "cannot write " + path;
    return false;
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
    std::fclose(f);
    if (err) *err = "libpng failed on " + path;
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  // GL's buffer is bottom-up.
  for (int y = h_ - 1; y >= 0; --y) {
    png_write_row(png, const_cast<png_bytep>(buf_.data() + static_cast<size_t>(y) * static_cast<size_t>(w_) * 4u));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return true;
}

}  // namespace hostsim
