// libFuzzer harness for the Denavit-Hartenberg table loader (model::load_dh_file), which a robot
// file's `model: {dh: ...}` reads: the input is a DH table (YAML).
#include <cstddef>
#include <cstdint>

#include "arm/model/loaders.hpp"
#include "fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = arm::fuzz::write_input("fuzz_dh.yaml", data, size);
  arm::fuzz::expect_only<arm::model::ModelError>("load_dh_file",
                                                 [&] { (void)arm::model::load_dh_file(path); });
  return 0;
}
