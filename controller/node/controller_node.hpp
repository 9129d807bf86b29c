// The arm-controller node: subscribes to <prefix>/ARM_STATE, <prefix>/CONTROLLER_SELECT,
// <prefix>/ARM_REFERENCE, <prefix>/ARM_OBJECTIVE and <prefix>/PLANT_PAYLOAD on an lcm::LCM it is
// given, checks the counts and decodes, hands each message to its ControllerCore (which decides
// everything) and publishes what the core produces: <prefix>/ARM_COMMAND (one per state; a
// lockstep re-send gets the cached bytes), <prefix>/CONTROLLER_STATUS, <prefix>/LYAPUNOV,
// <prefix>/ARM_STALL, <prefix>/PARAMETER_ESTIMATE and <prefix>/REFUSAL. All the work happens in
// the LCM handlers, so a test can put it on the same memq:// instance as a PlantNode and let the
// plant's run() dispatch both; main() calls run() (which also watches the state timeout).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "arm/controller/law_switch.hpp"
#include "arm/model/loaders.hpp"
#include "controller_core.hpp"
#include "controller_options.hpp"

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::controller {

class ControllerNode {
 public:
  /// Throws std::invalid_argument for bad options (message says what to change) or if the
  /// initial law is refused (the refusal reason).
  ControllerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                 const ControllerNodeOptions& options);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Handles messages until request_stop(); publishes the status at its period on wall time in
  /// realtime and watches the state timeout. Returns 0, or 3 on a bus failure.
  int run();
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  /// Realtime bookkeeping without blocking: the state timeout and the periodic status. run()
  /// calls it; a test driving the node from another loop may call it too.
  void poll() { core_->poll(); }

  [[nodiscard]] const ControllerCore& core() const { return *core_; }
  [[nodiscard]] const LawSwitch& law_switch() const { return core_->law_switch(); }
  [[nodiscard]] const ControllerNodeCounters& counters() const { return core_->counters(); }
  [[nodiscard]] std::int64_t session() const { return core_->session(); }
  [[nodiscard]] bool stale() const { return core_->stale(); }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;

 private:
  class BusPublisher;

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_select(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_reference(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_payload(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  std::unique_ptr<BusPublisher> publisher_;
  std::unique_ptr<ControllerCore> core_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::atomic<bool> stop_{false};
};

}  // namespace arm::controller
