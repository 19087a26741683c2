// The only translation unit that includes OpenVDB: its headers are heavy.
#include "mcrsim/anatomy/polygonise.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <mutex>
#include <span>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "mcrsim/core/parallel_for.hpp"

namespace mcrsim::anatomy {
namespace {

// Half width of the sampled band, in voxels: volumeToMesh needs the sign change and one voxel of
// values on each side; three is OpenVDB's usual narrow band.
constexpr double kBandVoxels = 3.0;
constexpr int kBlock = 8;  // voxels per block edge, one OpenVDB leaf node
constexpr int kHalf = kBlock / 2;

void initialise_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

int floor_to_block(double index) { return static_cast<int>(std::floor(index / kBlock)) * kBlock; }

// The sampled values between voxel centres: trilinear, its gradient that of the interpolant. Each sample reads
// through an accessor of its own, so that threads may sample one field together; an unregistered one, since the
// tree never changes once built (a registered accessor enters and leaves the tree's locked table each time).
class GridField final : public WallField {
 public:
  GridField(openvdb::FloatGrid::ConstPtr grid, double voxel, double band)
      : grid_(std::move(grid)), h_(voxel), band_(band) {}

  bool sample(const Eigen::Vector3d& p, double& value, Eigen::Vector3d& gradient) const override {
    const Eigen::Vector3d u = p / h_;
    const Eigen::Vector3d base = u.array().floor();
    const Eigen::Vector3d f = u - base;
    if (!base.allFinite() || base.cwiseAbs().maxCoeff() > 1e9) return false;
    const openvdb::Coord origin(static_cast<int>(base.x()), static_cast<int>(base.y()), static_cast<int>(base.z()));
    const auto accessor = grid_->getConstUnsafeAccessor();
    double c[2][2][2];
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        for (int k = 0; k < 2; ++k) {
          float v = 0.0F;
          // Outside the band the background is no distance.
          if (!accessor.probeValue(origin.offsetBy(i, j, k), v)) return false;
          c[i][j][k] = v;
        }
      }
    }
    const double x = f.x(), y = f.y(), z = f.z();
    const auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
    double e[2][2], g[2];  // along z, then y
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) e[i][j] = lerp(c[i][j][0], c[i][j][1], z);
      g[i] = lerp(e[i][0], e[i][1], y);
    }
    value = lerp(g[0], g[1], x);
    const double dx = g[1] - g[0];
    const double dy = lerp(e[0][1] - e[0][0], e[1][1] - e[1][0], x);
    double dz_edges[2][2];
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) dz_edges[i][j] = c[i][j][1] - c[i][j][0];
    }
    const double dz = lerp(lerp(dz_edges[0][0], dz_edges[0][1], y), lerp(dz_edges[1][0], dz_edges[1][1], y), x);
    gradient = Eigen::Vector3d(dx, dy, dz) / h_;
    return true;
  }
  double band() const override { return band_; }

 private:
  openvdb::FloatGrid::ConstPtr grid_;
  double h_;
  double band_;
};

// A voxel of the band: its index, value and tag.
struct BandVoxel {
  openvdb::Coord ijk;
  float value;
  int tag;
};
using BandSlabs = std::vector<std::vector<BandVoxel>>;  // the voxels of each slab of blocks along x, in order

// The narrow band |value| < band of `value` (a distance, or a bound of one growing by at most `slope` per metre),
// sampled on voxels (i, j, k) * h within `bounds`, block by block: a block whose centre lies farther from the wall
// than its half diagonal times the slope plus the band holds no band voxel. A value of NaN leaves its voxel out;
// `value(p, limit)` may return infinity for a point farther than `limit` from every wall. The slabs of blocks along
// x are sampled in parallel and returned slab by slab, in order: the result does not depend on the threads.
BandSlabs sample_band(const TaggedDistance& value, const Eigen::AlignedBox3d& bounds, double h, double band,
                      double slope) {
  std::array<int, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[static_cast<std::size_t>(a)] = floor_to_block((bounds.min()[a] - 2.0 * band) / h);
    hi[static_cast<std::size_t>(a)] = floor_to_block((bounds.max()[a] + 2.0 * band) / h) + kBlock;
  }
  const auto tiny = static_cast<float>(1e-4 * h);
  const double half_diagonal = std::sqrt(3.0) * 0.5 * kBlock * h;
  const double block_limit = slope * half_diagonal + band, octant_limit = 0.5 * slope * half_diagonal + band;
  const auto slabs = static_cast<std::size_t>((hi[0] - lo[0]) / kBlock);
  std::vector<std::vector<BandVoxel>> sampled(slabs);
  const auto sample_slab = [&](std::size_t slab) {
    const int bi = lo[0] + static_cast<int>(slab) * kBlock;
    std::vector<BandVoxel>& out = sampled[slab];
    int tag = -1;
    for (int bj = lo[1]; bj < hi[1]; bj += kBlock) {
      for (int bk = lo[2]; bk < hi[2]; bk += kBlock) {
        const Eigen::Vector3d centre =
            (Eigen::Vector3d(bi, bj, bk) + Eigen::Vector3d::Constant(0.5 * (kBlock - 1))) * h;
        if (std::abs(value(centre, block_limit, tag)) > block_limit) continue;
        // The same test on the eight octants of the block skips most of the voxels the wall misses.
        for (int oct = 0; oct < 8; ++oct) {
          const int oi = bi + (oct & 1) * kHalf, oj = bj + ((oct >> 1) & 1) * kHalf, ok = bk + ((oct >> 2) & 1) * kHalf;
          const Eigen::Vector3d c = (Eigen::Vector3d(oi, oj, ok) + Eigen::Vector3d::Constant(0.5 * (kHalf - 1))) * h;
          if (std::abs(value(c, octant_limit, tag)) > octant_limit) continue;
          for (int i = oi; i < oi + kHalf; ++i) {
            for (int j = oj; j < oj + kHalf; ++j) {
              for (int k = ok; k < ok + kHalf; ++k) {
                float d = static_cast<float>(value(Eigen::Vector3d(i, j, k) * h, band, tag));
                if (!(std::abs(d) < band)) continue;
                // A value of exactly zero puts the wall on a voxel, where the mesher would emit coincident
                // vertices (zero-area triangles); moving it by 1e-4 voxel avoids that.
                if (std::abs(d) < tiny) d = tiny;
                out.push_back({openvdb::Coord(i, j, k), d, tag});
              }
            }
          }
        }
      }
    }
  };
  parallel_for(slabs, static_cast<int>(std::max(1U, std::thread::hardware_concurrency())), sample_slab);
  return sampled;
}

bool no_voxel(const BandSlabs& slabs) {
  return std::all_of(slabs.begin(), slabs.end(), [](const std::vector<BandVoxel>& s) { return s.empty(); });
}

// One member of the band's voxels (their values or their tags) as a grid whose voxel (i, j, k) sits at (i, j, k) * h
// in metres, `background` elsewhere.
template <class Grid, class Member>
typename Grid::Ptr band_grid(const BandSlabs& slabs, double h, typename Grid::ValueType background,
                             Member BandVoxel::*member) {
  auto grid = Grid::create(background);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  auto accessor = grid->getAccessor();
  for (const std::vector<BandVoxel>& slab : slabs) {
    for (const BandVoxel& v : slab) accessor.setValue(v.ijk, v.*member);
  }
  return grid;
}

// A field whose voxels keep a tag each (a mesh's nearest triangle): a sample takes the tags of the eight voxels
// around the point and leaves the value to `resolve` (the distance to the nearest of those triangles, exact).
class TaggedField final : public WallField {
 public:
  TaggedField(openvdb::Int32Grid::ConstPtr grid, double voxel, double band, ResolveSample resolve)
      : grid_(std::move(grid)), h_(voxel), band_(band), resolve_(std::move(resolve)) {}

  bool sample(const Eigen::Vector3d& p, double& value, Eigen::Vector3d& gradient) const override {
    const Eigen::Vector3d base = (p / h_).array().floor();
    if (!base.allFinite() || base.cwiseAbs().maxCoeff() > 1e9) return false;
    const openvdb::Coord origin(static_cast<int>(base.x()), static_cast<int>(base.y()), static_cast<int>(base.z()));
    const auto accessor = grid_->getConstUnsafeAccessor();
    std::array<int, 8> tags{};
    std::size_t unique = 0;
    for (int corner = 0; corner < 8; ++corner) {
      int tag = 0;
      // Outside the band (or beyond an open end) the background is no wall.
      if (!accessor.probeValue(origin.offsetBy(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1), tag)) return false;
      if (std::find(tags.begin(), tags.begin() + static_cast<std::ptrdiff_t>(unique), tag) ==
          tags.begin() + static_cast<std::ptrdiff_t>(unique)) {
        tags[unique++] = tag;
      }
    }
    return resolve_(p, std::span<const int>(tags.data(), unique), value, gradient);
  }
  double band() const override { return band_; }

 private:
  openvdb::Int32Grid::ConstPtr grid_;
  double h_;
  double band_;
  ResolveSample resolve_;
};

// The sampled band of a field kept for probes: a voxel beyond the band asked for, so that every point within it
// has its eight voxels (and never less than the mesher's band).
double sampled_band(double h, double field_band) {
  return std::max(kBandVoxels * h, field_band > 0.0 ? field_band + 2.0 * h : 0.0);
}

}  // namespace

TriangleMesh polygonise(const Implicit& shape, const PolygoniseOptions& options) {
  PolygoniseOptions mesh_only = options;
  mesh_only.field_band = 0.0;
  return polygonise_wall(shape, mesh_only).mesh;
}

std::shared_ptr<const WallField> sample_wall_field(const TaggedDistance& distance, ResolveSample resolve,
                                                   const Eigen::AlignedBox3d& bounds, double voxel, double band) {
  if (!(voxel > 0.0)) throw std::invalid_argument("sample_wall_field: voxel size must be positive");
  if (!(band > 0.0)) throw std::invalid_argument("sample_wall_field: the band must be positive");
  if (bounds.isEmpty()) throw std::invalid_argument("sample_wall_field: the bounds are empty");
  initialise_openvdb();
  const BandSlabs slabs = sample_band(distance, bounds, voxel, sampled_band(voxel, band), 1.0);
  if (no_voxel(slabs)) throw std::invalid_argument("sample_wall_field: no wall in the bounds");
  return std::make_shared<TaggedField>(band_grid<openvdb::Int32Grid>(slabs, voxel, -1, &BandVoxel::tag), voxel, band,
                                       std::move(resolve));
}

PolygonisedWall polygonise_wall(const Implicit& shape, const PolygoniseOptions& options) {
  const double h = options.voxel_size;
  if (!(h > 0.0)) throw std::invalid_argument("polygonise: voxel size must be positive");
  if (!(options.field_band >= 0.0)) throw std::invalid_argument("polygonise: field band must not be negative");
  const Eigen::AlignedBox3d bounds = shape.bounds();
  if (bounds.isEmpty()) throw std::invalid_argument("polygonise: the shape is empty");
  initialise_openvdb();

  // 1-2. A level-set grid whose voxel (i, j, k) sits at (i, j, k) * h in metres, sampled on the narrow band
  //      (the factor 1.5 on the slope allows for the slowly varying tube radius).
  const double band = sampled_band(h, options.field_band);
  const BandSlabs slabs =
      sample_band([&shape](const Eigen::Vector3d& p, double, int&) { return shape.value(p); }, bounds, h, band, 1.5);
  if (no_voxel(slabs)) throw std::invalid_argument("polygonise: the shape has no wall in its bounds");
  openvdb::FloatGrid::Ptr grid = band_grid<openvdb::FloatGrid>(slabs, h, static_cast<float>(band), &BandVoxel::value);
  grid->setGridClass(openvdb::GRID_LEVEL_SET);

  // 3. Inside (negative) regions away from the band get the negative background, so that the mesher
  //    sees the right side everywhere.
  openvdb::tools::signedFloodFill(grid->tree(), /*threaded=*/false);

  // 4. Extract the zero level set. Without adaptive merging (which moves curved walls by up to a voxel
  //    and slants the side walls of thin plates) the mesher returns quads only.
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, 0.0, true);

  // 5. Triangles as volumeToMesh winds them, counter-clockwise seen from the negative side (the free
  //    space); quads split along the shorter diagonal.
  PolygonisedWall wall;
  if (options.field_band > 0.0) wall.field = std::make_shared<GridField>(grid, h, options.field_band);
  TriangleMesh& mesh = wall.mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  const auto add = [&mesh](openvdb::Index a, openvdb::Index b, openvdb::Index c) {
    if (a == b || b == c || c == a) return;  // a collapsed quad corner
    mesh.triangles.emplace_back(static_cast<int>(a), static_cast<int>(b), static_cast<int>(c));
  };
  mesh.triangles.reserve(triangles.size() + 2 * quads.size());
  for (const auto& t : triangles) add(t[0], t[1], t[2]);
  for (const auto& q : quads) {
    const double d02 = (mesh.vertices[q[0]] - mesh.vertices[q[2]]).squaredNorm();
    const double d13 = (mesh.vertices[q[1]] - mesh.vertices[q[3]]).squaredNorm();
    if (d02 <= d13) {
      add(q[0], q[1], q[2]);
      add(q[0], q[2], q[3]);
    } else {
      add(q[0], q[1], q[3]);
      add(q[1], q[2], q[3]);
    }
  }

  // 6. Drop vertices that no triangle uses.
  std::vector<int> remap(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> used;
  used.reserve(mesh.vertices.size());
  for (auto& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      int& v = t[c];
      if (remap[static_cast<std::size_t>(v)] < 0) {
        remap[static_cast<std::size_t>(v)] = static_cast<int>(used.size());
        used.push_back(mesh.vertices[static_cast<std::size_t>(v)]);
      }
      v = remap[static_cast<std::size_t>(v)];
    }
  }
  mesh.vertices = std::move(used);
  return wall;
}

}  // namespace mcrsim::anatomy
