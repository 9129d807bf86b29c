#include "reference_decoder.hpp"

#include <exception>
#include <utility>

#include "arm_msgs/refusal_t.hpp"

namespace arm::controller {

ReferenceDecoder::ReferenceDecoder(std::string robot, std::vector<std::string> joint_names,
                                   std::size_t capacity, std::function<void()> before_job)
    : robot_(std::move(robot)),
      joint_names_(std::move(joint_names)),
      capacity_(capacity),
      before_job_(std::move(before_job)),
      thread_([this] { loop(); }) {}

ReferenceDecoder::~ReferenceDecoder() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool ReferenceDecoder::submit(Job job) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (outstanding_ >= capacity_) return false;
    ++outstanding_;
    waiting_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

std::optional<ReferenceDecoder::Done> ReferenceDecoder::take() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (done_.empty()) return std::nullopt;
  Done d = std::move(done_.front());
  done_.pop_front();
  --outstanding_;
  return d;
}

std::size_t ReferenceDecoder::outstanding() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return outstanding_;
}

void ReferenceDecoder::loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !waiting_.empty(); });
      if (stop_) return;
      job = std::move(waiting_.front());
      waiting_.pop_front();
    }
    if (before_job_) before_job_();
    Done d{std::move(job.channel), job.generation, ReferenceRefusal{}};
    try {
      d.result = prepare_reference(job.bytes.data(), static_cast<int>(job.bytes.size()), robot_,
                                   joint_names_);
    } catch (const std::exception& e) {  // bad_alloc: refused like a message that cannot be held
      d.result = ReferenceRefusal{0, -1, arm_msgs::refusal_t::REASON_DECODE_FAILED, "",
                                  std::string("could not decode it: ") + e.what()};
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    done_.push_back(std::move(d));
  }
}

}  // namespace arm::controller
