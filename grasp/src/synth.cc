// Scene synthesis: primitives, an exact ray-vs-triangle z-buffer, D435-like noise and holes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/grasp/synth.h"

namespace imdial::grasp {
namespace {

void add_quad(Mesh& m, int a, int b, int c, int d) {
  m.faces.push_back({a, b, c});
  m.faces.push_back({a, c, d});
}

Eigen::Isometry3d camera_pose_in_table(const SynthCamera& cam) {
  const double el = cam.elevation_deg * M_PI / 180, az = cam.azimuth_deg * M_PI / 180;
  const Eigen::Vector3d dir(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
  const Eigen::Vector3d c = cam.look_at + cam.distance * dir;
  const Eigen::Vector3d f = (cam.look_at - c).normalized();
  Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitZ());
  if (r.norm() < 1e-9) r = Eigen::Vector3d::UnitX();
  r.normalize();
  const Eigen::Vector3d y = f.cross(r);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = r;
  t.linear().col(1) = y;
  t.linear().col(2) = f;
  t.translation() = c;
  return t;  // table_from_camera
}

}  // namespace

Mesh make_box(const Eigen::Vector3d& s) {
  Mesh m;
  const Eigen::Vector3d h = s / 2;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  add_quad(m, 0, 2, 3, 1);  // bottom (-z)
  add_quad(m, 4, 5, 7, 6);  // top
  add_quad(m, 0, 1, 5, 4);  // -y
  add_quad(m, 2, 6, 7, 3);  // +y
  add_quad(m, 0, 4, 6, 2);  // -x
  add_quad(m, 1, 3, 7, 5);  // +x
  return m;
}

Mesh make_cylinder(double radius, double height, int segments) {
  Mesh m;
  segments = std::max(segments, 3);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -height / 2);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), height / 2);
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0, 0, -height / 2);
  m.vertices.emplace_back(0, 0, height / 2);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    add_quad(m, 2 * i, 2 * j, 2 * j + 1, 2 * i + 1);
    m.faces.push_back({bottom, 2 * j, 2 * i});
    m.faces.push_back({bottom + 1, 2 * i + 1, 2 * j + 1});
  }
  return m;
}

Mesh make_sphere(double radius, int rings, int segments) {
  Mesh m;
  rings = std::max(rings, 2);
  segments = std::max(segments, 3);
  m.vertices.emplace_back(0, 0, -radius);
  for (int r = 1; r < rings; ++r) {
    const double t = M_PI * r / rings - M_PI / 2;
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      m.vertices.emplace_back(radius * std::cos(t) * std::cos(a), radius * std::cos(t) * std::sin(a), radius * std::sin(t));
    }
  }
  m.vertices.emplace_back(0, 0, radius);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.faces.push_back({0, at(1, s + 1), at(1, s)});
    m.faces.push_back({top, at(rings - 1, s), at(rings - 1, s + 1)});
  }
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) add_quad(m, at(r, s), at(r, s + 1), at(r + 1, s + 1), at(r + 1, s));
  return m;
}

void normalize_mesh(Mesh& mesh, double extent) {
  if (mesh.vertices.empty()) return;
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double size = (hi - lo).maxCoeff();
  const double s = size > 0 ? extent / size : 1;
  const Eigen::Vector3d c = (lo + hi) / 2;
  for (auto& v : mesh.vertices) v = (v - c) * s;
}

Eigen::Vector3d solid_centroid(const Mesh& m) {
  double vol = 0, area = 0;
  Eigen::Vector3d cv = Eigen::Vector3d::Zero(), ca = Eigen::Vector3d::Zero();
  for (const auto& f : m.faces) {
    const auto &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const double v = a.dot(b.cross(c)) / 6;
    vol += v;
    cv += v * (a + b + c) / 4;
    const double ar = (b - a).cross(c - a).norm() / 2;
    area += ar;
    ca += ar * (a + b + c) / 3;
  }
  if (std::abs(vol) > 1e-12 && area > 0 && std::abs(vol) > 1e-6 * std::pow(area, 1.5)) return cv / vol;
  return area > 0 ? Eigen::Vector3d(ca / area) : Eigen::Vector3d::Zero();
}

RenderedScene render_scene(const SynthScene& scene) {
  const SynthCamera& cam = scene.camera;
  const int W = cam.width, H = cam.height;
  const std::size_t N = static_cast<std::size_t>(W) * H;
  const auto& K = cam.intrinsics;
  RenderedScene out;
  const Eigen::Isometry3d table_from_camera = camera_pose_in_table(cam);
  out.camera_from_table = table_from_camera.inverse();
  const Eigen::Vector3d n_cam = out.camera_from_table.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d o_cam = out.camera_from_table.translation();
  out.table_plane << n_cam, -n_cam.dot(o_cam);

  // Triangles in the camera frame, with their label and colour.
  struct Tri {
    Eigen::Vector3d a, b, c;
    int object;  // -1 = table
  };
  std::vector<Tri> tris;
  {
    const double hx = scene.table_size.x() / 2, hy = scene.table_size.y() / 2;
    const Eigen::Vector3d p[4] = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
    Eigen::Vector3d q[4];
    for (int i = 0; i < 4; ++i) q[i] = out.camera_from_table * (p[i] + Eigen::Vector3d(cam.look_at.x(), cam.look_at.y(), 0));
    tris.push_back({q[0], q[1], q[2], -1});
    tris.push_back({q[0], q[2], q[3], -1});
  }
  out.objects.resize(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    for (const auto& v : o.mesh.vertices) zmin = std::min(zmin, v.z()), zmax = std::max(zmax, v.z());
    Eigen::Isometry3d table_from_object = Eigen::Isometry3d::Identity();
    table_from_object.linear() = Eigen::AngleAxisd(o.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    table_from_object.translation() = Eigen::Vector3d(o.position.x(), o.position.y(), o.z_offset - zmin);
    const Eigen::Isometry3d camera_from_object = out.camera_from_table * table_from_object;
    for (const auto& f : o.mesh.faces)
      tris.push_back({camera_from_object * o.mesh.vertices[f[0]], camera_from_object * o.mesh.vertices[f[1]],
                      camera_from_object * o.mesh.vertices[f[2]], static_cast<int>(k)});
    ObjectTruth& t = out.objects[k];
    t.name = o.name;
    t.label = static_cast<std::uint32_t>(20 + 10 * k);
    t.centre = camera_from_object * solid_centroid(o.mesh);
    t.height = o.z_offset + (zmax - zmin);
  }

  // Exact z-buffer: per pixel, the nearest ray-plane hit inside a triangle's projection.
  std::vector<double> zbuf(N, std::numeric_limits<double>::infinity());
  std::vector<int> owner(N, -2);
  std::vector<double> shade(N, 0);
  for (const Tri& t : tris) {
    if (t.a.z() < 0.05 || t.b.z() < 0.05 || t.c.z() < 0.05) continue;  // behind or too near: not in our scenes
    Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    if (n.norm() < 1e-15) continue;
    n.normalize();
    auto proj = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(K.fx * p.x() / p.z() + K.cx, K.fy * p.y() / p.z() + K.cy); };
    const Eigen::Vector2d pa = proj(t.a), pb = proj(t.b), pc = proj(t.c);
    const double area = (pb - pa).x() * (pc - pa).y() - (pb - pa).y() * (pc - pa).x();
    if (std::abs(area) < 1e-12) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.x(), pb.x(), pc.x()}))));
    const int u1 = std::min(W - 1, static_cast<int>(std::floor(std::max({pa.x(), pb.x(), pc.x()}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.y(), pb.y(), pc.y()}))));
    const int v1 = std::min(H - 1, static_cast<int>(std::floor(std::max({pa.y(), pb.y(), pc.y()}))));
    const double nd0 = n.dot(t.a);
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector2d p(u, v);
        auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
          return (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
        };
        double w0 = edge(pb, pc, p), w1 = edge(pc, pa, p), w2 = edge(pa, pb, p);
        if (area < 0) w0 = -w0, w1 = -w1, w2 = -w2;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const Eigen::Vector3d d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1);
        const double nd = n.dot(d);
        if (std::abs(nd) < 1e-12) continue;
        const double z = nd0 / nd;
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        if (z > 0 && z < zbuf[i]) {
          zbuf[i] = z;
          owner[i] = t.object;
          shade[i] = std::abs(nd) / d.norm();
        }
      }
  }

  std::mt19937_64 rng(scene.noise.seed);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  std::vector<char> hole(N, 0);
  const SynthNoise& nz = scene.noise;
  if (nz.enabled) {
    for (std::size_t i = 0; i < N; ++i) hole[i] = uni(rng) < nz.dropout;
    for (int h = 0; h < nz.hole_patches; ++h) {
      const int w = 5 + static_cast<int>(uni(rng) * 35), hh = 5 + static_cast<int>(uni(rng) * 25);
      const int u = static_cast<int>(uni(rng) * (W - w)), v = static_cast<int>(uni(rng) * (H - hh));
      for (int y = v; y < v + hh; ++y)
        for (int x = u; x < u + w; ++x) hole[static_cast<std::size_t>(y) * W + x] = 1;
    }
  }
  out.depth.assign(N, 0);
  out.depth_exact.assign(N, 0);
  out.color.assign(N, {0, 0, 0});
  OrganizedCloud& c = out.cloud;
  c.width = W;
  c.height = H;
  c.points.assign(N, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  c.labels.assign(N, 0);
  std::vector<Eigen::Vector3d> vis_sum(scene.objects.size(), Eigen::Vector3d::Zero());
  std::vector<std::array<int, 4>> bb(scene.objects.size(), {W, H, -1, -1});
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      const int o = owner[i];
      const double tex = nz.enabled ? gauss(rng) * 6 : 0;
      if (o == -2) {
        out.color[i] = {30, 30, 35};
        continue;
      }
      const auto& base = o < 0 ? scene.table_color : scene.objects[o].color;
      const double s = 0.35 + 0.65 * shade[i];
      for (int ch = 0; ch < 3; ++ch) out.color[i][ch] = static_cast<std::uint8_t>(std::clamp(base[ch] * s + tex, 0.0, 255.0));
      out.depth_exact[i] = static_cast<float>(zbuf[i]);
      if (nz.enabled && (hole[i] || shade[i] < nz.grazing_cos)) continue;
      double z = zbuf[i];
      if (nz.enabled) {
        z += gauss(rng) * nz.axial * z * z;
        const long q = std::lround(z / nz.quantization);
        if (q <= 0 || q > 65535) continue;
        out.depth[i] = static_cast<std::uint16_t>(q);
        z = q * nz.quantization;
      } else {
        out.depth[i] = static_cast<std::uint16_t>(std::clamp<long>(std::lround(z * 1000), 1, 65535));
      }
      c.points[i] = Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z).cast<float>();
      c.labels[i] = o < 0 ? 1 : out.objects[o].label;
      if (o >= 0) {
        const double ze = zbuf[i];
        vis_sum[o] += Eigen::Vector3d((u - K.cx) * ze / K.fx, (v - K.cy) * ze / K.fy, ze);
        ++out.objects[o].pixels;
        auto& b = bb[o];
        b = {std::min(b[0], u), std::min(b[1], v), std::max(b[2], u), std::max(b[3], v)};
      }
    }
  c.colors = out.color;
  for (std::size_t k = 0; k < out.objects.size(); ++k) {
    ObjectTruth& t = out.objects[k];
    if (t.pixels == 0) continue;
    t.visible_centroid = vis_sum[k] / static_cast<double>(t.pixels);
    t.box = Box{double(bb[k][0]), double(bb[k][1]), double(bb[k][2] + 1), double(bb[k][3] + 1)};
  }
  return out;
}

Result<SynthScene> preset_scene(std::string_view name) {
  SynthScene s;
  auto box = [](std::string n, Eigen::Vector3d size, Eigen::Vector2d at, double yaw, std::array<std::uint8_t, 3> col, double z = 0) {
    SceneObject o;
    o.name = std::move(n);
    o.mesh = make_box(size);
    o.position = at;
    o.yaw_deg = yaw;
    o.color = col;
    o.z_offset = z;
    return o;
  };
  if (name == "single") {
    s.objects.push_back(box("box", {0.06, 0.06, 0.12}, {0, 0}, 20, {200, 60, 40}));
  } else if (name == "clutter") {
    // the target, a distractor 8 mm beside it (inside any tight box around the target), a can
    s.objects.push_back(box("target", {0.06, 0.06, 0.12}, {0, 0}, 0, {200, 60, 40}));
    s.objects.push_back(box("distractor", {0.08, 0.05, 0.10}, {0.03 + 0.008 + 0.04, 0.01}, 0, {40, 90, 200}));
    SceneObject can;
    can.name = "can";
    can.mesh = make_cylinder(0.033, 0.12);
    can.position = {-0.13, 0.08};
    can.color = {60, 170, 60};
    s.objects.push_back(std::move(can));
  } else if (name == "stacked") {
    s.objects.push_back(box("bottom", {0.12, 0.09, 0.05}, {0, 0}, 10, {40, 90, 200}));
    s.objects.push_back(box("top", {0.06, 0.05, 0.06}, {0, 0}, 10, {200, 60, 40}, 0.05));
  } else if (name == "round") {
    SceneObject can;
    can.name = "can";
    can.mesh = make_cylinder(0.033, 0.115);
    can.color = {200, 60, 40};
    s.objects.push_back(std::move(can));
  } else {
    return make_error("unknown scene preset '" + std::string(name) + "' (single, clutter, stacked, round)", "preset");
  }
  return s;
}

Status write_scene(const RenderedScene& r, const SynthCamera& cam, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error("cannot create folder: " + ec.message(), dir.string());
  if (auto s = write_pcd(dir / "scene.pcd", r.cloud, PcdEncoding::kBinaryCompressed); !s) return s;
  const int W = r.cloud.width, H = r.cloud.height;
  cv::Mat depth(H, W, CV_16UC1), color(H, W, CV_8UC3);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      depth.at<std::uint16_t>(v, u) = r.depth[i];
      color.at<cv::Vec3b>(v, u) = {r.color[i][2], r.color[i][1], r.color[i][0]};
    }
  for (auto [name, mat] : {std::pair{"depth.png", &depth}, std::pair{"color.png", &color}}) {
    std::vector<uchar> buf;
    if (!image_codecs::imencode(".png", *mat, buf)) return make_error("PNG encoding failed", (dir / name).string());
    if (auto s = write_file_atomically(dir / name, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size())); !s) return s;
  }
  JsonWriter w;
  auto vec = [&](const Eigen::Vector3d& v) {
    w.begin_array();
    for (int k = 0; k < 3; ++k) w.value(v[k]);
    w.end_array();
  };
  w.begin_object();
  w.key("width").value(W).key("height").value(H);
  write_intrinsics(w.key("intrinsics"), cam.intrinsics);
  w.key("depth_scale").value(0.001);
  w.key("table_plane").begin_array();
  for (int k = 0; k < 4; ++k) w.value(r.table_plane[k]);
  w.end_array();
  w.key("camera_from_table").begin_array();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) w.value(r.camera_from_table.matrix()(i, j));
  w.end_array();
  w.key("objects").begin_array();
  for (const auto& o : r.objects) {
    w.begin_object().key("name").value(o.name).key("label").value(static_cast<std::int64_t>(o.label));
    w.key("centre");
    vec(o.centre);
    w.key("visible_centroid");
    vec(o.visible_centroid);
    w.key("box").value(o.box);
    w.key("pixels").value(static_cast<std::int64_t>(o.pixels)).key("height").value(o.height);
    w.end_object();
  }
  w.end_array().end_object();
  return write_file_atomically(dir / "truth.json", w.str() + "\n");
}

}  // namespace imdial::grasp
