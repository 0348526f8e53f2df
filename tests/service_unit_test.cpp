// config/systemd/stfx.service: the keys the kiosk depends on (notify with a
// watchdog, restart forever, prompt stop, reload by SIGHUP, the read-only
// hardening with the outputs writable, the device groups), and that systemd
// itself reads the file without a complaint (systemd-analyze verify, where
// it is installed).
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace stfx {
namespace {

// section -> key -> values (in order; a key may repeat).
using Unit = std::map<std::string, std::map<std::string, std::vector<std::string>>>;

Unit parse_unit(const std::string& text) {
  Unit unit;
  std::istringstream in(text);
  std::string line;
  std::string section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[' && line.back() == ']') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    unit[section][line.substr(0, eq)].push_back(line.substr(eq + 1));
  }
  return unit;
}

const std::string kUnit = "config/systemd/stfx.service";

std::string value(const Unit& unit, const std::string& section, const std::string& key) {
  const auto s = unit.find(section);
  if (s == unit.end()) return "<no section>";
  const auto k = s->second.find(key);
  if (k == s->second.end()) return "<missing>";
  return k->second.back();
}

TEST(ServiceUnit, TheKioskKeys) {
  const Unit unit = parse_unit(test::read_file(test::source_path(kUnit)));
  EXPECT_EQ(value(unit, "Service", "Type"), "notify");
  EXPECT_EQ(value(unit, "Service", "NotifyAccess"), "main");
  EXPECT_EQ(value(unit, "Service", "WatchdogSec"), "15");
  EXPECT_EQ(value(unit, "Service", "Restart"), "always");
  EXPECT_EQ(value(unit, "Unit", "StartLimitIntervalSec"), "0");
  EXPECT_EQ(value(unit, "Service", "ExecReload"), "/bin/kill -HUP $MAINPID");
  EXPECT_EQ(value(unit, "Service", "ExecStart").rfind("/usr/local/bin/stfx run /etc/stfx/piece.toml", 0), 0U);
  EXPECT_NE(value(unit, "Service", "ExecStart").find("--present window --fullscreen"), std::string::npos);
  EXPECT_EQ(value(unit, "Service", "ProtectSystem"), "strict");
  EXPECT_EQ(value(unit, "Service", "ProtectHome"), "yes");
  EXPECT_EQ(value(unit, "Service", "NoNewPrivileges"), "yes");
  EXPECT_EQ(value(unit, "Service", "ReadWritePaths"), "/var/lib/stfx");
  EXPECT_EQ(value(unit, "Service", "SupplementaryGroups"), "video render input");
  EXPECT_EQ(value(unit, "Service", "User"), "stfx");
  EXPECT_EQ(value(unit, "Install", "WantedBy"), "multi-user.target");
  // Keys that would shut out the display or the camera.
  for (const char* key : {"PrivateDevices", "DevicePolicy", "DeviceAllow", "ProtectClock", "MemoryDenyWriteExecute"}) {
    EXPECT_EQ(value(unit, "Service", key), "<missing>") << key;
  }
  bool kmsdrm = false;
  for (const std::string& e : unit.at("Service").at("Environment")) kmsdrm = kmsdrm || e == "SDL_VIDEODRIVER=kmsdrm";
  EXPECT_TRUE(kmsdrm);
}

TEST(ServiceUnit, SystemdReadsItWithoutAComplaint) {
  if (test::run_command("command -v systemd-analyze").exit_code != 0) {
    GTEST_SKIP() << "no systemd-analyze here; the keys are checked above";
  }
  // The installed path does not exist here: the built binary stands in.
  test::ScratchDir dir;
  std::string text = test::read_file(test::source_path(kUnit));
  const std::string installed = "/usr/local/bin/stfx";
  text.replace(text.find(installed), installed.size(), STFX_CLI);
  const std::string copy = dir.file("stfx.service");
  test::write_file(copy, text);
  const auto result =
      test::run_command("cd '" + dir.path().string() + "' && systemd-analyze verify --man=no '" + copy + "'");
  if (result.output.find("Failed to connect") != std::string::npos ||
      result.output.find("System has not been booted with systemd") != std::string::npos) {
    GTEST_SKIP() << "systemd-analyze cannot verify here: " << result.output;
  }
  EXPECT_EQ(result.exit_code, 0) << result.output;
  // verify only warns about unknown keys and bad values: any output is a finding.
  EXPECT_EQ(result.output, "") << result.output;
}

}  // namespace
}  // namespace stfx
