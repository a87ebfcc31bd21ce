#include "model/geom/lift.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <numbers>

#include "model/core/cylinder.h"
#include "model/core/error.h"
#include "tests/model/geom/fixtures.h"

using namespace hf;
using namespace hf::geom;

TEST_CASE("lift: landmarks on the scan get the barycentric point of their texture triangle",
          "[geom][lift]") {
  auto f = [](float x, float y) { return test::bump_z(x, y); };
  test::OrthoUV ortho;
  Mesh scan = test::height_field_mesh(f, 50, 0.7f, ortho);
  MatX2f xy = test::jittered_disc(45, 7, 3, 21);
  LiftResult r = lift_landmarks(scan, ortho.size, ortho.size, test::to_pixels(xy, ortho));
  REQUIRE(r.xyz.rows() == xy.rows());
  for (Eigen::Index i = 0; i < xy.rows(); ++i) {
    CHECK(r.status[static_cast<size_t>(i)] == LiftStatus::OnSurface);
    CHECK(r.face(i) >= 0);
    CHECK(std::abs(r.xyz(i, 0) - xy(i, 0)) < 1e-3f);
    CHECK(std::abs(r.xyz(i, 1) - xy(i, 1)) < 1e-3f);
    CHECK(std::abs(r.xyz(i, 2) - f(xy(i, 0), xy(i, 1))) < 0.02f);  // facet error of a 0.7 mm grid
  }
}

TEST_CASE("lift: a landmark in a hole is fitted from the surrounding surface and flagged",
          "[geom][lift]") {
  auto f = [](float x, float y) { return 0.004f * (x * x + 0.5f * y * y) + 0.1f * x; };
  test::OrthoUV ortho;
  auto hole = [](float x, float y) { return x * x + y * y < 64.f; };  // 8 mm radius
  Mesh scan = test::height_field_mesh(f, 40, 1.f, ortho, hole);
  MatX2f xy(3, 2);
  xy << 0.f, 0.f, 3.f, -2.f, 20.f, 5.f;
  LiftResult r = lift_landmarks(scan, ortho.size, ortho.size, test::to_pixels(xy, ortho));
  CHECK(r.status[0] == LiftStatus::InHole);
  CHECK(r.status[1] == LiftStatus::InHole);
  CHECK(r.status[2] == LiftStatus::OnSurface);
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector3f expect(xy(i, 0), xy(i, 1), f(xy(i, 0), xy(i, 1)));
    CHECK((r.xyz.row(i).transpose() - expect).norm() < 0.1f);
  }
  // Far from any surface: an error naming the landmark.
  MatX2f lost(1, 2);
  lost << 5000.f, 5000.f;
  LiftOptions tight;
  tight.max_search_px = 50;
  CHECK_THROWS_AS(lift_landmarks(scan, ortho.size, ortho.size, lost, tight), hf::Error);
}

TEST_CASE("lift: a landmark far off the scan's edge is held near the edge, not extrapolated",
          "[geom][lift]") {
  // The scan stops at x = 0 (4.27 px a mm); landmarks 0.3 mm (1.3 px) and
  // 12 mm (51 px) beyond its edge, where the surface curves up steeply.
  auto f = [](float x, float y) { return 0.05f * x * x + 0.5f * x + 0.01f * y * y; };
  test::OrthoUV ortho;
  auto cut = [](float x, float) { return x > 0.f; };
  Mesh scan = test::height_field_mesh(f, 40, 1.f, ortho, cut);
  MatX2f xy(2, 2);
  xy << 0.3f, 5.f, 12.f, 5.f;
  LiftResult r = lift_landmarks(scan, ortho.size, ortho.size, test::to_pixels(xy, ortho));
  CHECK(r.status[0] == LiftStatus::InHole);
  CHECK(r.status[1] == LiftStatus::InHole);
  // Within reach: fitted at its own pixel (the affine fit of the edge).
  CHECK(std::abs(r.xyz(0, 0) - 0.3f) < 0.05f);
  CHECK(std::abs(r.xyz(0, 1) - 5.f) < 0.05f);
  // Far off: 4 px (0.94 mm) beyond the nearest vertex, on the way to it,
  // where an affine fit at its own pixel would stand 12 mm out (the surface
  // there is 13 mm higher still).
  CHECK(r.xyz(1, 0) == Approx(4.f * 120.f / 512.f).margin(0.05f));
  CHECK(std::abs(r.xyz(1, 1) - 5.f) < 0.05f);
  CHECK(std::abs(r.xyz(1, 2) - f(r.xyz(1, 0), 5.f)) < 0.3f);
  // With the hold off, the old extrapolation.
  LiftOptions free;
  free.max_outside_px = 1e9f;
  LiftResult e = lift_landmarks(scan, ortho.size, ortho.size, test::to_pixels(xy, ortho), free);
  CHECK(e.xyz(1, 0) == Approx(12.f).margin(0.05f));
}

namespace {

// A grid patch of the surface at distance r(angle, y) from a cylinder's
// axis, angles a0..a1 (radians), y in [y0, y1], UVs the cylinder's
// projection; `drop` leaves out the grid vertices it holds (a hole).
Mesh cylinder_patch(const Cylinder& cyl, float a0, float a1, float y0, float y1, int n,
                    const std::function<float(float, float)>& r,
                    const std::function<bool(float, float)>& drop = nullptr) {
  Mesh m;
  std::vector<int> id(static_cast<std::size_t>(n * n), -1);
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float a = a0 + (a1 - a0) * static_cast<float>(j) / static_cast<float>(n - 1);
      const float y = y0 + (y1 - y0) * static_cast<float>(i) / static_cast<float>(n - 1);
      if (drop && drop(a, y)) continue;
      id[static_cast<std::size_t>(i * n + j)] = static_cast<int>(v.size());
      v.emplace_back(cyl.cx + r(a, y) * std::sin(a), y, cyl.cz + r(a, y) * std::cos(a));
    }
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.UV.resize(m.V.rows(), 2);
  for (std::size_t k = 0; k < v.size(); ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    m.V.row(e) = v[k].transpose();
    m.UV.row(e) = cyl.uv(v[k]).transpose();
  }
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = id[static_cast<std::size_t>(i * n + j)],
                b = id[static_cast<std::size_t>(i * n + j + 1)],
                c = id[static_cast<std::size_t>((i + 1) * n + j)],
                d = id[static_cast<std::size_t>((i + 1) * n + j + 1)];
      if (a >= 0 && b >= 0 && d >= 0) f.emplace_back(a, b, d);
      if (a >= 0 && d >= 0 && c >= 0) f.emplace_back(a, d, c);
    }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k)
    m.F.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  m.FUV = m.F;
  return m;
}

}  // namespace

TEST_CASE(
    "lift: in a hole of a cylindrical texture, the outer layer of the scan, not what lies behind",
    "[geom][lift]") {
  // A cheek 60 mm from the axis (rising to 66 mm across the patch) with a
  // hole 12 degrees wide and 12 mm tall, and behind it, 8 mm from the axis,
  // the inside of a mouth: near the axis it spans every angle of the hole's
  // texels, so its vertices lie among the hole's nearest in the texture.
  // It covers the hole's upper half; the landmarks lie below it, in the
  // hole of both.
  const Cylinder cyl{0.f, 0.f, -60.f, 60.f};
  const int W = 512;
  const float deg = std::numbers::pi_v<float> / 180.f;
  auto cheek_r = [&](float a, float y) { return 60.f + 6.f * a / (30 * deg) + 0.02f * y; };
  auto in_hole = [&](float a, float y) { return std::abs(a) < 6 * deg && std::abs(y) < 6.f; };
  const Mesh cheek = cylinder_patch(cyl, -30 * deg, 30 * deg, -30.f, 30.f, 61, cheek_r, in_hole);
  const Mesh mouth =
      cylinder_patch(cyl, -60 * deg, 60 * deg, 2.5f, 9.f, 25, [](float, float) { return 8.f; });
  Mesh scan;
  scan.V.resize(cheek.V.rows() + mouth.V.rows(), 3);
  scan.V << cheek.V, mouth.V;
  scan.UV.resize(scan.V.rows(), 2);
  scan.UV << cheek.UV, mouth.UV;
  scan.F.resize(cheek.F.rows() + mouth.F.rows(), 3);
  scan.F << cheek.F, (mouth.F.array() + static_cast<int>(cheek.V.rows())).matrix();
  scan.FUV = scan.F;
  // Landmarks in the hole: the hole's centre and two points off it.
  MatX2f px(3, 2);
  const std::vector<Eigen::Vector2f> ay{{0.f, 0.f}, {3 * deg, 2.f}, {-4 * deg, 0.5f}};
  for (Eigen::Index i = 0; i < 3; ++i) {
    const float a = ay[static_cast<std::size_t>(i)].x(), y = ay[static_cast<std::size_t>(i)].y();
    const Eigen::Vector3f p(cyl.cx + 10.f * std::sin(a), y, cyl.cz + 10.f * std::cos(a));
    px.row(i) = cyl.pixel(p, W, W).transpose();
  }
  // Its own piece: left out of the fit.
  const LiftResult apart = lift_landmarks(scan, W, W, px);
  // Joined to the cheek by one triangle at the patch's corner (one piece, as
  // an eye's socket is with the lids): in the fit, as before.
  Mesh joined = scan;
  joined.F.conservativeResize(joined.F.rows() + 1, 3);
  joined.F.row(joined.F.rows() - 1) << 0, static_cast<int>(cheek.V.rows()),
      static_cast<int>(cheek.V.rows()) + 1;
  joined.FUV = joined.F;
  const LiftResult one = lift_landmarks(joined, W, W, px);
  for (Eigen::Index i = 0; i < 3; ++i) {
    const float a = ay[static_cast<std::size_t>(i)].x(), y = ay[static_cast<std::size_t>(i)].y();
    const Eigen::Vector3f truth = cyl.point(px.row(i).transpose(), W, W, cheek_r(a, y));
    const float err = (apart.xyz.row(i).transpose() - truth).norm();
    const float mixed = (one.xyz.row(i).transpose() - truth).norm();
    INFO("landmark " << i << ": " << err << " mm off, " << mixed << " with the pieces joined");
    CHECK(apart.status[static_cast<std::size_t>(i)] == LiftStatus::InHole);
    CHECK(err < 0.5f);
    CHECK(mixed > 5.f);
  }
}

TEST_CASE("lift: triangles across the cylindrical seam are not matched", "[geom][lift]") {
  Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, -1, 1, 0, -1, 0, 1, -1;
  m.UV.resize(3, 2);
  m.UV << 0.98f, 0.5f, 0.02f, 0.5f, 0.98f, 0.6f;  // wraps from u = 0.98 to u = 0.02
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  m.FUV = m.F;
  UvTriangleIndex index(m, 100, 100);
  CHECK(index.locate({50.f, 47.f}).face == -1);
  Mesh no_uv = m;
  no_uv.UV.resize(0, 2);
  CHECK_THROWS_AS(UvTriangleIndex(no_uv, 100, 100), hf::Error);
}

TEST_CASE("lift: lost landmarks are placed by their neighbours' affine motion", "[geom][lift]") {
  MatX2f mean = test::jittered_disc(50, 10, 2, 5).array() + 200.f;
  Eigen::Matrix2f A;
  A << 1.1f, 0.05f, -0.08f, 0.95f;
  Eigen::Vector2f t(7.f, -4.f);
  MatX2f px(mean.rows(), 2);
  for (Eigen::Index i = 0; i < mean.rows(); ++i)
    px.row(i) = (A * mean.row(i).transpose() + t).transpose();
  ValidMask valid = ValidMask::Constant(mean.rows(), true);
  MatX2f damaged = px;
  for (Eigen::Index i : {3, 10, 17}) valid(i) = false, damaged.row(i) << -1.f, -1.f;
  MatX2f done = complete_landmarks(damaged, valid, mean);
  CHECK((done - px).cwiseAbs().maxCoeff() < 1e-2f);
}

TEST_CASE("lift: filled landmarks that turn lifted triangles over are moved back", "[geom][lift]") {
  test::OrthoUV ortho;
  const auto f = [](float x, float y) { return test::sphere_z(x, y); };
  const Mesh scan = test::height_field_mesh(f, 58.f, 2.f, ortho);
  const MatX2f truth = test::to_pixels(test::jittered_disc(40, 10, 2, 5), ortho);
  const CoarseTopology topo = triangulate_mean_shape(truth);
  REQUIRE(topo.num_triangles() > 20);
  const UvTriangleIndex index(scan, ortho.size, ortho.size);
  // The landmark nearest the centre thrown across its neighbours.
  Eigen::Index mid = 0;
  const Eigen::RowVector2f centre = truth.colwise().mean();
  for (Eigen::Index i = 0; i < truth.rows(); ++i)
    if ((truth.row(i) - centre).norm() < (truth.row(mid) - centre).norm()) mid = i;
  MatX2f px = truth;
  px.row(mid) += Eigen::RowVector2f(70.f, 50.f);
  std::vector<char> movable(static_cast<std::size_t>(px.rows()), 0);
  MatX2f fixed = px;
  CHECK(unfold_lifted_frame(index, scan, fixed, topo, movable) > 0);  // matched: left, reported
  CHECK(fixed == px);
  movable[static_cast<std::size_t>(mid)] = 1;  // filled in this frame: moved back
  CHECK(unfold_lifted_frame(index, scan, px, topo, movable) == 0);
  CHECK((px.row(mid) - truth.row(mid)).norm() < 0.05f);  // the frame is the mean itself
  for (Eigen::Index i = 0; i < px.rows(); ++i)
    if (i != mid) CHECK(px.row(i) == truth.row(i));
  MatX2f same = truth;  // nothing turned: nothing moves
  std::fill(movable.begin(), movable.end(), 1);
  CHECK(unfold_lifted_frame(index, scan, same, topo, movable) == 0);
  CHECK(same == truth);
  // A fill carried 250 px off the scan (no surface within the lift's 200 px):
  // no configuration that leaves it there counts, and it is moved back
  // instead of the frame failing (a proposal carried across the back of a
  // turned head did so, seed 7801 at 1024²).
  MatX2f off = truth;
  off(mid, 0) = static_cast<float>(ortho.size) + 250.f;
  std::fill(movable.begin(), movable.end(), 0);
  movable[static_cast<std::size_t>(mid)] = 1;
  CHECK_THROWS_AS(lift_landmarks(index, scan, off), hf::Error);
  CHECK(unfold_lifted_frame(index, scan, off, topo, movable) == 0);
  CHECK((off.row(mid) - truth.row(mid)).norm() < 0.05f);
}

TEST_CASE("lift: a filled corner on another sheet of the capture is pulled inward",
          "[geom][lift]") {
  // A capture whose texture holds, beside the face's edge, another part of
  // the body (the neck below a dropped jaw): texels right of x_cut lift onto a
  // sheet behind the face that runs back inward. The landmark farthest right,
  // a fill, lies there: its lifted triangles turn over. The frame is the mean
  // shape, so its ring's prediction and the matched landmarks' put it back
  // where it is; only moving it toward its ring's centre takes it back onto
  // the face.
  // Landmarks on the nudged grid, and one more, h, 8 mm right of the grid's
  // rightmost; the other sheet starts halfway.
  test::OrthoUV ortho;
  std::vector<Eigen::Vector2f> pts = test::nudged_grid();
  const Eigen::Index h = static_cast<Eigen::Index>(pts.size());
  pts.emplace_back(48.f, 1.f);
  MatX2f xy(static_cast<Eigen::Index>(pts.size()), 2);
  for (std::size_t i = 0; i < pts.size(); ++i)
    xy.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  const float x_cut = 44.f;
  const auto sphere = [](float x, float y) { return test::sphere_z(x, y); };
  const Mesh face =
      test::height_field_mesh(sphere, 58.f, 1.f, ortho, [&](float x, float) { return x > x_cut; });
  Mesh neck =
      test::height_field_mesh(sphere, 58.f, 1.f, ortho, [&](float x, float) { return x <= x_cut; });
  for (Eigen::Index v = 0; v < neck.V.rows(); ++v) {
    const float x = neck.V(v, 0), y = neck.V(v, 1);
    const float back = x_cut - 15.f - 3.f * std::max(0.f, x - x_cut);
    neck.V.row(v) << back, y, test::sphere_z(back, y) - 5.f;
  }
  Mesh scan;
  scan.V.resize(face.V.rows() + neck.V.rows(), 3);
  scan.V << face.V, neck.V;
  scan.UV.resize(face.UV.rows() + neck.UV.rows(), 2);
  scan.UV << face.UV, neck.UV;
  scan.F.resize(face.F.rows() + neck.F.rows(), 3);
  scan.F << face.F, (neck.F.array() + static_cast<int>(face.V.rows())).matrix();
  scan.FUV = scan.F;
  const MatX2f truth = test::to_pixels(xy, ortho);
  const CoarseTopology topo = triangulate_mean_shape(truth);
  const UvTriangleIndex index(scan, ortho.size, ortho.size);
  std::vector<char> movable(static_cast<std::size_t>(truth.rows()), 0);
  movable[static_cast<std::size_t>(h)] = 1;
  MatX2f still = truth, px = truth;
  const int before = unfold_lifted_frame(index, scan, still, topo, movable, 0.2f, 0);
  const int left = unfold_lifted_frame(index, scan, px, topo, movable);
  INFO("turned before " << before << ", after " << left << "; moved "
                        << (px.row(h) - truth.row(h)).norm() << " px");
  CHECK(before > 0);
  CHECK(left == 0);
  CHECK(px(h, 0) < ortho.pixel(x_cut, 0.f).x());  // back on the face
  for (Eigen::Index i = 0; i < px.rows(); ++i)
    if (i != h) CHECK(px.row(i) == truth.row(i));
}

TEST_CASE("lift: a fill its lift turns over on the face moves in 3D with the skin around it",
          "[geom][lift]") {
  // The nudged grid of landmarks on a sphere cap: the reference frame. The frame is the same turned
  // by 25 degrees and moved (the head turned), but for the fill nearest the centre, which its lift
  // put 30 mm to the side, across its ring (the outer layer a hidden fill is lifted through): its
  // triangles turn over on the face.
  test::OrthoUV ortho;
  const std::vector<Eigen::Vector2f> pts = test::nudged_grid();
  const Eigen::Index L = static_cast<Eigen::Index>(pts.size());
  MatX2f xy(L, 2);
  MatX3f reference(L, 3);
  Eigen::Index mid = 0;
  for (Eigen::Index i = 0; i < L; ++i) {
    const Eigen::Vector2f& p = pts[static_cast<std::size_t>(i)];
    xy.row(i) = p.transpose();
    reference.row(i) << p.x(), p.y(), test::sphere_z(p.x(), p.y());
    if (p.norm() < pts[static_cast<std::size_t>(mid)].norm()) mid = i;
  }
  const CoarseTopology topo = triangulate_mean_shape(test::to_pixels(xy, ortho));
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(0.44f, Eigen::Vector3f(0.3f, 1.f, 0.2f).normalized()).toRotationMatrix();
  const Eigen::RowVector3f t(5.f, -3.f, 10.f);
  const MatX3f moved = (reference * R.transpose()).rowwise() + t;
  MatX3f lifted = moved;
  lifted.row(mid) += (R * Eigen::Vector3f(25.f, 18.f, 0.f)).transpose();
  std::vector<char> bad;
  REQUIRE(turned_on_face(topo, moved, kTurnedCos, bad) == 0);
  const int before = turned_on_face(topo, lifted, kTurnedCos, bad);
  REQUIRE(before > 0);

  // Matched: nothing moves, the triangles are reported.
  std::vector<char> movable(static_cast<std::size_t>(L), 0);
  MatX3f xyz = lifted;
  CHECK(unturn_in_3d(xyz, topo, movable, reference) == before);
  CHECK(xyz == lifted);
  // Filled in this frame: the rigid motion of its neighbours puts it back.
  movable[static_cast<std::size_t>(mid)] = 1;
  CHECK(unturn_in_3d(xyz, topo, movable, reference) == 0);
  CHECK((xyz.row(mid) - moved.row(mid)).norm() < 1e-3f);
  for (Eigen::Index i = 0; i < L; ++i)
    if (i != mid) CHECK(xyz.row(i) == lifted.row(i));
  // Without a reference frame, its ring's centre: on the face again, 2.7 mm
  // from its place (the nudged ring is not centred on it).
  xyz = lifted;
  CHECK(unturn_in_3d(xyz, topo, movable, MatX3f()) == 0);
  CHECK((xyz.row(mid) - moved.row(mid)).norm() < 3.5f);
  // Nothing turned: nothing moves, even where everything may.
  std::fill(movable.begin(), movable.end(), 1);
  xyz = moved;
  CHECK(unturn_in_3d(xyz, topo, movable, reference) == 0);
  CHECK(xyz == moved);
  CHECK_THROWS_AS(unturn_in_3d(xyz, topo, std::vector<char>(3, 1), reference), hf::Error);
}
