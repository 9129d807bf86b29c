// One libFuzzer harness per arm_msgs type: built once per messages/*.lcm file with
// ARM_FUZZ_TYPE set to the type's name and ARM_FUZZ_HEADER to its header
// (tests/fuzz/CMakeLists.txt). The input is one packet as a node would receive it on the type's
// channel.
#include <cstddef>
#include <cstdint>

#include "arm/messages/decode.hpp"
#include "message_paths.hpp"

#define ARM_FUZZ_STR2(x) #x
#define ARM_FUZZ_STR(x) ARM_FUZZ_STR2(x)
#include ARM_FUZZ_HEADER  // "arm_msgs/<type>.hpp", set with ARM_FUZZ_TYPE

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* type = ARM_FUZZ_STR(ARM_FUZZ_TYPE);
#if ARM_FUZZ_MODEL_PATH
  (void)arm::fuzz::receive_model_message(type, data, size);
#endif
  if (!arm::fuzz::receive_message(type, data, size)) {
    // A type without a receive path here (a new messages/*.lcm file): what every node starts
    // with. A type with arrays needs a count check before this; add its path to message_paths.
    if (size <= arm::fuzz::kMaxPacket)
      (void)arm::messages::decode<arm_msgs::ARM_FUZZ_TYPE>(data, static_cast<int>(size));
  }
  return 0;
}
