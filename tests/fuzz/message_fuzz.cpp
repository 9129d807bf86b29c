// One libFuzzer harness per arm_msgs type: built once per messages/*.lcm file with
// ARM_FUZZ_TYPE set to the type's name and ARM_FUZZ_HEADER to its header
// (tests/fuzz/CMakeLists.txt). The input is one packet as a node would receive it on the type's
// channel. armlog's verdict on the packet must be the nodes': one it calls well formed decodes
// (it once judged task_objective_t and planner_request_t by their header alone).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "arm/messages/decode.hpp"
#include "message_paths.hpp"
#include "message_types.hpp"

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
  if (const auto* t = arm::armlog::type_by_name(type);
      t != nullptr && size <= arm::fuzz::kMaxPacket) {
    const auto c = arm::armlog::classify("fuzz/" + std::string(t->channel_suffix), data, size);
    if (c.type == t && c.problem.empty() &&
        !arm::messages::decode<arm_msgs::ARM_FUZZ_TYPE>(data, static_cast<int>(size))) {
      std::fprintf(stderr, "armlog calls a %s well formed that does not decode\n", type);
      std::abort();
    }
  }
  return 0;
}
