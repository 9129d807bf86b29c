// libFuzzer harness for the robot file loader (model::load_robot): the input is a robot file
// (YAML). It sits beside copies of the shipped URDFs and DH table, so `model: {urdf: ...}` and
// `model: {dh: ...}` resolve and the loader gets past the model to the actuators.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "arm/model/loaders.hpp"
#include "fuzz_files.hpp"

namespace {
void copy_shipped_models() {
  namespace fs = std::filesystem;
  static const bool done = [] {
    const fs::path robots = fs::path(ARM_SHARE_DIR) / "robots";
    for (const auto& e : fs::directory_iterator(robots)) {
      const auto name = e.path().filename().string();
      if (e.path().extension() == ".urdf" || name.find("_dh.yaml") != std::string::npos)
        fs::copy_file(e.path(), arm::fuzz::scratch_dir() / name,
                      fs::copy_options::overwrite_existing);
    }
    return true;
  }();
  (void)done;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  copy_shipped_models();
  const auto path = arm::fuzz::write_input("fuzz_robot.yaml", data, size);
  arm::fuzz::expect_only<arm::model::ModelError>(
      "load_robot", [&] { (void)arm::model::load_robot(path.string(), {}); });
  return 0;
}
