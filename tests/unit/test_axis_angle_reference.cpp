#include <gtest/gtest.h>

#include "math/so3.hpp"
#include "reference/axis_angle_reference.hpp"

using imucal::reference::AxisAngleReference;
using Eigen::Vector3d;

namespace {
const Vector3d kGravityUp(0.0, 0.0, 9.80665);     // specific force at rest, level
const Vector3d kField(25.0, 0.0, -43.3);          // nav: horizontal along +x, pointing down
}  // namespace

// GIVEN a rotation about one body axis from the level start, WHEN the paper's eq. 19–22 are
// applied to accel and mag, THEN the reference rate is the rotation rate on that axis.
TEST(axis_angle_reference, single_axis_rotations_give_their_rate) {
  const double rate = 0.5;
  const double dt = 0.005;
  for (int axis = 0; axis < 3; ++axis) {
    AxisAngleReference ref;
    for (int k = 0; k < 100; ++k) {
      const Eigen::Matrix3d R = imucal::so3::exp(Vector3d::Unit(axis) * rate * k * dt);
      const auto y = ref.update(k * dt, R.transpose() * kGravityUp, R.transpose() * kField);
      if (k == 0) {
        EXPECT_FALSE(y.has_value());
        continue;
      }
      ASSERT_TRUE(y.has_value());
      EXPECT_NEAR((*y)[axis], rate, 1e-9) << "axis " << axis << " step " << k;
    }
  }
}

TEST(axis_angle_reference, unwraps_through_pi) {
  AxisAngleReference ref;
  const double rate = 2.0;
  const double dt = 0.01;
  for (int k = 0; k < 400; ++k) {  // 8 rad about x: crosses ±pi
    const Eigen::Matrix3d R = imucal::so3::exp(Vector3d::UnitX() * rate * k * dt);
    const auto y = ref.update(k * dt, R.transpose() * kGravityUp, R.transpose() * kField);
    if (y) {
      EXPECT_NEAR((*y)[0], rate, 1e-9);
    }
  }
}
