#include "autopilot/calibration_parameters.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstdio>

#include "imucal/core/error.hpp"

namespace imucal::autopilot {
namespace {

constexpr std::array<char, 3> kAxes = {'X', 'Y', 'Z'};
constexpr double kGaussPerMicrotesla = 0.01;
constexpr double kMilligaussPerMicrotesla = 10.0;
// An M' whose off-diagonal pairs differ by more than this cannot be held by a symmetric matrix.
constexpr double kAsymmetryTolerance = 1e-6;

// The parameter names of one autopilot's IMU and compass instance.
struct Names {
  std::array<std::string, 3> gyro_offset, accel_offset, accel_scale, mag_offset, mag_diagonal;
  std::array<std::string, 3> mag_off_diagonal;  // entries (0,1), (0,2), (1,2)
  std::vector<std::string> rotations;           // must be 0
  std::string boot_calibration;                 // measures the gyro offsets at every boot when 1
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
  names.rotations = {"SENS_BOARD_ROT", "SENS_BOARD_X_OFF", "SENS_BOARD_Y_OFF", "SENS_BOARD_Z_OFF"};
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
  names.rotations = {"AHRS_ORIENTATION"};
  names.boot_calibration = "INS_GYRO_CAL";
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
    missing_.push_back(name);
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

void require_no_rotation(Current& current, const Names& names, Autopilot autopilot) {
  for (const std::string& name : names.rotations) {
    const double v = current.get(name);
    if (v != 0.0) {
      throw InputError(name + " = " + number(v) + ": a rotated board is not composed yet; the " +
                       std::string(to_string(autopilot)) +
                       " parameters hold the sensor's frame, imucal's calibration the body's");
    }
  }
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
  std::vector<std::string> out(n.rotations.begin(), n.rotations.end());
  if (!n.boot_calibration.empty()) out.push_back(n.boot_calibration);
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
  require_no_rotation(current, n, autopilot);
  ParameterExport out;

  // gyro (eq. A.1): the offset moves by b; H has no parameter
  put(out.values, n.gyro_offset, current.vector(n.gyro_offset) + c.bias_radps);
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
    // accel (eq. A.2): s = (r − o)∘k = Sa·f + ba  →  o' = o + ba∘/k, k' = k∘/diag(Sa)
    const Eigen::Vector3d o = current.vector(n.accel_offset);
    const Eigen::Vector3d k = current.vector(n.accel_scale);
    current.check();
    if ((k.array() <= 0.0).any()) throw InputError(n.accel_scale[0] + "..Z must be positive");
    put(out.values, n.accel_offset, o + c.accel.bias_mps2.cwiseQuotient(k));
    put(out.values, n.accel_scale, k.cwiseQuotient(c.accel.scale()));
    Eigen::Matrix3d off = c.accel.matrix;
    off.diagonal().setZero();
    if (off.cwiseAbs().maxCoeff() > 0.0) {
      out.notes.push_back("accelerometer misalignment (largest " + number(off.cwiseAbs().maxCoeff()) +
                             "): " + std::string(to_string(autopilot)) + " holds per-axis scales only");
    }
  }

  if (c.mag_model != filter::MagModel::none) {
    // mag (eq. A.3, A.4): s = M·(r ∓ o) = Sm·m + h  →  M' = Sm⁻¹·M, o' = o ± M⁻¹·h
    const bool px4 = autopilot == Autopilot::px4;
    const double unit = px4 ? kGaussPerMicrotesla : kMilligaussPerMicrotesla;
    const Eigen::Vector3d o = current.vector(n.mag_offset);
    const Eigen::Matrix3d m = soft_iron_matrix(current.vector(n.mag_diagonal), current.vector(n.mag_off_diagonal));
    current.check();
    const Eigen::Matrix3d m_inv = m.inverse();
    const Eigen::Vector3d h = c.mag.hard_iron_uT * unit;
    put(out.values, n.mag_offset, px4 ? Eigen::Vector3d(o + m_inv * h) : Eigen::Vector3d(o - m_inv * h));
    const Eigen::Matrix3d m_new = c.mag.soft_iron.inverse() * m;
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
