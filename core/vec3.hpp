#pragma once
// A plain 3-vector for the element kernels. GCC 12 compiles Eigen::Vector3d arithmetic in the
// energy loops into partial SIMD packets assembled through the stack, which stalls on
// store-to-load forwarding: the triangle pass ran 5x slower than the same code on three
// doubles (docs/performance.md). Method names follow Eigen's, and Eigen vectors convert.
#include <Eigen/Core>
#include <cmath>

namespace erythro::core {

struct Vec3 {
  double v[3];
  Vec3() = default;
  constexpr Vec3(double x, double y, double z) : v{x, y, z} {}
  template <class Derived>
  Vec3(const Eigen::MatrixBase<Derived>& e) : v{e[0], e[1], e[2]} {}  // NOLINT: implicit
  operator Eigen::Vector3d() const { return {v[0], v[1], v[2]}; }

  static constexpr Vec3 Zero() { return {0, 0, 0}; }
  double& operator[](int i) { return v[i]; }
  double operator[](int i) const { return v[i]; }
  double dot(const Vec3& b) const { return v[0] * b.v[0] + v[1] * b.v[1] + v[2] * b.v[2]; }
  Vec3 cross(const Vec3& b) const {
    return {v[1] * b.v[2] - v[2] * b.v[1], v[2] * b.v[0] - v[0] * b.v[2],
            v[0] * b.v[1] - v[1] * b.v[0]};
  }
  double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  Vec3 normalized() const;
  Vec3& operator+=(const Vec3& b) {
    v[0] += b.v[0], v[1] += b.v[1], v[2] += b.v[2];
    return *this;
  }
  Vec3& operator-=(const Vec3& b) {
    v[0] -= b.v[0], v[1] -= b.v[1], v[2] -= b.v[2];
    return *this;
  }
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]};
}
inline Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]};
}
inline Vec3 operator-(const Vec3& a) {
  return {-a.v[0], -a.v[1], -a.v[2]};
}
inline Vec3 operator*(double s, const Vec3& a) {
  return {s * a.v[0], s * a.v[1], s * a.v[2]};
}
inline Vec3 operator*(const Vec3& a, double s) {
  return s * a;
}
inline Vec3 operator/(const Vec3& a, double s) {
  return (1.0 / s) * a;
}
inline Vec3 Vec3::normalized() const {
  return *this / norm();
}

}  // namespace erythro::core
