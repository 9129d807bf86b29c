// The arm-planner node: subscribes to <prefix>/PLANNER_REQUEST, <prefix>/ARM_STATE,
// <prefix>/CONTROLLER_STATUS and (supervisor on) <prefix>/ARM_STALL on an lcm::LCM it is given,
// checks the counts and decodes, hands each message to its PlannerCore (planner_core.hpp: every
// decision, plan and re-send) and publishes what the core puts out: <prefix>/PLAN_STATUS,
// <prefix>/ARM_OBJECTIVE, <prefix>/ARM_REFERENCE, <prefix>/CONTROLLER_SELECT, <prefix>/REFUSAL
// and <prefix>/SUPERVISOR. All work happens in LCM handlers (a plan blocks the handler for its
// time), so tests put it on the memq:// instance of the other nodes.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "planner_core.hpp"

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::planner {

class PlannerNode {
 public:
  /// Throws std::invalid_argument for bad options (the message says which).
  PlannerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
              const PlannerNodeOptions& options);
  ~PlannerNode();
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;

  int run();  ///< handles messages until request_stop(); 0, or 3 on a bus failure
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] const PlannerNodeCounters& counters() const { return core_->counters(); }
  [[nodiscard]] const PlannerCore& core() const { return *core_; }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;

 private:
  class Publisher;  // the core's outputs onto the bus
  void on_request(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_stall(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  std::unique_ptr<Publisher> publisher_;
  std::unique_ptr<PlannerCore> core_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::atomic<bool> stop_{false};
};

}  // namespace arm::planner
