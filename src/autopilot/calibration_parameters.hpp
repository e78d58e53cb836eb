// An imucal calibration as an autopilot's own calibration parameters (docs/autopilot_parameters.md).
//
// The IMU messages an autopilot streams carry its sensors already corrected by its parameters
// and turned into its body frame, so the calibration imucal finds is of what is left: the
// new parameters compose it with the current ones. With p the autopilot's correction
// (offsets o, scales k, soft iron M), s = p(r) the value it streams from the sensor's r, and
// imucal's model s = H·t + b (t the true value):
//
//   gyro   PX4, ArduPilot:  s = R·(r − o)                 →  o' = o + Rᵀ·b        (H not held)
//   accel  PX4, ArduPilot:  s = R·((r − o)∘k)             →  k' = diag(Rᵀ·Sa⁻¹·R)∘k,
//                                                            o' = o + (Rᵀ·Sa⁻¹·ba)∘/k'
//   mag    PX4:             s = R·M·(r − o)    [gauss]    →  M' = Rᵀ·Sm⁻¹·R·M,  o' = o + M⁻¹·Rᵀ·h
//          ArduPilot:       s = M·(σ·(R·r + o)) [mGauss]  →  M' = Sm⁻¹·M,  o' = o − (σ·M)⁻¹·h
//
// (eq. A.1–A.4 there), R the rotation from the sensor's axes to the body's that the autopilot's
// parameters name (board_rotation.hpp). What a format cannot hold (the gyro's scale and
// misalignment, the accelerometer's misalignment, an asymmetric M') is left out and said in
// `notes`.

#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "autopilot/parameter_file.hpp"
#include "imucal/filter/calibration.hpp"

namespace imucal::autopilot {

enum class Autopilot : std::uint8_t { px4, ardupilot };
std::string_view to_string(Autopilot autopilot);
std::optional<Autopilot> autopilot_from_string(std::string_view name);

struct ParameterExport {
  Parameters values;                  // the parameters to set, new values
  // what the autopilot has no parameter for, with values, and what will change the values
  // written (ArduPilot's gyro calibration at boot)
  std::vector<std::string> notes;
};

// The parameters of `autopilot`'s IMU (and compass) `instance` (0, 1, 2) whose correction
// gives what `calibration` finds true, from the `current` ones. Only the sensors the
// calibration estimated are written: the gyro offsets always, the accelerometer's offsets and
// scales with an accel model, the compass's with a mag model. Throws InputError naming every
// parameter needed and missing from `current`, a rotation outside the shared table, or a
// calibration that has not converged.
ParameterExport compose_parameters(Autopilot autopilot, const filter::Calibration& calibration,
                                   const Parameters& current, int instance);

// Every parameter compose_parameters() may read for `instance`, to ask an autopilot for.
std::vector<std::string> parameters_to_read(Autopilot autopilot, int instance);

}  // namespace imucal::autopilot
