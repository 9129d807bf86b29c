// libFuzzer harness for the scenario loader (launch::load_scenario): the input is a scenario
// file (YAML) naming a shipped robot. Every line of it is also offered to parse_gain, the
// "name=value" gain syntax of the command lines.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "arm/launch/scenario.hpp"
#include "fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = arm::fuzz::write_input("fuzz_scenario.yaml", data, size);
  arm::fuzz::expect_only<arm::launch::ScenarioError>(
      "load_scenario", [&] { (void)arm::launch::load_scenario(path.string()); });
  std::istringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  std::string line;
  arm::controller::ParameterValues values;
  while (std::getline(lines, line)) {
    arm::fuzz::expect_none("parse_gain", [&] { (void)arm::launch::parse_gain(line, values); });
  }
  return 0;
}
