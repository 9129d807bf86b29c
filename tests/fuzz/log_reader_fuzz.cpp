// libFuzzer harness for armlog's log reader: the input is an LCM event log (lcm-logger format).
// Read as armlog reads it, stopping at damage and with --skip-damaged, each event's payload
// classified against its channel's type and decoded by the field accessor csv and plot use.
#include <cstddef>
#include <cstdint>

#include "fuzz_files.hpp"
#include "log_reader.hpp"
#include "message_types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = arm::fuzz::write_input("fuzz.lcmlog", data, size);
  for (const bool skip : {false, true}) {
    arm::fuzz::expect_only<arm::armlog::InputError>("LogReader", [&] {
      arm::armlog::LogReader reader(path.string(), skip);
      arm::armlog::Event e;
      while (reader.next(e)) {
        const auto c = arm::armlog::classify(e.channel, e.data.data(), e.data.size());
        if (c.type == nullptr || !c.problem.empty()) continue;
        if (auto a = arm::armlog::make_accessor(c.type->name)) {
          if (a->decode(e.data.data(), e.data.size())) {
            for (std::size_t i = 0; i < a->field_names().size(); ++i)
              (void)arm::armlog::to_text(a->get(i));
          }
        }
      }
      for (const auto& d : reader.damage()) (void)arm::armlog::describe(reader.path(), d);
    });
  }
  return 0;
}
