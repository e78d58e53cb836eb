#include "autopilot/board_rotation.hpp"

#include <Eigen/Geometry>
#include <array>
#include <numbers>

namespace imucal::autopilot {
namespace {

struct Angles {
  double roll, pitch, yaw;  // degrees
};

// Values 0..40 of the shared enumeration. 38 is "roll 90, pitch 68, yaw 293" in PX4's table and
// roll 90, pitch 68.8, yaw 293.3 in ArduPilot's.
constexpr std::array<Angles, 41> kRotations = {{
    {0, 0, 0},     {0, 0, 45},    {0, 0, 90},    {0, 0, 135},   {0, 0, 180},   {0, 0, 225},
    {0, 0, 270},   {0, 0, 315},   {180, 0, 0},   {180, 0, 45},  {180, 0, 90},  {180, 0, 135},
    {0, 180, 0},   {180, 0, 225}, {180, 0, 270}, {180, 0, 315}, {90, 0, 0},    {90, 0, 45},
    {90, 0, 90},   {90, 0, 135},  {270, 0, 0},   {270, 0, 45},  {270, 0, 90},  {270, 0, 135},
    {0, 90, 0},    {0, 270, 0},   {0, 180, 90},  {0, 180, 270}, {90, 90, 0},   {180, 90, 0},
    {270, 90, 0},  {90, 180, 0},  {270, 180, 0}, {90, 270, 0},  {180, 270, 0}, {270, 270, 0},
    {90, 180, 90}, {90, 0, 270},  {90, 68, 293}, {0, 315, 0},   {90, 315, 0},
}};

}  // namespace

Eigen::Matrix3d euler_rotation_deg(double roll_deg, double pitch_deg, double yaw_deg) {
  const double k = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::optional<Eigen::Matrix3d> board_rotation(Autopilot autopilot, int value) {
  if (value < 0 || value >= static_cast<int>(kRotations.size())) return std::nullopt;
  Angles a = kRotations[static_cast<std::size_t>(value)];
  if (value == 38 && autopilot == Autopilot::ardupilot) a = {90, 68.8, 293.3};
  return euler_rotation_deg(a.roll, a.pitch, a.yaw);
}

}  // namespace imucal::autopilot
