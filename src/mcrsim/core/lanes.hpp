#pragma once
// Four-lane vectors of doubles for the hot 3x3 and 6x6 kernels (GCC/Clang vector extensions): one AVX2 register
// in the x86-64-v3 clone of an MCRSIM_KERNEL, two SSE2 registers in the baseline. Eigen's fixed-size products of
// these shapes stay two lanes wide and spend much of their time moving scalars; here a 3-vector is one register
// (its fourth lane zero) and a 3x3 matrix three, its columns. The baseline clone (x86-64 without AVX2, before
// about 2013-2015) keeps them as register pairs but spills heavily: it runs the rod bench at half its speed with
// Eigen's products (docs/validation.md).
//
// Every function that takes or returns these vectors by value must be inlined into its kernel
// (MCRSIM_ALWAYS_INLINE, which the compiler enforces), lambdas included: the baseline and the AVX2 clone pass
// them differently, and a call between the two would read the wrong registers and memory. GCC's -Wpsabi note
// about that ABI difference is off for the rod library only, the one that includes this header
// (src/mcrsim/rod/CMakeLists.txt): GCC reports it while generating code, where a diagnostic pragma in the header
// has no effect.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstring>

#define MCRSIM_ALWAYS_INLINE [[gnu::always_inline]] inline

namespace mcrsim::lanes {

// Aligned as double: they may live anywhere a double may (in std::vector, in Eigen's storage); the loads and
// stores are then the unaligned forms, which cost the same on aligned data.
using Lanes4 = double __attribute__((vector_size(32), aligned(8)));
using Lanes2 = double __attribute__((vector_size(16), aligned(8)));

MCRSIM_ALWAYS_INLINE Lanes4 load3(const Eigen::Vector3d& v) { return Lanes4{v.x(), v.y(), v.z(), 0.0}; }

MCRSIM_ALWAYS_INLINE double dot(const Lanes4& a, const Lanes4& b) {
  const Lanes4 p = a * b;
  return p[0] + p[1] + p[2];
}
MCRSIM_ALWAYS_INLINE Lanes4 cross(const Lanes4& a, const Lanes4& b) {
  const Lanes4 a_yzx = __builtin_shufflevector(a, a, 1, 2, 0, 3);
  const Lanes4 b_yzx = __builtin_shufflevector(b, b, 1, 2, 0, 3);
  const Lanes4 c = a * b_yzx - a_yzx * b;  // the cross product, its components rotated by one
  return __builtin_shufflevector(c, c, 1, 2, 0, 3);
}

// |x| and the larger of x and y, lane by lane (a NaN lane of x is passed over by larger()).
MCRSIM_ALWAYS_INLINE Lanes4 magnitude(const Lanes4& x) { return x < 0.0 ? -x : x; }
MCRSIM_ALWAYS_INLINE Lanes4 larger(const Lanes4& x, const Lanes4& y) { return x > y ? x : y; }

// A 6-vector (or a column of a 6x6 matrix) in two registers: rows 0-3 and rows 4-5. Loaded and stored whole, so
// that a load after a store of the same column is served from the store.
struct Lanes6 {
  Lanes4 head;
  Lanes2 tail;
};
MCRSIM_ALWAYS_INLINE Lanes6 load(const double* v) {
  Lanes6 r;
  std::memcpy(&r.head, v, sizeof r.head);
  std::memcpy(&r.tail, v + 4, sizeof r.tail);
  return r;
}
MCRSIM_ALWAYS_INLINE void store(const Lanes6& r, double* v) {
  std::memcpy(v, &r.head, sizeof r.head);
  std::memcpy(v + 4, &r.tail, sizeof r.tail);
}
MCRSIM_ALWAYS_INLINE Lanes6 operator+(const Lanes6& a, const Lanes6& b) { return {a.head + b.head, a.tail + b.tail}; }
MCRSIM_ALWAYS_INLINE Lanes6 operator-(const Lanes6& a, const Lanes6& b) { return {a.head - b.head, a.tail - b.tail}; }
MCRSIM_ALWAYS_INLINE Lanes6 operator*(double s, const Lanes6& a) { return {s * a.head, s * a.tail}; }
// The 6-vector [top; bottom] of two 3-vectors, and its two halves back as 3-vectors.
MCRSIM_ALWAYS_INLINE Lanes6 stack(const Lanes4& top, const Lanes4& bottom) {
  return {__builtin_shufflevector(top, bottom, 0, 1, 2, 4), __builtin_shufflevector(bottom, bottom, 1, 2)};
}
MCRSIM_ALWAYS_INLINE Lanes4 top_half(const Lanes6& v) {
  return __builtin_shufflevector(v.head, Lanes4{0.0, 0.0, 0.0, 0.0}, 0, 1, 2, 4);
}
MCRSIM_ALWAYS_INLINE Lanes4 bottom_half(const Lanes6& v) { return Lanes4{v.head[3], v.tail[0], v.tail[1], 0.0}; }

// A 3x3 matrix by columns; every fourth lane is zero.
struct M3 {
  Lanes4 col[3];
};

// The rotation matrix of a unit quaternion (as Eigen's toRotationMatrix).
MCRSIM_ALWAYS_INLINE M3 rotation(const Eigen::Quaterniond& q) {
  const double tx = 2.0 * q.x(), ty = 2.0 * q.y(), tz = 2.0 * q.z();
  const double twx = tx * q.w(), twy = ty * q.w(), twz = tz * q.w();
  const double txx = tx * q.x(), txy = ty * q.x(), txz = tz * q.x();
  const double tyy = ty * q.y(), tyz = tz * q.y(), tzz = tz * q.z();
  return {{Lanes4{1.0 - (tyy + tzz), txy + twz, txz - twy, 0.0}, Lanes4{txy - twz, 1.0 - (txx + tzz), tyz + twx, 0.0},
           Lanes4{txz + twy, tyz - twx, 1.0 - (txx + tyy), 0.0}}};
}
MCRSIM_ALWAYS_INLINE M3 identity(double s) { return {{Lanes4{s, 0, 0, 0}, Lanes4{0, s, 0, 0}, Lanes4{0, 0, s, 0}}}; }
MCRSIM_ALWAYS_INLINE M3 diagonal(const Lanes4& d) {
  return {{Lanes4{d[0], 0, 0, 0}, Lanes4{0, d[1], 0, 0}, Lanes4{0, 0, d[2], 0}}};
}
// hat(v) x = v x x
MCRSIM_ALWAYS_INLINE M3 hat(const Lanes4& v) {
  return {{Lanes4{0.0, v[2], -v[1], 0.0}, Lanes4{-v[2], 0.0, v[0], 0.0}, Lanes4{v[1], -v[0], 0.0, 0.0}}};
}
// a b^T
MCRSIM_ALWAYS_INLINE M3 outer(const Lanes4& a, const Lanes4& b) { return {{a * b[0], a * b[1], a * b[2]}}; }

MCRSIM_ALWAYS_INLINE M3 operator+(const M3& a, const M3& b) {
  return {{a.col[0] + b.col[0], a.col[1] + b.col[1], a.col[2] + b.col[2]}};
}
MCRSIM_ALWAYS_INLINE M3 operator-(const M3& a, const M3& b) {
  return {{a.col[0] - b.col[0], a.col[1] - b.col[1], a.col[2] - b.col[2]}};
}
MCRSIM_ALWAYS_INLINE M3 operator-(const M3& a) { return {{-a.col[0], -a.col[1], -a.col[2]}}; }
MCRSIM_ALWAYS_INLINE M3 operator*(double s, const M3& a) { return {{s * a.col[0], s * a.col[1], s * a.col[2]}}; }
MCRSIM_ALWAYS_INLINE M3 operator*(const M3& a, const M3& b) {
  M3 r;
  for (int j = 0; j < 3; ++j) r.col[j] = a.col[0] * b.col[j][0] + a.col[1] * b.col[j][1] + a.col[2] * b.col[j][2];
  return r;
}
MCRSIM_ALWAYS_INLINE Lanes4 operator*(const M3& a, const Lanes4& v) {
  return a.col[0] * v[0] + a.col[1] * v[1] + a.col[2] * v[2];
}
// max |a_ij|
MCRSIM_ALWAYS_INLINE double largest_entry(const M3& a) {
  const Lanes4 m = larger(larger(magnitude(a.col[0]), magnitude(a.col[1])), magnitude(a.col[2]));
  return std::max(std::max(m[0], m[1]), m[2]);
}
// diag(d) a: the rows scaled
MCRSIM_ALWAYS_INLINE M3 scale_rows(const Lanes4& d, const M3& a) {
  return {{d * a.col[0], d * a.col[1], d * a.col[2]}};
}
// a diag(d): the columns scaled
MCRSIM_ALWAYS_INLINE M3 scale_columns(const M3& a, const Lanes4& d) {
  return {{a.col[0] * d[0], a.col[1] * d[1], a.col[2] * d[2]}};
}

MCRSIM_ALWAYS_INLINE M3 transpose(const M3& a) {
  const Lanes4 zero{0.0, 0.0, 0.0, 0.0};
  const Lanes4 t0 = __builtin_shufflevector(a.col[0], a.col[1], 0, 4, 2, 6);
  const Lanes4 t1 = __builtin_shufflevector(a.col[0], a.col[1], 1, 5, 3, 7);
  const Lanes4 t2 = __builtin_shufflevector(a.col[2], zero, 0, 4, 2, 6);
  const Lanes4 t3 = __builtin_shufflevector(a.col[2], zero, 1, 5, 3, 7);
  return {{__builtin_shufflevector(t0, t2, 0, 1, 4, 5), __builtin_shufflevector(t1, t3, 0, 1, 4, 5),
           __builtin_shufflevector(t0, t2, 2, 3, 6, 7)}};
}

// Adds [top; bottom] to the six-row columns `first`, first + 1 and first + 2 of a column-major 6x6 matrix.
MCRSIM_ALWAYS_INLINE void add_columns(Eigen::Matrix<double, 6, 6>& m, int first, const M3& top, const M3& bottom) {
  for (int j = 0; j < 3; ++j) {
    double* column = m.data() + 6 * (first + j);
    store(load(column) + stack(top.col[j], bottom.col[j]), column);
  }
}

// Adds [top; bottom] to a 6-vector.
MCRSIM_ALWAYS_INLINE void add_halves(Eigen::Matrix<double, 6, 1>& v, const Lanes4& top, const Lanes4& bottom) {
  store(load(v.data()) + stack(top, bottom), v.data());
}

// Writes [top; bottom] into the six-row columns `first`, first + 1 and first + 2 of a column-major 6x6 matrix.
MCRSIM_ALWAYS_INLINE void set_columns(Eigen::Matrix<double, 6, 6>& m, int first, const M3& top, const M3& bottom) {
  for (int j = 0; j < 3; ++j) store(stack(top.col[j], bottom.col[j]), m.data() + 6 * (first + j));
}

// A 6x6 matrix from its four 3x3 blocks.
MCRSIM_ALWAYS_INLINE void set_blocks(Eigen::Matrix<double, 6, 6>& m, const M3& b00, const M3& b03, const M3& b30,
                                     const M3& b33) {
  set_columns(m, 0, b00, b30);
  set_columns(m, 3, b03, b33);
}

// The four 3x3 blocks of a 6x6 matrix, added to it.
MCRSIM_ALWAYS_INLINE void add_blocks(Eigen::Matrix<double, 6, 6>& m, const M3& b00, const M3& b03, const M3& b30,
                                     const M3& b33) {
  add_columns(m, 0, b00, b30);
  add_columns(m, 3, b03, b33);
}

}  // namespace mcrsim::lanes
