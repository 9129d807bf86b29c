#include "provenance.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "arm/messages/node_support.hpp"

namespace arm::launch {

namespace {

std::string read_bytes(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(
        fmt::format("provenance: cannot read the {} '{}'", what, path.string()));
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string absolute_path(const std::filesystem::path& p) {
  std::error_code ec;
  const auto a = std::filesystem::absolute(p, ec);
  return (ec ? p : a.lexically_normal()).string();
}

}  // namespace

BuildInfo build_info() { return {ARM_PROJECT_VERSION, ARM_SOURCE_REVISION, ARM_BUILD_TYPE}; }

std::string sha256_hex(std::string_view bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int n = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md.data(), &n, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("provenance: SHA-256 failed (libcrypto)");
  }
  std::string hex;
  hex.reserve(2 * static_cast<std::size_t>(n));
  for (unsigned int i = 0; i < n; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}

arm_msgs::provenance_t make_provenance(const Scenario& s, const std::string& writer,
                                       const std::string& run_mode, std::int64_t sender_id) {
  const BuildInfo b = build_info();
  arm_msgs::provenance_t m{};
  m.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                std::chrono::system_clock::now().time_since_epoch())
                .count();
  m.sender_id = sender_id;
  m.seq = 0;
  m.writer = writer;
  m.run_mode = run_mode;
  m.project_version = b.project_version;
  m.source_revision = b.source_revision;
  m.build_type = b.build_type;
  m.scenario_name = s.name;
  m.scenario_path = absolute_path(s.file);
  m.scenario_text = read_bytes(s.file, "scenario file");
  m.scenario_sha256 = sha256_hex(m.scenario_text);
  const model::RobotDescription& r = s.robot_description;
  m.robot_name = r.model.name;
  m.robot_path = absolute_path(r.file);
  m.robot_text = read_bytes(r.file, "robot file");
  m.robot_sha256 = sha256_hex(m.robot_text);
  m.actuators_assumed = r.actuators_assumed ? 1 : 0;
  const std::filesystem::path description =
      r.description_file.empty() ? r.file : r.description_file;
  m.description_path = absolute_path(description);
  m.description_sha256 = description == r.file
                             ? m.robot_sha256
                             : sha256_hex(read_bytes(description, "robot's model file"));
  return m;
}

std::string provenance_channel(const Scenario& s) { return s.channel_prefix() + "/PROVENANCE"; }

void write_provenance(logger::BusLog& log, const Scenario& s, const std::string& writer,
                      const std::string& run_mode) {
  const arm_msgs::provenance_t m =
      make_provenance(s, writer, run_mode, messages::random_session_id());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size()))
    throw std::runtime_error("provenance: the message does not encode");
  if (!log.write(provenance_channel(s), bytes.data(), bytes.size())) {
    throw std::runtime_error(
        fmt::format("provenance: cannot write the first event of '{}'", log.path()));
  }
}

}  // namespace arm::launch
