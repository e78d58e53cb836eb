#include "autopilot/calibration_parameters.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "autopilot/board_rotation.hpp"
#include "imucal/core/error.hpp"

namespace imucal::autopilot {
namespace {

constexpr std::array<char, 3> kAxes = {'X', 'Y', 'Z'};
constexpr double kGaussPerMicrotesla = 0.01;
constexpr double kMilligaussPerMicrotesla = 10.0;
// An M' whose off-diagonal pairs differ by more than this cannot be held by a symmetric matrix.
constexpr double kAsymmetryTolerance = 1e-6;
// ArduPilot applies COMPASS_SCALE only within [1/1.5, 1.5] (CompassCalibrator.h).
constexpr double kMinCompassScale = 1.0 / 1.5;
constexpr double kMaxCompassScale = 1.5;

// The parameter names of one autopilot's IMU and compass instance.
struct Names {
  std::array<std::string, 3> gyro_offset, accel_offset, accel_scale, mag_offset, mag_diagonal;
  std::array<std::string, 3> mag_off_diagonal;  // entries (0,1), (0,2), (1,2)
  // PX4: SENS_BOARD_ROT and its trims; ArduPilot: AHRS_ORIENTATION
  std::string board_rotation;
  std::array<std::string, 3> board_trims;  // PX4's SENS_BOARD_X/Y/Z_OFF (degrees)
  // PX4: CAL_GYRON_ROT, CAL_ACCN_ROT, CAL_MAGN_ROT (-1: the board's; absent on older PX4)
  std::string gyro_rotation, accel_rotation, mag_rotation;
  std::string boot_calibration;  // ArduPilot: INS_GYRO_CAL, the gyro offsets measured at boot
  std::string mag_scale;         // ArduPilot: COMPASS_SCALE, a factor before the matrix
};

Names px4_names(int i) {
  const std::string n = std::to_string(i);
  Names names;
  for (int a = 0; a < 3; ++a) {
    const std::string axis(1, kAxes[a]);
    names.gyro_offset[a] = "CAL_GYRO" + n + "_" + axis + "OFF";
    names.accel_offset[a] = "CAL_ACC" + n + "_" + axis + "OFF";
    names.accel_scale[a] = "CAL_ACC" + n + "_" + axis + "SCALE";
    names.mag_offset[a] = "CAL_MAG" + n + "_" + axis + "OFF";
    names.mag_diagonal[a] = "CAL_MAG" + n + "_" + axis + "SCALE";
    names.mag_off_diagonal[a] = "CAL_MAG" + n + "_" + axis + "ODIAG";
  }
  names.board_rotation = "SENS_BOARD_ROT";
  names.board_trims = {"SENS_BOARD_X_OFF", "SENS_BOARD_Y_OFF", "SENS_BOARD_Z_OFF"};
  names.gyro_rotation = "CAL_GYRO" + n + "_ROT";
  names.accel_rotation = "CAL_ACC" + n + "_ROT";
  names.mag_rotation = "CAL_MAG" + n + "_ROT";
  return names;
}

Names ardupilot_names(int i) {
  const std::string n = i == 0 ? "" : std::to_string(i + 1);  // INS_GYROFFS_X, INS_GYR2OFFS_X
  Names names;
  for (int a = 0; a < 3; ++a) {
    const std::string axis(1, kAxes[a]);
    names.gyro_offset[a] = (i == 0 ? "INS_GYROFFS_" : "INS_GYR" + n + "OFFS_") + axis;
    names.accel_offset[a] = "INS_ACC" + n + "OFFS_" + axis;
    names.accel_scale[a] = "INS_ACC" + n + "SCAL_" + axis;
    names.mag_offset[a] = "COMPASS_OFS" + n + "_" + axis;
    names.mag_diagonal[a] = "COMPASS_DIA" + n + "_" + axis;
    names.mag_off_diagonal[a] = "COMPASS_ODI" + n + "_" + axis;
  }
  names.board_rotation = "AHRS_ORIENTATION";
  names.boot_calibration = "INS_GYRO_CAL";
  names.mag_scale = "COMPASS_SCALE" + n;
  return names;
}

Names names_of(Autopilot autopilot, int instance) {
  if (instance < 0 || instance > 2) {
    throw InputError("instance " + std::to_string(instance) + ": autopilots number their IMUs 0, 1 and 2");
  }
  return autopilot == Autopilot::px4 ? px4_names(instance) : ardupilot_names(instance);
}

// Reads the current values, collecting every missing name for one message.
class Current {
 public:
  explicit Current(const Parameters& p) : p_(p) {}
  double get(const std::string& name) {
    const auto it = p_.find(name);
    if (it != p_.end()) return it->second;
    if (std::find(missing_.begin(), missing_.end(), name) == missing_.end()) missing_.push_back(name);
    return 0.0;
  }
  Eigen::Vector3d vector(const std::array<std::string, 3>& names) {
    return {get(names[0]), get(names[1]), get(names[2])};
  }
  void check() const {
    if (missing_.empty()) return;
    std::string list;
    for (const std::string& m : missing_) list += (list.empty() ? "" : ", ") + m;
    throw InputError("the current parameters lack " + list +
                     " (give the file the ground station saved, or let the daemon read them from the autopilot)");
  }

 private:
  const Parameters& p_;
  std::vector<std::string> missing_;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void put(Parameters& out, const std::array<std::string, 3>& names, const Eigen::Vector3d& v) {
  for (int a = 0; a < 3; ++a) out[names[a]] = v[a];
}

// The mag's soft-iron matrix of the autopilot: diagonal and the three off-diagonal entries
// (0,1), (0,2), (1,2) of a symmetric matrix.
Eigen::Matrix3d soft_iron_matrix(const Eigen::Vector3d& d, const Eigen::Vector3d& o) {
  Eigen::Matrix3d m;
  m << d[0], o[0], o[1], o[0], d[1], o[2], o[1], o[2], d[2];
  return m;
}

// A rotation parameter as a matrix; throws naming a value with no table.
Eigen::Matrix3d rotation_of(Autopilot autopilot, const std::string& name, double value) {
  const auto r = board_rotation(autopilot, static_cast<int>(value));
  if (!r || value != std::floor(value)) {
    throw InputError(name + " = " + number(value) + ": a rotation outside the shared table (0 to 40) is not composed");
  }
  return *r;
}

// The rotation from the axes a sensor's offsets live in to the body's. PX4: the level trims
// times the sensor's own rotation, or the board's for an internal sensor (CAL_*_ROT -1 or
// absent). ArduPilot: AHRS_ORIENTATION (the chip's mounting comes before its offsets).
Eigen::Matrix3d sensor_to_body(Autopilot autopilot, Current& current, const Parameters& parameters,
                               const Names& n, const std::string& sensor_rotation) {
  const double board = current.get(n.board_rotation);
  if (autopilot == Autopilot::ardupilot) return rotation_of(autopilot, n.board_rotation, board);
  const Eigen::Vector3d trims = current.vector(n.board_trims);
  const auto own = parameters.find(sensor_rotation);
  const bool external = own != parameters.end() && own->second >= 0.0;
  const Eigen::Matrix3d r = external ? rotation_of(autopilot, sensor_rotation, own->second)
                                     : rotation_of(autopilot, n.board_rotation, board);
  return euler_rotation_deg(trims[0], trims[1], trims[2]) * r;
}

void require_converged(const filter::Calibration& c) {
  if (c.converged) return;
  std::string why = c.needs.empty() ? std::string("not converged") : c.needs.front().text;
  throw InputError("the calibration of " + c.device + " has not converged: " + why);
}

}  // namespace

std::string_view to_string(Autopilot autopilot) { return autopilot == Autopilot::px4 ? "px4" : "ardupilot"; }

std::optional<Autopilot> autopilot_from_string(std::string_view name) {
  if (name == "px4") return Autopilot::px4;
  if (name == "ardupilot") return Autopilot::ardupilot;
  return std::nullopt;
}

std::vector<std::string> parameters_to_read(Autopilot autopilot, int instance) {
  const Names n = names_of(autopilot, instance);
  std::vector<std::string> out = {n.board_rotation};
  for (const std::string* name : {&n.board_trims[0], &n.board_trims[1], &n.board_trims[2], &n.gyro_rotation,
                                  &n.accel_rotation, &n.mag_rotation, &n.boot_calibration, &n.mag_scale}) {
    if (!name->empty()) out.push_back(*name);
  }
  for (const auto* group : {&n.gyro_offset, &n.accel_offset, &n.accel_scale, &n.mag_offset,
                            &n.mag_diagonal, &n.mag_off_diagonal}) {
    out.insert(out.end(), group->begin(), group->end());
  }
  return out;
}

ParameterExport compose_parameters(Autopilot autopilot, const filter::Calibration& c,
                                   const Parameters& parameters, int instance) {
  require_converged(c);
  const Names n = names_of(autopilot, instance);
  Current current(parameters);
  ParameterExport out;

  // gyro (eq. A.1): the offset moves by b, turned into the sensor's axes; H has no parameter
  const Eigen::Matrix3d r_gyro = sensor_to_body(autopilot, current, parameters, n, n.gyro_rotation);
  put(out.values, n.gyro_offset, current.vector(n.gyro_offset) + r_gyro.transpose() * c.bias_radps);
  const Eigen::Matrix3d h_off = c.matrix - Eigen::Matrix3d::Identity();
  out.notes.push_back("gyro scale factors " + number(c.matrix(0, 0)) + ", " + number(c.matrix(1, 1)) + ", " +
                      number(c.matrix(2, 2)) + " and misalignment (largest " +
                      number(h_off.cwiseAbs().maxCoeff()) + "): " + std::string(to_string(autopilot)) +
                      " has no gyro scale parameter");
  if (const auto boot = parameters.find(n.boot_calibration); boot != parameters.end() && boot->second != 0.0) {
    out.notes.push_back(n.boot_calibration + " = " + number(boot->second) +
                        ": the autopilot measures the gyro offsets anew at every boot, replacing these; set it to 0 to keep them");
  }

  if (c.accel_model != filter::AccelModel::none) {
    // accel (eq. A.2): R·((r − o)∘k) = Sa·f + ba. In the sensor's axes the correction must
    // become D·((r − o)∘k) − Rᵀ·Sa⁻¹·ba with D = Rᵀ·Sa⁻¹·R: k' = diag(D)∘k, o' = o + (Rᵀ·Sa⁻¹·ba)∘/k'
    const Eigen::Matrix3d r = sensor_to_body(autopilot, current, parameters, n, n.accel_rotation);
    const Eigen::Vector3d o = current.vector(n.accel_offset);
    const Eigen::Vector3d k = current.vector(n.accel_scale);
    current.check();
    if ((k.array() <= 0.0).any()) throw InputError(n.accel_scale[0] + "..Z must be positive");
    const Eigen::Matrix3d sa_inv = c.accel.matrix.inverse();
    const Eigen::Matrix3d d = r.transpose() * sa_inv * r;
    const Eigen::Vector3d k_new = d.diagonal().cwiseProduct(k);
    put(out.values, n.accel_scale, k_new);
    put(out.values, n.accel_offset, o + (r.transpose() * sa_inv * c.accel.bias_mps2).cwiseQuotient(k_new));
    Eigen::Matrix3d off = d;
    off.diagonal().setZero();
    if (off.cwiseAbs().maxCoeff() > kAsymmetryTolerance) {
      out.notes.push_back("accelerometer misalignment (largest " + number(off.cwiseAbs().maxCoeff()) +
                          " in the sensor's axes): " + std::string(to_string(autopilot)) + " holds per-axis scales only");
    }
  }

  if (c.mag_model != filter::MagModel::none) {
    // mag (eq. A.3, A.4). PX4: R·M·(r − o) = Sm·m + h → M' = Rᵀ·Sm⁻¹·R·M, o' = o + M⁻¹·Rᵀ·h.
    // ArduPilot rotates first, then M·(σ·(r + o)): M' = Sm⁻¹·M, o' = o − (σ·M)⁻¹·h.
    const bool px4 = autopilot == Autopilot::px4;
    const double unit = px4 ? kGaussPerMicrotesla : kMilligaussPerMicrotesla;
    const Eigen::Matrix3d r = px4 ? sensor_to_body(autopilot, current, parameters, n, n.mag_rotation)
                                  : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d o = current.vector(n.mag_offset);
    const Eigen::Matrix3d m = soft_iron_matrix(current.vector(n.mag_diagonal), current.vector(n.mag_off_diagonal));
    current.check();
    double sigma = 1.0;
    if (const auto scale = parameters.find(n.mag_scale); !px4 && scale != parameters.end() &&
                                                          scale->second >= kMinCompassScale && scale->second <= kMaxCompassScale) {
      sigma = scale->second;  // ArduPilot applies COMPASS_SCALE only in this range
    }
    const Eigen::Vector3d h = c.mag.hard_iron_uT * unit;
    const Eigen::Matrix3d sm_inv = c.mag.soft_iron.inverse();
    const Eigen::Matrix3d m_new = r.transpose() * sm_inv * r * m;
    const Eigen::Vector3d o_new = px4 ? Eigen::Vector3d(o + m.inverse() * r.transpose() * h)
                                      : Eigen::Vector3d(o - (sigma * m).inverse() * h);
    put(out.values, n.mag_offset, o_new);
    const double asymmetry = (m_new - m_new.transpose()).cwiseAbs().maxCoeff();
    const Eigen::Matrix3d held = 0.5 * (m_new + m_new.transpose());
    put(out.values, n.mag_diagonal, held.diagonal());
    put(out.values, n.mag_off_diagonal, Eigen::Vector3d(held(0, 1), held(0, 2), held(1, 2)));
    if (asymmetry > kAsymmetryTolerance) {
      out.notes.push_back("the compass matrix's asymmetric part (largest " + number(0.5 * asymmetry) +
                          "): the parameters hold a symmetric matrix, written as the mean of the pairs");
    }
  }
  current.check();
  return out;
}

}  // namespace imucal::autopilot
