#include "arm/messages/message_auth.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <sys/stat.h>

#include <cctype>
#include <fstream>
#include <iterator>
#include <sstream>

namespace arm::messages {
namespace {

constexpr std::string_view kDomain = "arm-sim mac v1";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::variant<AuthKey, std::string> load_auth_key(const std::string& path) {
  const std::string where = "key file " + path + ": ";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return where + "does not exist or cannot be read";
  if (!S_ISREG(st.st_mode)) return where + "is not a regular file";
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    return where + "is readable by group or others; run chmod 600 on it";
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return where + "cannot be opened";
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!text.empty() && text.back() == '\n') text.pop_back();
  AuthKey key;
  if (text.size() != 2 * key.bytes.size()) {
    std::ostringstream msg;
    msg << where << "holds " << text.size() << " characters; a key is exactly "
        << 2 * key.bytes.size() << " hex digits (make one with: openssl rand -hex 32)";
    return msg.str();
  }
  for (std::size_t i = 0; i < key.bytes.size(); ++i) {
    const int hi = hex_value(text[2 * i]);
    const int lo = hex_value(text[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      std::ostringstream msg;
      msg << where << "character " << (hi < 0 ? 2 * i + 1 : 2 * i + 2) << " is not a hex digit";
      return msg.str();
    }
    key.bytes[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return key;
}

std::array<std::uint8_t, kMacBytes> message_mac(const AuthKey& key, std::string_view channel,
                                                const std::uint8_t* data, std::size_t size) {
  // The domain and channel are NUL-terminated, so (channel, message) pairs cannot be shifted
  // into one another.
  std::vector<std::uint8_t> input;
  input.reserve(kDomain.size() + channel.size() + 2 + size);
  input.insert(input.end(), kDomain.begin(), kDomain.end());
  input.push_back(0);
  input.insert(input.end(), channel.begin(), channel.end());
  input.push_back(0);
  input.insert(input.end(), data, data + size);
  std::array<std::uint8_t, kMacBytes> tag{};
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.bytes.data(), static_cast<int>(key.bytes.size()), input.data(),
       input.size(), tag.data(), &length);
  return tag;
}

bool tags_equal(const std::uint8_t* a, const std::uint8_t* b, std::size_t size) {
  return CRYPTO_memcmp(a, b, size) == 0;
}

const char* describe(AuthResult r) {
  switch (r) {
    case AuthResult::kOk:
      return "authenticated";
    case AuthResult::kUnsigned:
      return "unsigned (authentication is on for this robot: sign with its key)";
    case AuthResult::kWrongLength:
      return "malformed tag (mac_length must be 0 or 32 and match mac[])";
    case AuthResult::kMismatch:
      return "tag does not match (forged, altered in transit, wrong channel or another key)";
  }
  return "unknown";
}

}  // namespace arm::messages
