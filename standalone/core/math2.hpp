// Minimal 2-D vector and 2x2 matrix for the hot loops. Eigen would serve, but these few inline
// operations keep the kernels readable and the compile light; Eigen is used where real linear
// algebra is needed (principal stresses, shapes).
#pragma once

// For the small functions of the pair passes' kernels (contact frame, dashpot, contribution): GCC
// inlines them by its own measure, and a kernel grown by a few lines put them out of line, a call
// per contact each (docs/speed.md has the cost).
#if defined(__GNUC__)
#define CLUMP2D_HOT_INLINE inline __attribute__((always_inline))
#else
#define CLUMP2D_HOT_INLINE inline
#endif

#include <cmath>

namespace clump2d {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
// z-component of the 3-D cross product: torque of force b at arm a, in N m.
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// omega (z) x r: velocity of a point at arm r on a body spinning at omega rad/s.
inline Vec2 spin_cross(double omega, Vec2 r) { return {-omega * r.y, omega * r.x}; }
inline double norm(Vec2 a) { return std::sqrt(dot(a, a)); }

// Column-major 2x2: columns are the periodic cell's edge vectors when used as the cell matrix H.
struct Mat2 {
  double xx = 1.0, xy = 0.0;  // first row
  double yx = 0.0, yy = 1.0;  // second row
  static Mat2 zero() { return {0.0, 0.0, 0.0, 0.0}; }
  static Mat2 identity() { return {}; }
  double det() const { return xx * yy - xy * yx; }
  Mat2 inverse() const {
    const double d = det();
    return {yy / d, -xy / d, -yx / d, xx / d};
  }
};

inline Vec2 operator*(const Mat2& m, Vec2 v) { return {m.xx * v.x + m.xy * v.y, m.yx * v.x + m.yy * v.y}; }
inline Mat2 operator*(const Mat2& a, const Mat2& b) {
  return {a.xx * b.xx + a.xy * b.yx, a.xx * b.xy + a.xy * b.yy, a.yx * b.xx + a.yy * b.yx,
          a.yx * b.xy + a.yy * b.yy};
}
inline Mat2 operator+(const Mat2& a, const Mat2& b) {
  return {a.xx + b.xx, a.xy + b.xy, a.yx + b.yx, a.yy + b.yy};
}
inline Mat2 operator-(const Mat2& a, const Mat2& b) {
  return {a.xx - b.xx, a.xy - b.xy, a.yx - b.yx, a.yy - b.yy};
}
inline Mat2 operator*(double s, const Mat2& a) { return {s * a.xx, s * a.xy, s * a.yx, s * a.yy}; }

}  // namespace clump2d
