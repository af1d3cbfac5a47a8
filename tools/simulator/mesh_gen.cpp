#include "tools/simulator/mesh_gen.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace cellmap::sim {

namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

Vec3 at(const Vec2& p, double z) { return Vec3(p.x(), p.y(), z); }

/// The outline offset inwards by d (convex, counter-clockwise): each edge moves along its inner
/// normal and neighbouring edges are intersected again.
std::vector<Vec2> offsetInwards(const std::vector<Vec2>& outline, double d) {
  const std::size_t n = outline.size();
  std::vector<Vec2> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& p0 = outline[(k + n - 1) % n];
    const Vec2& p1 = outline[k];
    const Vec2& p2 = outline[(k + 1) % n];
    const Vec2 d0 = (p1 - p0).normalized(), d1 = (p2 - p1).normalized();
    const Vec2 n0(-d0.y(), d0.x()), n1(-d1.y(), d1.x());  // inner normals of a CCW outline
    // Solve p1 + n0*d + s*d0 == p1 + n1*d + u*d1 for the corner of the two moved lines.
    const Vec2 a = p1 + n0 * d, b = p1 + n1 * d;
    Eigen::Matrix2d M;
    M << d0, -d1;
    const Eigen::Vector2d su = M.colPivHouseholderQr().solve(b - a);
    out[k] = a + su[0] * d0;
  }
  return out;
}

/// A vertical wall face over the edge a→b from z0 to z1, facing `normal`, optionally with a
/// rectangular hole [u0, u1] x [h0, h1] (u: distance from a along the edge).
void appendWallFace(TriangleMesh& mesh, const Vec2& a, const Vec2& b, double z0, double z1,
                    const Vec3& normal, const double* hole) {
  if (hole == nullptr) {
    appendQuad(mesh, at(a, z0), at(b, z0), at(b, z1), at(a, z1), normal);
    return;
  }
  const Vec2 dir = (b - a).normalized();
  const double len = (b - a).norm();
  const double u0 = hole[0], u1 = hole[1], h0 = hole[2], h1 = hole[3];
  auto p = [&](double u, double z) { return at(a + dir * u, z); };
  appendQuad(mesh, p(0, z0), p(u0, z0), p(u0, z1), p(0, z1), normal);      // left of the hole
  appendQuad(mesh, p(u1, z0), p(len, z0), p(len, z1), p(u1, z1), normal);  // right of it
  appendQuad(mesh, p(u0, z0), p(u1, z0), p(u1, h0), p(u0, h0), normal);    // below
  appendQuad(mesh, p(u0, h1), p(u1, h1), p(u1, z1), p(u0, z1), normal);    // above
}

}  // namespace

void appendTriangle(TriangleMesh& mesh, const Vec3& a, const Vec3& b, const Vec3& c,
                    const Vec3& outward) {
  const int i = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(a.cast<float>());
  mesh.vertices.push_back(b.cast<float>());
  mesh.vertices.push_back(c.cast<float>());
  if ((b - a).cross(c - a).dot(outward) >= 0)
    mesh.triangles.emplace_back(i, i + 1, i + 2);
  else
    mesh.triangles.emplace_back(i, i + 2, i + 1);
}

void appendQuad(TriangleMesh& mesh, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                const Vec3& outward) {
  appendTriangle(mesh, a, b, c, outward);
  appendTriangle(mesh, a, c, d, outward);
}

void appendCuboid(TriangleMesh& mesh, const Vec3& lo, const Vec3& hi) {
  auto corner = [&](int x, int y, int z) {
    return Vec3(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
  };
  appendQuad(mesh, corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(0, 1, 0),
             -Vec3::UnitZ());
  appendQuad(mesh, corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1),
             Vec3::UnitZ());
  appendQuad(mesh, corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(0, 0, 1),
             -Vec3::UnitY());
  appendQuad(mesh, corner(0, 1, 0), corner(1, 1, 0), corner(1, 1, 1), corner(0, 1, 1),
             Vec3::UnitY());
  appendQuad(mesh, corner(0, 0, 0), corner(0, 1, 0), corner(0, 1, 1), corner(0, 0, 1),
             -Vec3::UnitX());
  appendQuad(mesh, corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, 0, 1),
             Vec3::UnitX());
}

TriangleMesh makeFloor(double size) {
  TriangleMesh mesh;
  const double h = size / 2;
  appendQuad(mesh, Vec3(-h, -h, 0), Vec3(h, -h, 0), Vec3(h, h, 0), Vec3(-h, h, 0), Vec3::UnitZ());
  return mesh;
}

TriangleMesh makeEurPallet() {
  constexpr double L = 1.200, W = 0.800;
  constexpr double board = 0.022, block = 0.078;
  constexpr double wide = 0.145, narrow = 0.100;
  TriangleMesh mesh;
  // Bottom deck: three boards along x (two 100 mm at the sides, one 145 mm in the middle).
  const double bottom_y[3] = {-(W / 2 - narrow / 2), 0.0, W / 2 - narrow / 2};
  const double bottom_w[3] = {narrow, wide, narrow};
  for (int i = 0; i < 3; ++i)
    appendCuboid(mesh, Vec3(-L / 2, bottom_y[i] - bottom_w[i] / 2, 0),
                 Vec3(L / 2, bottom_y[i] + bottom_w[i] / 2, board));
  // Nine blocks, 145 mm along x; 100 mm along y in the outer rows, 145 mm in the middle row.
  const double block_x[3] = {-(L / 2 - wide / 2), 0.0, L / 2 - wide / 2};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      appendCuboid(mesh, Vec3(block_x[i] - wide / 2, bottom_y[j] - bottom_w[j] / 2, board),
                   Vec3(block_x[i] + wide / 2, bottom_y[j] + bottom_w[j] / 2, board + block));
  // Three stringer boards across (along y), 145 mm wide, on the blocks.
  const double z1 = board + block;
  for (int i = 0; i < 3; ++i)
    appendCuboid(mesh, Vec3(block_x[i] - wide / 2, -W / 2, z1),
                 Vec3(block_x[i] + wide / 2, W / 2, z1 + board));
  // Top deck: five boards along x — 145, 100, 145, 100, 145 mm with equal gaps.
  const double gap = (W - 3 * wide - 2 * narrow) / 4;
  const double top_w[5] = {wide, narrow, wide, narrow, wide};
  double y = -W / 2;
  const double z2 = z1 + board;
  for (int i = 0; i < 5; ++i) {
    appendCuboid(mesh, Vec3(-L / 2, y, z2), Vec3(L / 2, y + top_w[i], z2 + board));
    y += top_w[i] + gap;
  }
  return mesh;
}

TriangleMesh makeOpenBox(const OpenBoxSpec& s) {
  const double hx = s.length / 2, hy = s.width / 2, H = s.height;
  // The outline, counter-clockwise seen from +z; the corner at (+x, +y) is cut at 45°.
  std::vector<Vec2> outer = {Vec2(-hx, -hy), Vec2(hx, -hy)};
  if (s.chamfer > 0) {
    outer.emplace_back(hx, hy - s.chamfer);
    outer.emplace_back(hx - s.chamfer, hy);
  } else {
    outer.emplace_back(hx, hy);
  }
  outer.emplace_back(-hx, hy);
  const std::vector<Vec2> inner = offsetInwards(outer, s.wall);
  const std::size_t n = outer.size();
  const std::size_t handle_edge = n - 1;  // the edge (-hx, hy) -> (-hx, -hy): the -x wall

  TriangleMesh mesh;
  // Bottom and inner floor: convex fans.
  for (std::size_t k = 1; k + 1 < n; ++k) {
    appendTriangle(mesh, at(outer[0], 0), at(outer[k], 0), at(outer[k + 1], 0), -Vec3::UnitZ());
    appendTriangle(mesh, at(inner[0], s.floor), at(inner[k], s.floor), at(inner[k + 1], s.floor),
                   Vec3::UnitZ());
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t k1 = (k + 1) % n;
    const Vec2 d = (outer[k1] - outer[k]).normalized();
    const Vec3 out_normal(d.y(), -d.x(), 0);  // outward normal of a CCW outline
    // Rim: the trapezoid between the outer and inner edge.
    appendQuad(mesh, at(outer[k], H), at(outer[k1], H), at(inner[k1], H), at(inner[k], H),
               Vec3::UnitZ());
    const bool handle = k == handle_edge && s.handle_width > 0;
    if (!handle) {
      appendWallFace(mesh, outer[k], outer[k1], 0, H, out_normal, nullptr);
      appendWallFace(mesh, inner[k], inner[k1], s.floor, H, -out_normal, nullptr);
      continue;
    }
    // The cut-out, centred on the wall; its corners on the outer and inner face.
    const double h1 = H - s.handle_top_below_rim, h0 = h1 - s.handle_height;
    const Vec2 mid_o = (outer[k] + outer[k1]) / 2, mid_i = (inner[k] + inner[k1]) / 2;
    const double uo = (mid_o - outer[k]).norm(), ui = (mid_i - inner[k]).norm();
    const double w = s.handle_width / 2;
    const double hole_o[4] = {uo - w, uo + w, h0, h1};
    const double hole_i[4] = {ui - w, ui + w, h0, h1};
    appendWallFace(mesh, outer[k], outer[k1], 0, H, out_normal, hole_o);
    appendWallFace(mesh, inner[k], inner[k1], s.floor, H, -out_normal, hole_i);
    const Vec2 a_o = mid_o - d * w, b_o = mid_o + d * w, a_i = mid_i - d * w, b_i = mid_i + d * w;
    // The tunnel through the wall; its faces look into the hole.
    appendQuad(mesh, at(a_o, h0), at(b_o, h0), at(b_i, h0), at(a_i, h0), Vec3::UnitZ());
    appendQuad(mesh, at(a_o, h1), at(b_o, h1), at(b_i, h1), at(a_i, h1), -Vec3::UnitZ());
    appendQuad(mesh, at(a_o, h0), at(a_i, h0), at(a_i, h1), at(a_o, h1), Vec3(d.x(), d.y(), 0));
    appendQuad(mesh, at(b_o, h0), at(b_i, h0), at(b_i, h1), at(b_o, h1), -Vec3(d.x(), d.y(), 0));
  }
  return mesh;
}

namespace {
/// A welding table: top plate, four legs, two clamps and a part (a tube tee of square sections)
/// on it, centred at (x, y) on the floor.
void appendWeldingTable(TriangleMesh& mesh, double x, double y) {
  constexpr double L = 1.2, W = 0.8, H = 0.85, top = 0.025, leg = 0.08;
  appendCuboid(mesh, Vec3(x - L / 2, y - W / 2, H - top), Vec3(x + L / 2, y + W / 2, H));
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0}) {
      const double cx = x + sx * (L / 2 - 0.1), cy = y + sy * (W / 2 - 0.1);
      appendCuboid(mesh, Vec3(cx - leg / 2, cy - leg / 2, 0),
                   Vec3(cx + leg / 2, cy + leg / 2, H - top));
    }
  // The part: a 60 mm square tube along x with a branch along y, on two 40 mm blocks.
  for (const double bx : {-0.3, 0.3})
    appendCuboid(mesh, Vec3(x + bx - 0.03, y - 0.05, H), Vec3(x + bx + 0.03, y + 0.05, H + 0.04));
  appendCuboid(mesh, Vec3(x - 0.45, y - 0.03, H + 0.04), Vec3(x + 0.45, y + 0.03, H + 0.10));
  appendCuboid(mesh, Vec3(x - 0.03, y + 0.03, H + 0.04), Vec3(x + 0.03, y + 0.33, H + 0.10));
  // Two toggle clamps: a foot and an arm reaching over the tube.
  for (const double cx : {-0.3, 0.3}) {
    appendCuboid(mesh, Vec3(x + cx - 0.04, y - 0.20, H), Vec3(x + cx + 0.04, y - 0.12, H + 0.14));
    appendCuboid(mesh, Vec3(x + cx - 0.015, y - 0.20, H + 0.14),
                 Vec3(x + cx + 0.015, y + 0.0, H + 0.16));
  }
}
}  // namespace

WeldingCell makeWeldingCell() {
  WeldingCell cell;
  appendQuad(cell.floor, Vec3(-3, -2, 0), Vec3(3, -2, 0), Vec3(3, 2, 0), Vec3(-3, 2, 0),
             Vec3::UnitZ());
  // Fence: posts every 1.5 m (1 m on the short sides), 10 mm panels from 0.15 m to 2.0 m between
  // them, a door gap in the -y side between x = -0.6 and 0.6 m.
  constexpr double post = 0.06, fx = 2.95, fy = 1.95, panel = 0.01, low = 0.15, high = 2.0;
  const auto postAt = [&](double x, double y) {
    appendCuboid(cell.fence, Vec3(x - post / 2, y - post / 2, 0),
                 Vec3(x + post / 2, y + post / 2, high));
  };
  for (double x = -fx; x <= fx + 1e-9; x += 1.475) {
    postAt(x, -fy);
    postAt(x, fy);
  }
  for (double y = -fy + 0.975; y < fy - 1e-9; y += 0.975) {
    postAt(-fx, y);
    postAt(fx, y);
  }
  for (const double y : {-fy, fy}) {
    if (y > 0) {
      appendCuboid(cell.fence, Vec3(-fx, y - panel / 2, low), Vec3(fx, y + panel / 2, high));
    } else {
      appendCuboid(cell.fence, Vec3(-fx, y - panel / 2, low), Vec3(-0.6, y + panel / 2, high));
      appendCuboid(cell.fence, Vec3(0.6, y - panel / 2, low), Vec3(fx, y + panel / 2, high));
      postAt(-0.6, y);
      postAt(0.6, y);
    }
  }
  for (const double x : {-fx, fx})
    appendCuboid(cell.fence, Vec3(x - panel / 2, -fy, low), Vec3(x + panel / 2, fy, high));
  // Robot: pedestal 0.6 x 0.6 x 0.5 m, a 0.4 m base, a column, an upper arm reaching over +x.
  appendCuboid(cell.pedestal, Vec3(-0.3, -0.3, 0), Vec3(0.3, 0.3, 0.5));
  appendCuboid(cell.pedestal, Vec3(-0.2, -0.2, 0.5), Vec3(0.2, 0.2, 0.75));
  appendCuboid(cell.pedestal, Vec3(-0.1, -0.12, 0.75), Vec3(0.1, 0.12, 1.45));
  appendCuboid(cell.pedestal, Vec3(-0.1, -0.09, 1.35), Vec3(0.75, 0.09, 1.5));
  appendCuboid(cell.pedestal, Vec3(0.7, -0.06, 1.05), Vec3(0.8, 0.06, 1.5));
  // Two welding tables, left and right of the robot, towards +y.
  appendWeldingTable(cell.fixtures, -1.7, 0.9);
  appendWeldingTable(cell.fixtures, 1.7, 0.9);
  // Conveyor: two side rails, the belt, legs every metre, rollers under the belt, three boxes.
  constexpr double cy = -1.45, cw = 0.5, ch = 0.8, x0 = -2.5, x1 = 2.5;
  for (const double s : {-1.0, 1.0})
    appendCuboid(cell.conveyor, Vec3(x0, cy + s * cw / 2 - 0.02, ch - 0.12),
                 Vec3(x1, cy + s * cw / 2 + 0.02, ch + 0.03));
  appendCuboid(cell.conveyor, Vec3(x0, cy - cw / 2, ch - 0.01), Vec3(x1, cy + cw / 2, ch));
  for (double x = x0 + 0.05; x < x1; x += 1.0)
    for (const double s : {-1.0, 1.0})
      appendCuboid(cell.conveyor, Vec3(x - 0.03, cy + s * (cw / 2 - 0.03) - 0.03, 0),
                   Vec3(x + 0.03, cy + s * (cw / 2 - 0.03) + 0.03, ch - 0.12));
  for (double x = x0 + 0.1; x < x1; x += 0.25)
    appendCuboid(cell.conveyor, Vec3(x - 0.02, cy - cw / 2, ch - 0.06),
                 Vec3(x + 0.02, cy + cw / 2, ch - 0.02));
  const double boxes[3][2] = {{-1.6, 0.4}, {0.2, 0.3}, {1.5, 0.35}};
  for (const auto& b : boxes)
    appendCuboid(cell.conveyor, Vec3(b[0] - b[1] / 2, cy - 0.15, ch),
                 Vec3(b[0] + b[1] / 2, cy + 0.15, ch + 0.25));
  return cell;
}

}  // namespace cellmap::sim
