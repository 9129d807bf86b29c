// A path in the temporary directory that belongs to this test process alone.
//
// ctest runs every GoogleTest case of an executable as its own process, two at a time on two
// cores, and the normal and sanitized trees may run the same cases; a fixed name would let one
// process truncate a file another is reading (a SIGBUS in the reader when the file is mapped).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace arm::test {

// temp_directory_path() / (stem + "." + pid + extension), e.g. unique_temp_path("run", ".lcm").
inline std::filesystem::path unique_temp_path(const std::string& stem,
                                              const std::string& extension = "") {
  return std::filesystem::temp_directory_path() /
         (stem + "." + std::to_string(::getpid()) + extension);
}

}  // namespace arm::test
