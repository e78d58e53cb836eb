// Autopilot parameter files, as the ground stations save and load them
// (docs/autopilot_parameters.md):
//
//   QGroundControl (.params)   "# ..." comment lines, then one parameter per line, tab-separated:
//                              vehicle id, component id, name, value, MAV_PARAM_TYPE
//                              ("1\t1\tCAL_GYRO0_XOFF\t0.00123\t9")
//   Mission Planner (.param)   "NAME,VALUE" per line ("INS_GYROFFS_X,0.00123"); a space or tab
//                              may stand for the comma; "#" starts a comment
//
// Reading takes either, line by line; writing gives the form of the autopilot's ground station.
// Names are MAVLink parameter ids: 1 to 16 characters of A-Z, 0-9 and _ (any case).
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace imucal::autopilot {

// Name -> value. Values are carried as MAVLink carries them (float), printed with the digits
// that give the same float back.
using Parameters = std::map<std::string, double>;

// Throws InputError("WHERE:LINE: ...") for a line that is neither a comment nor a parameter, or
// a name given twice. `where` names the source in messages.
Parameters parse_parameter_file(std::string_view text, const std::string& where);

// QGroundControl's form, for `vehicle_id` and component 1; every value REAL32 (9).
std::string qgroundcontrol_parameter_file(const Parameters& parameters, int vehicle_id,
                                          std::string_view comment);
// Mission Planner's form.
std::string mission_planner_parameter_file(const Parameters& parameters, std::string_view comment);

// The text of a float value as the files carry it: the shortest that reads back as the same
// float ("0.00123", "1").
std::string parameter_value_text(double value);

// True for a valid parameter id.
bool is_parameter_name(std::string_view name);

}  // namespace imucal::autopilot
