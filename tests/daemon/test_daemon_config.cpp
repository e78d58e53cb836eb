// GIVEN configuration documents WHEN parsed THEN defaults fill every key, and every kind of
// mistake is one ConfigError naming the key.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "daemon/daemon_config.hpp"
#include "imucal/core/error.hpp"
#include "support/temp_dir.hpp"

namespace imucal::daemon {
namespace {

using nlohmann::json;

json minimal() {
  return json::parse(R"({"devices":[{"name":"imu0","transport":"serial","path":"/dev/ttyUSB0",
                        "protocol":"witmotion"}]})");
}

std::string error_of(const json& document) {
  try {
    (void)parse_daemon_config(document);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DaemonConfig, DefaultsFillEveryKey) {
  const DaemonConfig c = parse_daemon_config(minimal());
  EXPECT_EQ(c.socket.path, "/run/imucald/imucald.sock");
  EXPECT_EQ(c.socket.mode, 0660u);
  EXPECT_TRUE(c.socket.tcp.empty());
  EXPECT_EQ(c.state_dir, "/var/lib/imucald");
  EXPECT_EQ(c.rate_hz, 200.0);
  ASSERT_EQ(c.devices.size(), 1u);
  EXPECT_EQ(c.devices[0].serial.baud, 115200u);
  EXPECT_EQ(c.devices[0].filter.method, filter::Method::robust);
  EXPECT_EQ(c.devices[0].filter.model, filter::GyroModel::scale_bias);

  const json resolved = to_json(c);
  EXPECT_EQ(resolved["socket"]["mode"], "0660");
  EXPECT_EQ(resolved["devices"][0]["baud"], 115200);
  EXPECT_EQ(resolved["devices"][0]["filter"]["robust"]["chi2_gate"], 25.0);
  // the resolved form is itself a valid configuration that resolves to the same
  EXPECT_EQ(to_json(parse_daemon_config(resolved)), resolved);
}

TEST(DaemonConfig, SpecExampleParses) {
  const json spec = json::parse(R"({
    "socket": {"path": "/run/imucald/imucald.sock", "mode": "0660", "tcp": "127.0.0.1:7878"},
    "state_dir": "/var/lib/imucald",
    "rate_hz": 200,
    "filter": {"method": "robust", "model": "scale_bias", "reference": "attitude"},
    "devices": [
      {"name": "imu0", "transport": "serial", "path": "/dev/ttyUSB0", "baud": 115200, "protocol": "witmotion"},
      {"name": "fc",   "transport": "serial", "match": {"vid": "26ac", "pid": "0011"}, "baud": 921600, "protocol": "mavlink"},
      {"name": "pad",  "transport": "hidraw", "match": {"vid": "054c", "pid": "0ce6"}, "protocol": "hid", "layout": "dualsense"},
      {"name": "car",  "transport": "socketcan", "interface": "can0", "protocol": "can", "layout": "bosch-mm7"},
      {"name": "sim",  "transport": "replay", "path": "capture.csv", "protocol": "csv", "speed": 1.0, "loop": true}]})");
  const DaemonConfig c = parse_daemon_config(spec);
  ASSERT_EQ(c.devices.size(), 5u);
  EXPECT_EQ(c.devices[1].match.vid, "26ac");
  EXPECT_EQ(c.devices[2].transport, Transport::hidraw);
  EXPECT_EQ(c.devices[3].interface, "can0");
  EXPECT_TRUE(c.devices[4].loop);
  EXPECT_EQ(c.socket.tcp, "127.0.0.1:7878");
}

TEST(DaemonConfig, DeviceFilterOverridesTheDaemonDefault) {
  json doc = minimal();
  doc["filter"] = {{"model", "full"}, {"robust", {{"chi2_gate", 16.0}}}};
  doc["devices"][0]["filter"] = {{"reference", "accel"}};
  const DaemonConfig c = parse_daemon_config(doc);
  EXPECT_EQ(c.devices[0].filter.model, filter::GyroModel::full);
  EXPECT_EQ(c.devices[0].filter.reference, filter::Reference::accel);
  EXPECT_EQ(c.devices[0].filter.robust.chi2_gate, 16.0);
}

TEST(DaemonConfig, AccelAndMagModelsAndTheirSettingsAreRead) {
  // GIVEN a filter that estimates the accelerometer and magnetometer errors, with its priors
  json doc = minimal();
  doc["filter"] = json::parse(R"({"accel_model": "scale_bias", "mag_model": "hard_iron",
      "robust": {"initial_accel_bias_sigma_mps2": 0.2, "initial_accel_scale_sigma": 0.01,
                 "initial_hard_iron_sigma_uT": 30, "gravity_mps2": 9.81}})");
  doc["devices"][0]["filter"] = {{"mag_model", "none"}};

  // WHEN parsed
  const DaemonConfig c = parse_daemon_config(doc);

  // THEN the device has them (its own mag_model over the daemon's), and the resolved
  // configuration prints them
  const filter::FilterOptions& f = c.devices[0].filter;
  EXPECT_EQ(f.accel_model, filter::AccelModel::scale_bias);
  EXPECT_EQ(f.mag_model, filter::MagModel::none);
  EXPECT_EQ(c.filter.mag_model, filter::MagModel::hard_iron);
  EXPECT_EQ(f.robust.initial_accel_bias_sigma_mps2, 0.2);
  EXPECT_EQ(f.robust.initial_accel_scale_sigma, 0.01);
  EXPECT_EQ(f.robust.initial_hard_iron_sigma_uT, 30.0);
  EXPECT_EQ(f.robust.gravity_mps2, 9.81);
  const json resolved = to_json(c);
  EXPECT_EQ(resolved["filter"]["accel_model"], "scale_bias");
  EXPECT_EQ(resolved["devices"][0]["filter"]["mag_model"], "none");
  EXPECT_EQ(resolved["devices"][0]["filter"]["robust"]["gravity_mps2"], 9.81);

  // AND without them the defaults of FilterOptions apply and are printed
  const json defaults = to_json(parse_daemon_config(minimal()));
  EXPECT_EQ(defaults["filter"]["accel_model"], "bias");
  EXPECT_EQ(defaults["filter"]["mag_model"], "none");
  EXPECT_EQ(defaults["filter"]["robust"]["initial_hard_iron_sigma_uT"],
            filter::RobustSettings{}.initial_hard_iron_sigma_uT);
  EXPECT_EQ(defaults["filter"]["robust"]["gravity_mps2"], filter::RobustSettings{}.gravity_mps2);
}

TEST(DaemonConfig, SettleTargetsAreReadAndPrinted) {
  json doc = minimal();
  doc["filter"] = json::parse(R"({"targets": {"gyro_scale": 5e-3, "hard_iron_uT": 2.5}})");
  const DaemonConfig c = parse_daemon_config(doc);
  EXPECT_EQ(c.devices[0].filter.targets.gyro_scale, 5e-3);
  EXPECT_EQ(c.devices[0].filter.targets.hard_iron_uT, 2.5);
  EXPECT_EQ(c.devices[0].filter.targets.gyro_offset_radps, filter::SettleTargets{}.gyro_offset_radps);
  EXPECT_EQ(to_json(c)["filter"]["targets"]["gyro_scale"], 5e-3);
}

TEST(DaemonConfig, EachMistakeNamesItsKey) {
  struct Case {
    const char* patch;  // merged into the minimal document
    const char* key;    // must appear in the message
  };
  const Case cases[] = {
      {R"({"rate_hz": 5})", "rate_hz"},
      {R"({"rate_hz": "fast"})", "rate_hz"},
      {R"({"colour": 1})", "colour"},
      {R"({"socket": {"mode": 660}})", "socket.mode"},
      {R"({"socket": {"mode": "0999"}})", "socket.mode"},
      {R"({"socket": {"tcp": "0.0.0.0:7878"}})", "socket.tcp"},
      {R"({"socket": {"tcp": "localhost"}})", "socket.tcp"},
      {R"({"socket": {"max_clients": 0}})", "socket.max_clients"},
      {R"({"filter": {"method": "magic"}})", "filter.method"},
      {R"({"filter": {"targets": {"gyro_scale": 0}}})", "filter.targets.gyro_scale"},
      {R"({"filter": {"targets": {"accel_bias": 0.1}}})", "filter.targets.accel_bias"},
      {R"({"filter": {"robust": {"chi2_gate": -1}}})", "filter.robust.chi2_gate"},
      {R"({"filter": {"robust": {"chi_gate": 3}}})", "filter.robust.chi_gate"},
      {R"({"filter": {"accel_model": "affine"}})", "filter.accel_model"},
      {R"({"filter": {"mag_model": "iron"}})", "filter.mag_model"},
      {R"({"filter": {"method": "paper", "accel_model": "bias"}})", "filter.accel_model"},
      {R"({"filter": {"method": "paper", "mag_model": "hard_iron"}})", "filter.mag_model"},
      {R"({"filter": {"robust": {"gravity_mps2": 9.6}}})", "filter.robust.gravity_mps2"},
      {R"({"filter": {"robust": {"initial_accel_bias_sigma_mps2": 0}}})", "filter.robust.initial_accel_bias_sigma_mps2"},
      {R"({"filter": {"robust": {"initial_accel_scale_sigma": -0.1}}})", "filter.robust.initial_accel_scale_sigma"},
      {R"({"filter": {"robust": {"initial_hard_iron_sigma_uT": 0}}})", "filter.robust.initial_hard_iron_sigma_uT"},
      {R"({"devices": {}})", "devices"},
      {R"({"devices": [{"name": "imu0", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "baud": 12}]})", "devices[0].baud"},
      {R"({"devices": [{"name": "imu0", "transport": "serial", "path": "/dev/x", "protocol": "nmea"}]})", "devices[0].protocol"},
      {R"({"devices": [{"name": "imu0", "transport": "serial", "protocol": "witmotion"}]})", "devices[0].path"},
      {R"({"devices": [{"name": "imu0", "transport": "usb", "path": "/dev/x", "protocol": "witmotion"}]})", "devices[0].transport"},
      {R"({"devices": [{"name": "a b", "transport": "serial", "path": "/dev/x", "protocol": "witmotion"}]})", "devices[0].name"},
      {R"({"devices": [{"name": "pad", "transport": "hidraw", "path": "/dev/hidraw0", "protocol": "hid"}]})", "devices[0].layout"},
      {R"({"devices": [{"name": "pad", "transport": "hidraw", "path": "/dev/hidraw0", "protocol": "hid", "layout": "nosuchpad"}]})", "layout"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "match": {"vid": "26ac0"}, "protocol": "mavlink"}]})", "devices[0].match.vid"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "options": {"sysid": 300}}]})", "sysid"},
      {R"({"devices": [{"name": "car", "transport": "socketcan", "protocol": "can", "layout": "bosch-mm7"}]})", "devices[0].interface"},
      {R"({"devices": [{"name": "r", "transport": "replay", "path": "x.csv", "speed": -1}]})", "devices[0].speed"},
      {R"({"devices": [{"name": "r", "transport": "replay", "path": "x.csv", "filter": {"method": "paper", "model": "full"}}]})", "devices[0].filter.model"},
      // the paper method without a magnetometer, where the configuration says it, before any
      // socket is bound or device opened
      {R"({"filter": {"method": "paper", "reference": "accel"}})", "filter.reference"},
      {R"({"devices": [{"name": "r", "transport": "replay", "path": "x.csv", "filter": {"method": "paper", "reference": "accel"}}]})", "devices[0].filter.reference"},
      {R"({"filter": {"robust": {"initial_offset_thermal_slope_sigma_radps_per_degC": -1e-3}}})", "filter.robust.initial_offset_thermal_slope_sigma_radps_per_degC"},
      // the full accelerometer without the full gyro, and the magnetometer's errors without the
      // field as a reference
      {R"({"filter": {"accel_model": "full"}})", "filter.accel_model"},
      {R"({"filter": {"reference": "accel", "mag_model": "hard_iron"}})", "filter.mag_model"},
      {R"({"filter": {"reference": "accel", "mag_model": "soft_iron"}})", "filter.mag_model"},
      {R"({"filter": {"robust": {"initial_soft_iron_sigma": 0}}})", "filter.robust.initial_soft_iron_sigma"},
      // asking a device for its stream
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "configure": "yes"}]})", "devices[0].configure"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "configure": {"rate_hz": 5}}]})", "devices[0].configure.rate_hz"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "configure": {"sysid": 0}}]})", "devices[0].configure.sysid"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "configure": {"rate": 100}}]})", "devices[0].configure.rate"},
      {R"({"devices": [{"name": "r", "transport": "replay", "path": "x.csv", "configure": {"rate_hz": 100}}]})", "devices[0].configure"},
      // a WitMotion link too slow for what is asked, a bit rate it has no code for
      {R"({"devices": [{"name": "wt", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "baud": 9600}]})", "devices[0].configure.rate_hz"},
      {R"({"devices": [{"name": "wt", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "configure": {"baud": 100000}}]})", "devices[0].configure.baud"},
      {R"({"devices": [{"name": "wt", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "configure": {"rate_hz": 250}}]})", "devices[0].configure.rate_hz"},
      {R"({"devices": [{"name": "wt", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "configure": {"sysid": 3}}]})", "devices[0].configure.sysid"},
      // allow_apply: only for a MAVLink link the daemon configures
      {R"({"devices": [{"name": "wt", "transport": "serial", "path": "/dev/x", "protocol": "witmotion", "baud": 115200, "allow_apply": true}]})", "devices[0].allow_apply"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "configure": false, "allow_apply": true}]})", "devices[0].allow_apply"},
      {R"({"devices": [{"name": "fc", "transport": "serial", "path": "/dev/x", "protocol": "mavlink", "allow_apply": "yes"}]})", "devices[0].allow_apply"},
  };
  for (const Case& c : cases) {
    json doc = minimal();
    doc.merge_patch(json::parse(c.patch));
    const std::string message = error_of(doc);
    EXPECT_NE(message.find(c.key), std::string::npos) << c.patch << " → \"" << message << "\"";
  }
}

TEST(DaemonConfig, ConfigureIsOnByDefaultAndItsSettingsAreRead) {
  const json doc = json::parse(R"({"devices":[
      {"name":"fc","transport":"serial","path":"/dev/ttyACM0","protocol":"mavlink"},
      {"name":"quiet","transport":"serial","path":"/dev/ttyACM1","protocol":"mavlink","configure":false},
      {"name":"tuned","transport":"serial","path":"/dev/ttyACM2","protocol":"mavlink",
       "configure":{"rate_hz":250,"sysid":42,"compid":191}}]})");
  const DaemonConfig c = parse_daemon_config(doc);
  ASSERT_EQ(c.devices.size(), 3u);
  EXPECT_TRUE(c.devices[0].configure.enabled);
  EXPECT_EQ(c.devices[0].configure.rate_hz, 200.0);
  EXPECT_FALSE(c.devices[0].configure.mavlink_sysid.has_value());
  EXPECT_EQ(c.devices[0].configure.mavlink_compid, 194);
  EXPECT_FALSE(c.devices[1].configure.enabled);
  EXPECT_EQ(c.devices[2].configure.rate_hz, 250.0);
  EXPECT_EQ(c.devices[2].configure.mavlink_sysid, std::optional<std::uint8_t>(42));
  EXPECT_EQ(c.devices[2].configure.mavlink_compid, 191);
  EXPECT_EQ(to_json(c.devices[2])["configure"]["rate_hz"], 250.0);
  // apply is off unless allowed
  EXPECT_FALSE(c.devices[0].allow_apply);
  EXPECT_EQ(to_json(c.devices[0])["allow_apply"], false);
  const DaemonConfig allowed = parse_daemon_config(json::parse(
      R"({"devices":[{"name":"fc","transport":"serial","path":"/dev/ttyACM0","protocol":"mavlink","allow_apply":true}]})"));
  EXPECT_TRUE(allowed.devices[0].allow_apply);

  // a WT901 at its factory 9600 bit/s, switched to 115200; without configuration any rate goes
  const json witmotion = json::parse(R"({"devices":[
      {"name":"wt","transport":"serial","path":"/dev/ttyUSB0","protocol":"witmotion","baud":9600,
       "configure":{"baud":115200},"options":{"persist":true}},
      {"name":"quiet","transport":"serial","path":"/dev/ttyUSB1","protocol":"witmotion","baud":9600,
       "configure":false}]})");
  const DaemonConfig w = parse_daemon_config(witmotion);
  EXPECT_EQ(w.devices[0].configure.witmotion_baud, std::optional<unsigned>(115200));
  EXPECT_EQ(to_json(w.devices[0])["configure"]["baud"], 115200);
  EXPECT_FALSE(w.devices[1].configure.enabled);
}

TEST(DaemonConfig, DuplicateDeviceNamesAreRejected) {
  json doc = minimal();
  doc["devices"].push_back(doc["devices"][0]);
  EXPECT_NE(error_of(doc).find("devices[1].name"), std::string::npos);
}

TEST(DaemonConfig, FileErrorsNameTheFileAndByte) {
  test_support::TempDir dir;
  const std::string path = dir.write("bad.json", "{\"rate_hz\": 200,\n \"devices\": [}\n");
  try {
    (void)load_daemon_config(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("byte"), std::string::npos) << message;
  }
  EXPECT_THROW((void)load_daemon_config(dir.file("missing.json")), ConfigError);
}

}  // namespace
}  // namespace imucal::daemon
