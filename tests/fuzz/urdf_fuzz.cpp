// libFuzzer harness for the URDF loader (model::load_urdf_string): the input is a URDF document.
// urdfdom parses the XML; the harness exercises what the loader builds from it (fixed-joint
// merging, inertia checks, end-effector lookup).
#include <cstddef>
#include <cstdint>
#include <string>

#include "arm/model/loaders.hpp"
#include "fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  arm::fuzz::expect_only<arm::model::ModelError>(
      "load_urdf_string", [&] { (void)arm::model::load_urdf_string(xml, "", "fuzz.urdf"); });
  return 0;
}
