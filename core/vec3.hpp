#pragma once
// A 3-vector for the element kernels, held in one 256-bit register (x, y, z, 0) so that most of
// its arithmetic is one AVX instruction. (Eigen::Vector3d in these loops compiles, with GCC 12,
// into partial SIMD packets assembled through the stack that stall on store-to-load
// forwarding: the plaquette pass ran 5x slower; docs/performance.md.) Method names follow
// Eigen's, and Eigen vectors convert. The fourth lane is always zero. (GCC vector extensions:
// the project builds with GCC.)
#ifdef __AVX__
#include <immintrin.h>
#endif

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace erythro::core {

struct alignas(32) Vec3 {
  typedef double v4 __attribute__((vector_size(32)));
  typedef long long i4 __attribute__((vector_size(32)));
  v4 v;

  Vec3() = default;
  constexpr Vec3(double x, double y, double z) : v{x, y, z, 0.0} {}
  explicit constexpr Vec3(v4 w) : v(w) {}
  template <class Derived>
  Vec3(const Eigen::MatrixBase<Derived>& e) : v{e[0], e[1], e[2], 0.0} {}  // NOLINT: implicit
  operator Eigen::Vector3d() const { return {v[0], v[1], v[2]}; }
  // The first three of 4 doubles at p (32-byte aligned): one load and one blend; `fourth`
  // receives p[3].
  static Vec3 load(const double* p, double& fourth) {
    const v4 r = *reinterpret_cast<const v4*>(p);
    fourth = r[3];
    const i4 xyz_zero = {0, 1, 2, 4};
    return Vec3(__builtin_shuffle(r, v4{0, 0, 0, 0}, xyz_zero));
  }

  static constexpr Vec3 Zero() { return Vec3(v4{0, 0, 0, 0}); }
  double operator[](int i) const { return v[i]; }
  double& operator[](int i) { return reinterpret_cast<double*>(&v)[i]; }
  double dot(const Vec3& b) const {
    const v4 p = v * b.v;
    return p[0] + p[1] + p[2];
  }
  Vec3 cross(const Vec3& b) const {
    const i4 yzx = {1, 2, 0, 3}, zxy = {2, 0, 1, 3};
    return Vec3(__builtin_shuffle(v, yzx) * __builtin_shuffle(b.v, zxy) -
                __builtin_shuffle(v, zxy) * __builtin_shuffle(b.v, yzx));
  }
  double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  Vec3 normalized() const { return Vec3(v * (1.0 / norm())); }
  Vec3& operator+=(const Vec3& b) {
    v += b.v;
    return *this;
  }
  Vec3& operator-=(const Vec3& b) {
    v -= b.v;
    return *this;
  }
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) {
  return Vec3(a.v + b.v);
}
inline Vec3 operator-(const Vec3& a, const Vec3& b) {
  return Vec3(a.v - b.v);
}
inline Vec3 operator-(const Vec3& a) {
  return Vec3(-a.v);
}
inline Vec3 operator*(double s, const Vec3& a) {
  return Vec3(s * a.v);
}
inline Vec3 operator*(const Vec3& a, double s) {
  return Vec3(a.v * s);
}
inline Vec3 operator/(const Vec3& a, double s) {
  return Vec3(a.v * (1.0 / s));
}

// Four dot products at once, {a1.b1, a2.b2, a3.b3, a4.b4}: the horizontal sums of the four
// products share two horizontal adds and one lane swap (one dot alone costs about as much).
inline std::array<double, 4> dot4(const Vec3& a1, const Vec3& b1, const Vec3& a2, const Vec3& b2,
                                  const Vec3& a3, const Vec3& b3, const Vec3& a4, const Vec3& b4) {
#ifdef __AVX__
  const __m256d p1 = __m256d(a1.v * b1.v), p2 = __m256d(a2.v * b2.v);
  const __m256d p3 = __m256d(a3.v * b3.v), p4 = __m256d(a4.v * b4.v);
  const __m256d h12 = _mm256_hadd_pd(p1, p2);  // p1x+p1y, p2x+p2y, p1z+p1w, p2z+p2w
  const __m256d h34 = _mm256_hadd_pd(p3, p4);
  const __m256d lo = _mm256_permute2f128_pd(h12, h34, 0x20);  // low halves
  const __m256d hi = _mm256_permute2f128_pd(h12, h34, 0x31);  // high halves
  std::array<double, 4> r;
  _mm256_storeu_pd(r.data(), _mm256_add_pd(lo, hi));
  return r;
#else  // builds without AVX (ERYTHRO_NATIVE=OFF)
  return {a1.dot(b1), a2.dot(b2), a3.dot(b3), a4.dot(b4)};
#endif
}

}  // namespace erythro::core
