// The controller's reference-decoding thread (realtime mode): a multi-megabyte ARM_REFERENCE
// (the Panda's 21,000 knots are 3.8 MB) took 14-230 ms to decode and check, and in the LCM
// handler that time was a gap in the command stream long enough to trip the plant's 0.1 s
// watchdog. The handler copies the bytes and submits them here; prepare_reference runs on this
// thread; the node takes the results at its next cycle, in submission order, and applies them
// as the handler would have (ControllerCore::apply_reference). Lockstep keeps decoding in the
// handler, so that a run repeats bit for bit.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "reference_input.hpp"

namespace arm::controller {

class ReferenceDecoder {
 public:
  struct Job {
    std::string channel;
    std::vector<std::uint8_t> bytes;
    std::uint64_t generation = 0;  ///< the node's reference generation when it arrived
  };
  struct Done {
    std::string channel;
    std::uint64_t generation = 0;
    ReferenceResult result;
  };

  /// `capacity`: jobs waiting or in progress at most (submit() refuses more); `before_job`: run
  /// on the thread before each job (a test holds the thread there; empty in the node).
  ReferenceDecoder(std::string robot, std::vector<std::string> joint_names, std::size_t capacity,
                   std::function<void()> before_job = {});
  ~ReferenceDecoder();
  ReferenceDecoder(const ReferenceDecoder&) = delete;
  ReferenceDecoder& operator=(const ReferenceDecoder&) = delete;

  /// Queues a job; false (and nothing queued) when `capacity` jobs are already waiting or in
  /// progress.
  bool submit(Job job);
  /// The oldest finished result, if any; never blocks.
  std::optional<Done> take();
  /// Jobs submitted and not yet taken.
  [[nodiscard]] std::size_t outstanding() const;
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

 private:
  void loop();

  const std::string robot_;
  const std::vector<std::string> joint_names_;
  const std::size_t capacity_;
  const std::function<void()> before_job_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> waiting_;
  std::deque<Done> done_;
  std::size_t outstanding_ = 0;
  bool stop_ = false;
  std::thread thread_;  // last: it starts after every member above exists
};

}  // namespace arm::controller
