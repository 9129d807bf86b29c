// The bus as the page sees it: messages of one arm go in (raw, as the bus or a log has them),
// page JSON comes out. Events (status, refusals, plans, references, tasks) are queued one by
// one; the stream messages (ARM_STATE at up to 1 kHz, LYAPUNOV) keep only their newest, which
// drain() converts, so the page gets at most one state per frame whatever the bus rate. A state
// carries the body frames (forward kinematics) and the joint error q - q_d against the
// controller's active reference. Thread-safe: the bus thread ingests, the sender drains, the
// server's threads read newest_state() and hello().
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arm_geometry.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"

namespace arm::viewer {

class Feed {
 public:
  /// geometry may be null (robot unknown): states then have no frames.
  explicit Feed(std::unique_ptr<ArmGeometry> geometry);

  /// One message of channel `name` (the part after the prefix, e.g. "ARM_STATE"); channels the
  /// page does not show are ignored; one that does not decode is counted (malformed()).
  void ingest(const std::string& name, const void* data, int size);

  /// {"type": "batch", "items": [...]}: the queued events, then the newest state and report
  /// if new since the last drain; null when there is nothing.
  nlohmann::json drain();

  /// The page JSON of one state (as drain() makes it), for replay's history.
  nlohmann::json state_sample(const arm_msgs::arm_state_t& s);

  /// What a page that connects now needs: the newest status, task, trajectory, plan status,
  /// state and report (a "batch"), so it shows the system at once.
  nlohmann::json snapshot();

  /// Forget everything (replay seeks back).
  void clear();

  [[nodiscard]] std::optional<arm_msgs::arm_state_t> newest_state() const;
  [[nodiscard]] nlohmann::json robot_description() const;
  [[nodiscard]] long malformed() const;
  [[nodiscard]] long ingested() const;
  /// ARM_REFERENCE re-sends (a trajectory already held, same sender, id and version) skipped
  /// before decoding.
  [[nodiscard]] long resends_skipped() const;

 private:
  nlohmann::json state_locked(const arm_msgs::arm_state_t& s);
  nlohmann::json report_locked() const;
  nlohmann::json joint_error_locked(const arm_msgs::arm_state_t& s);
  void event_locked(nlohmann::json j, const char* sticky_key);

  mutable std::mutex mutex_;
  std::unique_ptr<ArmGeometry> geometry_;
  std::vector<nlohmann::json> events_;
  std::map<std::string, nlohmann::json> sticky_;  // newest status, task, trajectory, plan
  std::optional<arm_msgs::arm_state_t> state_;
  std::optional<arm_msgs::lyapunov_report_t> lyapunov_;
  std::optional<arm_msgs::controller_status_t> status_;
  std::map<std::int64_t, arm_msgs::reference_trajectory_t> references_;  // by trajectory_id
  double lyapunov_t_ = 0.0;  // [s sim] of the newest state when the report came
  bool state_new_ = false, lyapunov_new_ = false;
  long malformed_ = 0, ingested_ = 0, resends_skipped_ = 0;
};

}  // namespace arm::viewer
