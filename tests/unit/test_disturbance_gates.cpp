// The magnetic disturbance gates' references (docs/robust_filter.md §4.2).
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "filter/disturbance_gates.hpp"

using namespace imucal::filter;
using Ref = ReferenceErrorModel;

namespace {
const Eigen::Vector3d kAccel_mps2(0.0, 0.0, 9.80665);
const Eigen::Vector3d kField_uT(25.0, 0.0, -43.3);  // 50 µT, 60° dip
}  // namespace

TEST(disturbance_gates, pass_everything_until_they_have_a_reference) {
  // GIVEN gates that have seen no fix
  const DisturbanceGates gates;
  // THEN any strength and any dip pass
  EXPECT_TRUE(gates.strength_passes(500.0, gates.reference_strength_uT(Ref::Params::Zero()), 0.05, 0.0));
  EXPECT_TRUE(gates.dip_passes(Ref::Params::Zero(), kAccel_mps2, -kField_uT, 0.05, 0.0));
}

TEST(disturbance_gates, a_field_5_percent_stronger_fails_a_3_percent_gate) {
  // GIVEN the 50 µT field as the strength reference
  DisturbanceGates gates;
  gates.offer_strength_reference(kField_uT);
  const double reference = gates.reference_strength_uT(Ref::Params::Zero());
  EXPECT_NEAR(reference, kField_uT.norm(), 1e-12);
  // THEN a field 2 % stronger passes a 3 % gate, one 5 % stronger does not, unless the slack
  // for r's uncertainty covers the rest
  EXPECT_TRUE(gates.strength_passes(1.02 * reference, reference, 0.03, 0.0));
  EXPECT_FALSE(gates.strength_passes(1.05 * reference, reference, 0.03, 0.0));
  EXPECT_TRUE(gates.strength_passes(1.05 * reference, reference, 0.03, 0.021 * reference));
  // AND a second reference offered is ignored: the first fix stays the reference
  gates.offer_strength_reference(2.0 * kField_uT);
  EXPECT_NEAR(gates.reference_strength_uT(Ref::Params::Zero()), reference, 1e-12);
}

TEST(disturbance_gates, the_reference_follows_the_estimated_hard_iron) {
  // GIVEN a reference reading of the field plus 30 µT of hard iron on x
  DisturbanceGates gates;
  const Eigen::Vector3d hard_iron(30.0, 0.0, 0.0);
  gates.offer_strength_reference(kField_uT + hard_iron);
  // WHEN the hard iron is estimated
  Ref::Params r = Ref::Params::Zero();
  r.segment<3>(Ref::kHardIronAt) = hard_iron;
  // THEN the reference strength is the field's own
  EXPECT_NEAR(gates.reference_strength_uT(r), kField_uT.norm(), 1e-12);
}

TEST(disturbance_gates, a_dip_changed_by_5_degrees_fails_a_2_degree_gate) {
  // GIVEN the level device's gravity and field as the dip reference
  DisturbanceGates gates;
  gates.offer_dip_reference(kAccel_mps2, kField_uT);
  const Ref::Params r = Ref::Params::Zero();
  const double gate_rad = 2.0 * M_PI / 180.0;
  // WHEN the device has turned (the dip stays) or the field has turned by 5° (a disturbance)
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d disturbed =
      Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // THEN the turned device passes and the disturbed field fails
  EXPECT_TRUE(gates.dip_passes(r, turn * kAccel_mps2, turn * kField_uT, gate_rad, 0.0));
  EXPECT_FALSE(gates.dip_passes(r, kAccel_mps2, disturbed * kField_uT, gate_rad, 0.0));
  EXPECT_NEAR(DisturbanceGates::dip_angle_rad(r, kAccel_mps2, kField_uT), M_PI / 2.0 + M_PI / 3.0, 1e-3);
  // AND once the attitude is dropped the dip reference goes with it
  gates.forget_dip_reference();
  EXPECT_TRUE(gates.dip_passes(r, kAccel_mps2, disturbed * kField_uT, gate_rad, 0.0));
}
