// For the file-loader harnesses: the loaders take paths, so each input is written to a file in a
// per-process scratch directory first, and what a loader throws is checked against its contract
// (its own error type with a message; anything else escaping is a finding).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

namespace arm::fuzz {

/// A scratch directory for this process (removed at exit), in /dev/shm when there is one.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path base =
        fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("arm_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to scratch_dir()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

/// Runs f(); an exception of type Expected must carry a message; any other exception aborts
/// (libFuzzer then saves the input as a crash).
template <typename Expected, typename F>
void expect_only(const char* what, F&& f) {
  try {
    f();
  } catch (const Expected& e) {
    if (std::string(e.what()).empty()) {
      std::fprintf(stderr, "%s: %s with an empty message\n", what, typeid(e).name());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: escaped %s: %s\n", what, typeid(e).name(), e.what());
    std::abort();
  }
}

/// Runs f(), which must not throw at all.
template <typename F>
void expect_none(const char* what, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: escaped %s: %s\n", what, typeid(e).name(), e.what());
    std::abort();
  }
}

}  // namespace arm::fuzz
