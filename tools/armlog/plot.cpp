// Kept whole: run_plot reads the log once and writes one gnuplot script from what it read.
// armlog plot: PNG and SVG figures after a run, drawn by gnuplot (Debian's gnuplot-nox) from data
// files and a script that armlog writes next to the figures (so a person can re-run or edit them).
// Every panel of every figure shares the time axis of the run and the same left and right margins,
// so the panels of a figure line up whatever their legends hold.
#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "commands.hpp"
#include "common.hpp"

extern char** environ;  // NOLINT(readability-redundant-declaration): for posix_spawnp

namespace arm::armlog {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Row {
  double t = 0.0;
  std::vector<double> v;
};

struct Swap {
  double t = 0.0;
  std::string law;
};

// Which test of the controller node made a LYAPUNOV report CERT_VIOLATED. The node runs the V'
// test (LyapunovMonitor, whose reason starts "V' measured") before the envelope test (|e| above
// error_bound), and names the one that fired in `reason`.
enum class ViolationKind { kVdot = 1, kEnvelope = 2, kOther = 3 };

struct Violation {
  double t = 0.0;
  double vdot_measured = kNaN, error_norm = kNaN, v = kNaN;
  ViolationKind kind = ViolationKind::kOther;
  std::string reason;
};

ViolationKind violation_kind(const arm_msgs::lyapunov_report_t& m) {
  if (m.reason.rfind("V' ", 0) == 0) return ViolationKind::kVdot;
  if (std::isfinite(m.error_bound) && m.error_norm > m.error_bound) return ViolationKind::kEnvelope;
  return ViolationKind::kOther;
}

// One law's stretch of LYAPUNOV reports: V is the law's own function (its unit in v_unit), so the
// V curve breaks where the law changes.
struct LawSpan {
  std::string law, unit;
  std::size_t first = 0;  // index into PrefixData::lyapunov
};

struct PrefixData {
  std::optional<std::int64_t> t0;  // [us] first state's utime
  int n = 0;
  std::vector<std::string> joint_names;  // arm_state_t.joint_names of the first state
  std::vector<Row> q, qd, tau_applied, commands, lyapunov, reference;
  std::vector<Row> desired;  // per LYAPUNOV report: q_d, qd_d, q - q_d, qd - qd_d (NaN if unknown)
  std::vector<LawSpan> spans;
  std::map<std::int64_t, std::size_t> state_by_seq;  // arm_state_t.seq -> index into q
  std::vector<Row> estimate;  // per PARAMETER_ESTIMATE: p-hat, truth, then error_norm
  std::vector<std::string> estimate_names, estimate_units;
  std::string estimate_law;
  std::vector<bool> estimate_adapted;
  std::vector<Swap> swaps;
  std::vector<Violation> violations;  // every CERT_VIOLATED report, never decimated
  std::map<std::int64_t, std::pair<std::int64_t, std::string>> status_by_sender;  // swaps, law
  std::optional<std::vector<Row>> pending_reference;  // knots waiting for their start time
  std::int64_t last_state_seq = -1, last_state_sender = 0;
  double t_end = 0.0;
};

double seconds(const PrefixData& d, std::int64_t utime) {
  return static_cast<double>(utime - d.t0.value_or(utime)) * 1e-6;
}

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : "NaN"; }

void write_rows(const std::filesystem::path& file, const std::vector<Row>& rows,
                std::size_t max_points) {
  std::ofstream f(file);
  if (!f) throw InputError(fmt::format("cannot write '{}'", file.string()));
  const std::size_t stride =
      rows.size() > max_points ? (rows.size() + max_points - 1) / max_points : 1;
  for (std::size_t i = 0; i < rows.size(); i += stride) {
    f << num(rows[i].t);
    for (double x : rows[i].v) f << ' ' << num(x);
    f << '\n';
  }
}

std::string safe_name(const std::string& prefix) {
  std::string s = prefix;
  for (char& c : s) {
    if (c == '/') c = '_';
  }
  return s;
}

std::string gp_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

void write_violations(const std::filesystem::path& file, const std::vector<Violation>& rows) {
  std::ofstream f(file);
  if (!f) throw InputError(fmt::format("cannot write '{}'", file.string()));
  f << "# t [s], vdot_measured, error_norm, v, test (1 V', 2 envelope, 3 other)\n";
  for (const Violation& r : rows) {
    f << num(r.t) << ' ' << num(r.vdot_measured) << ' ' << num(r.error_norm) << ' ' << num(r.v)
      << ' ' << static_cast<int>(r.kind) << '\n';
  }
}

struct KindStyle {
  ViolationKind kind;
  const char* name;
  const char* style;
};
constexpr KindStyle kKindStyles[] = {
    {ViolationKind::kVdot, "V' test", "pt 2 ps 1.2 lc rgb \"#d62728\""},
    {ViolationKind::kEnvelope, "envelope test", "pt 8 ps 1.2 lc rgb \"#ff00ff\""},
    {ViolationKind::kOther, "other", "pt 6 ps 1.2 lc rgb \"#ff7f0e\""},
};

std::size_t count_kind(const std::vector<Violation>& v, ViolationKind k) {
  return static_cast<std::size_t>(
      std::count_if(v.begin(), v.end(), [k](const Violation& x) { return x.kind == k; }));
}

// ", <file> using 1:(<test> ? column(<col>) : 1/0) with points ... title ..." for each kind of
// violation present: the CERT_VIOLATED reports marked at their value of the panel's quantity.
std::string violation_series(const std::vector<Violation>& v, const std::string& file, int col) {
  std::string out;
  for (const KindStyle& k : kKindStyles) {
    const std::size_t count = count_kind(v, k.kind);
    if (count == 0) continue;
    out += fmt::format(", {} using 1:(column(5) == {} ? column({}) : 1/0) with points {} title {}",
                       file, static_cast<int>(k.kind), col, k.style,
                       gp_string(fmt::format("CERT_VIOLATED, {} ({})", k.name, count)));
  }
  return out;
}

// Every panel's plot area spans the same part of the figure's width ([screen] fractions), so the
// panels line up on one time axis whatever their tick labels and legends (outside, on the right).
constexpr double kLeftMargin = 0.08;
constexpr double kRightMargin = 0.75;

struct Figure {
  std::string name, title;
  std::vector<std::string> panels;  // gnuplot commands ending in one plot each
};

// Whether columns [col, col + count) of rows [first, last) hold a finite value: gnuplot warns on
// a series without one, so such series are left out.
bool has_finite(const std::vector<Row>& rows, std::size_t col, int count = 1, std::size_t first = 0,
                std::size_t last = std::numeric_limits<std::size_t>::max()) {
  last = std::min(last, rows.size());
  for (std::size_t i = first; i < last; ++i) {
    for (std::size_t c = col; c < col + static_cast<std::size_t>(count) && c < rows[i].v.size();
         ++c) {
      if (std::isfinite(rows[i].v[c])) return true;
    }
  }
  return false;
}

// Whether a parameter estimate entry has anything to show: its estimate (column `est`) or its
// truth (`truth`) changes, or they differ. The others (e.g. the products of inertia of a planar
// arm, zero throughout) are left out of the figure and named in its title's count.
bool moves(const std::vector<Row>& rows, std::size_t est, std::size_t truth) {
  if (rows.empty()) return false;
  const double e0 = rows.front().v[est], p0 = rows.front().v[truth];
  for (const Row& r : rows) {
    const double e = r.v[est], p = r.v[truth];
    if (e != e0 || (std::isfinite(p) && (p != p0 || p != e))) return true;
  }
  return false;
}

// lyapunov.dat: one data block (two blank lines apart) per law span, each decimated alike.
void write_lyapunov(const std::filesystem::path& file, const std::vector<Row>& rows,
                    const std::vector<LawSpan>& spans, std::size_t max_points) {
  std::ofstream f(file);
  if (!f) throw InputError(fmt::format("cannot write '{}'", file.string()));
  const std::size_t stride =
      rows.size() > max_points ? (rows.size() + max_points - 1) / max_points : 1;
  for (std::size_t s = 0; s < spans.size(); ++s) {
    const std::size_t end = s + 1 < spans.size() ? spans[s + 1].first : rows.size();
    if (s > 0) f << "\n\n";
    for (std::size_t i = spans[s].first; i < end; i += stride) {
      f << num(rows[i].t);
      for (double x : rows[i].v) f << ' ' << num(x);
      f << '\n';
    }
  }
}

bool all_positive(const std::vector<Row>& rows, std::size_t col) {
  bool any = false;
  for (const Row& r : rows) {
    const double x = r.v[col];
    if (!std::isfinite(x)) continue;
    if (x <= 0.0) return false;
    any = true;
  }
  return any;
}

// Runs `program script` with its standard error into `err_file`.
int run_program(const std::string& program, const std::string& script,
                const std::string& err_file) {
  std::vector<std::string> args = {program, script};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw InputError(fmt::format(
        "cannot run '{}' ({}): install gnuplot-nox (tools/setup.sh installs it) or pass "
        "--gnuplot PATH",
        program, std::strerror(rc)));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int run_plot(const PlotOptions& o, std::ostream& out, std::ostream& err) {
  // The joints' torque limits, as the plant applies them: the actuator's limit, else the
  // joint's effort limit (infinite: none drawn).
  std::vector<double> tau_max;
  if (!o.robot.empty()) {
    model::RobotDescription robot;
    try {
      robot = model::load_robot(o.robot, model::robot_search_path(o.robots_dir));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("--robot {}: {}", o.robot, e.what()));
    }
    for (int i = 0; i < robot.model.dof(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      const double joint = robot.model.bodies[u].joint.effort_limit;
      tau_max.push_back(
          u < robot.actuators.size() ? robot.actuators[u].limits.torque.value_or(joint) : joint);
    }
  }
  std::map<std::string, PrefixData> data;
  auto prefix_of = [](const std::string& channel) {
    const std::size_t slash = channel.rfind('/');
    return slash == std::string::npos ? std::string() : channel.substr(0, slash);
  };
  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "plot", true},
      [&](const Event& e, const Classified& c) {
        if (c.type == nullptr || !c.problem.empty()) return true;
        const std::string prefix = prefix_of(e.channel);
        if (!o.prefix.empty() && prefix != o.prefix) return true;
        const int size = static_cast<int>(e.data.size());
        const std::string_view type = c.type->name;
        if (type == "arm_state_t") {
          const auto s = messages::decode<arm_msgs::arm_state_t>(e.data.data(), size);
          if (!s) return true;
          PrefixData& d = data[prefix];
          if (s->sender_id == d.last_state_sender && s->seq <= d.last_state_seq) return true;
          d.last_state_sender = s->sender_id;
          d.last_state_seq = s->seq;
          if (!d.t0) d.t0 = s->utime;
          d.n = std::max(d.n, s->num_joints);
          if (d.joint_names.empty()) d.joint_names = s->joint_names;
          const double t = seconds(d, s->utime);
          d.t_end = std::max(d.t_end, t);
          d.state_by_seq[s->seq] = d.q.size();
          d.q.push_back({t, s->q});
          d.qd.push_back({t, s->qd});
          d.tau_applied.push_back({t, s->tau_applied});
          if (d.pending_reference) {
            for (Row& k : *d.pending_reference) {
              k.t += t;
              d.reference.push_back(std::move(k));
            }
            d.pending_reference.reset();
          }
        } else if (!data.count(prefix) && type != "reference_trajectory_t") {
          return true;  // nothing before the first state has a time axis
        } else if (type == "arm_command_t") {
          const auto m = messages::decode<arm_msgs::arm_command_t>(e.data.data(), size);
          if (!m) return true;
          PrefixData& d = data[prefix];
          std::vector<double> v = m->value;
          if (m->armed == 0) v.assign(v.size(), kNaN);
          d.commands.push_back({seconds(d, m->utime), std::move(v)});
        } else if (type == "lyapunov_report_t") {
          const auto m = messages::decode<arm_msgs::lyapunov_report_t>(e.data.data(), size);
          if (!m) return true;
          PrefixData& d = data[prefix];
          const double t = seconds(d, m->utime);
          if (d.spans.empty() || d.spans.back().law != m->law_name ||
              d.spans.back().unit != m->v_unit)
            d.spans.push_back({m->law_name, m->v_unit, d.lyapunov.size()});
          // The V' test's excess over its bound (positive where it fired), for the log axis.
          const double bound =
              (std::isfinite(m->vdot_predicted) ? m->vdot_predicted : 0.0) + m->vdot_tolerance;
          d.lyapunov.push_back(
              {t,
               {m->v, m->vdot_measured, m->vdot_predicted, m->error_norm, m->error_bound,
                static_cast<double>(m->status), m->vdot_measured - bound}});
          // Per-joint errors against the reference the law was given (q_desired), at the state
          // the report evaluates.
          const int n = d.n;
          std::vector<double> row(4 * static_cast<std::size_t>(n), kNaN);
          const auto state = d.state_by_seq.find(m->state_seq);
          for (int j = 0; j < n && j < m->num_joints; ++j) {
            const auto u = static_cast<std::size_t>(j);
            row[u] = m->q_desired[u];
            row[n + u] = m->qd_desired[u];
            if (state != d.state_by_seq.end() && u < d.q[state->second].v.size() &&
                u < d.qd[state->second].v.size()) {
              row[2 * static_cast<std::size_t>(n) + u] = d.q[state->second].v[u] - m->q_desired[u];
              row[3 * static_cast<std::size_t>(n) + u] =
                  d.qd[state->second].v[u] - m->qd_desired[u];
            }
          }
          d.desired.push_back({t, std::move(row)});
          if (m->status == arm_msgs::lyapunov_report_t::CERT_VIOLATED) {
            d.violations.push_back(
                {t, m->vdot_measured, m->error_norm, m->v, violation_kind(*m), m->reason});
          }
        } else if (type == "parameter_estimate_t") {
          const auto m = messages::decode<arm_msgs::parameter_estimate_t>(e.data.data(), size);
          if (!m) return true;
          PrefixData& d = data[prefix];
          if (d.estimate_names.empty()) {
            d.estimate_names = m->names;
            d.estimate_law = m->law_name;
            d.estimate_units = m->units;
            d.estimate_adapted.assign(m->adapted.begin(), m->adapted.end());
          }
          if (m->names != d.estimate_names) return true;  // another law's entries: not this figure
          std::vector<double> v = m->estimate;
          for (double x : m->truth) v.push_back(m->has_truth ? x : kNaN);
          v.push_back(m->has_error_norm ? m->error_norm : kNaN);
          d.estimate.push_back({seconds(d, m->utime), std::move(v)});
        } else if (type == "controller_status_t") {
          const auto m = messages::decode<arm_msgs::controller_status_t>(e.data.data(), size);
          if (!m) return true;
          PrefixData& d = data[prefix];
          auto [it, fresh] = d.status_by_sender.try_emplace(m->sender_id, 0, "");
          if (m->num_swaps != it->second.first || m->active_law != it->second.second) {
            if (!m->active_law.empty() || !fresh)
              d.swaps.push_back(
                  {seconds(d, m->utime), m->active_law.empty() ? "(none)" : m->active_law});
            it->second = {m->num_swaps, m->active_law};
          }
        } else if (type == "reference_trajectory_t") {
          const auto m = messages::decode<arm_msgs::reference_trajectory_t>(e.data.data(), size);
          if (!m) return true;
          PrefixData& d = data[prefix];
          std::vector<Row> knots;
          for (const auto& k : m->knots) knots.push_back({k.t, k.q});
          if (m->start_utime != 0 && d.t0) {
            for (Row& k : knots) {
              k.t += seconds(d, m->start_utime);
              d.reference.push_back(std::move(k));
            }
          } else {
            d.pending_reference = std::move(knots);  // "start now": at the next state
          }
        }
        return true;
      },
      err);

  std::vector<std::string> prefixes;
  for (const auto& [p, d] : data) {
    if (d.t0) prefixes.push_back(p);
  }
  if (prefixes.empty()) {
    throw InputError(fmt::format("no ARM_STATE{} in '{}' to plot",
                                 o.prefix.empty() ? "" : " on " + o.prefix + "/ARM_STATE", o.log));
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec)
    throw InputError(fmt::format("cannot create -o directory '{}': {}", o.out_dir, ec.message()));
  const std::filesystem::path dir(o.out_dir);
  const std::filesystem::path work = dir / "armlog_plot_data";
  std::filesystem::create_directories(work, ec);
  if (ec) throw InputError(fmt::format("cannot create '{}': {}", work.string(), ec.message()));

  std::vector<std::string> written, summaries;
  for (const std::string& p : prefixes) {
    PrefixData& d = data[p];
    const std::string name = prefixes.size() > 1 ? safe_name(p) + "_" : "";
    const auto file = [&](const std::string& what) { return (work / (name + what)).string(); };
    const auto figure_path = [&](const std::string& what, const char* ext) {
      return (dir / (name + what + ext)).string();
    };
    if (!d.reference.empty()) d.reference.push_back({d.t_end, d.reference.back().v});
    write_rows(file("q.dat"), d.q, o.max_points);
    write_rows(file("tau_applied.dat"), d.tau_applied, o.max_points);
    write_rows(file("command.dat"), d.commands, o.max_points);
    write_lyapunov(file("lyapunov.dat"), d.lyapunov, d.spans, o.max_points);
    write_rows(file("desired.dat"), d.desired, o.max_points);
    write_rows(file("reference.dat"), d.reference, o.max_points);
    write_rows(file("estimate.dat"), d.estimate, o.max_points);
    write_violations(file("violations.dat"), d.violations);

    const int n = d.n;
    if (!tau_max.empty() && static_cast<int>(tau_max.size()) != n) {
      throw InputError(fmt::format("--robot {} has {} joints but {}ARM_STATE has {}", o.robot,
                                   tau_max.size(), p.empty() ? "" : p + "/", n));
    }
    std::vector<std::string> joints = d.joint_names;
    if (static_cast<int>(joints.size()) != n) {
      joints.clear();
      for (int j = 0; j < n; ++j) joints.push_back(fmt::format("joint {}", j));
    }
    // One clause per joint with data: `file` column first_col + j, colour j + 1 on every panel.
    const auto per_joint = [&](const std::vector<Row>& rows, const std::string& f, int first_col,
                               const std::string& style, const std::string& suffix) {
      std::string clauses;
      for (int j = 0; j < n; ++j) {
        if (!has_finite(rows,
                        static_cast<std::size_t>(first_col) - 2 + static_cast<std::size_t>(j))) {
          continue;
        }
        clauses += fmt::format("{}{} using 1:{} with {} lc {} title {}",
                               clauses.empty() ? "" : ", ", gp_string(f), first_col + j, style,
                               j + 1, gp_string(joints[static_cast<std::size_t>(j)] + suffix));
      }
      return clauses;
    };

    std::string common;
    common += "set datafile missing \"NaN\"\nset grid\nset key outside right top\n";
    // The same margins on every panel: the plot areas line up and share the time axis.
    common += fmt::format("set lmargin at screen {}\nset rmargin at screen {}\n", kLeftMargin,
                          kRightMargin);
    common += fmt::format("set xrange [0:{}]\n", num(d.t_end > 0.0 ? d.t_end : 1.0));
    common += "set xlabel \"t [s] (from the first state)\"\n";
    for (const Swap& s : d.swaps) {
      common += fmt::format(
          "set arrow from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#cc0000\" dt 2 "
          "lw 1.5\n",
          num(s.t));
      common += fmt::format(
          "set label {} at first {}, graph 0.96 left offset 0.4,0 tc rgb \"#cc0000\" font "
          "\"sans,9\"\n",
          gp_string("-> " + s.law), num(s.t));
    }
    if (!d.violations.empty()) {
      // The first CERT_VIOLATED report: a dotted black line on every figure; the reports
      // themselves are points on the error and V' panels.
      common += fmt::format(
          "set arrow from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#000000\" dt 3 "
          "lw 1.5\n",
          num(d.violations.front().t));
      common += fmt::format(
          "set label {} at first {}, graph 0.90 left offset 0.4,0 tc rgb \"#000000\" font "
          "\"sans,9\"\n",
          gp_string("first CERT_VIOLATED"), num(d.violations.front().t));
    }
    const std::string violations_file = gp_string(file("violations.dat"));
    const std::string lyap_file = gp_string(file("lyapunov.dat"));
    const std::string title = p.empty() ? "" : p + ": ";
    std::vector<Figure> figures;

    // joint error: |e| from LYAPUNOV, the errors per joint, then q(t) and the reference
    const bool have_lyap = !d.lyapunov.empty();
    const bool have_desired = !d.desired.empty() && has_finite(d.desired, 0, n);
    {
      std::vector<std::string> panels;
      if (have_lyap && has_finite(d.lyapunov, 3)) {
        std::string s = "set ylabel \"|e| [rad, rad/s stacked] (error_norm)\"\n";
        if (all_positive(d.lyapunov, 3)) s += "set logscale y\n";
        // The law's envelope (error_bound, Theorem 2/4), where the reports carry one.
        s += fmt::format("plot {} using 1:5 with lines lw 1.5 title \"error_norm\"", lyap_file);
        if (has_finite(d.lyapunov, 4))
          s += fmt::format(
              ", {} using 1:6 with lines dt 2 lw 1.5 lc rgb \"#444444\" title \"envelope "
              "(error_bound)\"",
              lyap_file);
        s += violation_series(d.violations, violations_file, 3) + "\nunset logscale y\n";
        panels.push_back(s);
      }
      if (have_desired) {
        const std::string f = file("desired.dat");
        const std::string eq = per_joint(d.desired, f, 2 * n + 2, "lines lw 1.5", "");
        if (!eq.empty()) panels.push_back("set ylabel \"q - q_d [rad]\"\nplot " + eq + "\n");
        const std::string ev = per_joint(d.desired, f, 3 * n + 2, "lines lw 1.5", "");
        if (!ev.empty()) panels.push_back("set ylabel \"qd - qd_d [rad/s]\"\nplot " + ev + "\n");
      }
      std::string s = "set ylabel \"q [rad] (q_d dashed)\"\n";
      s += "set offsets 0, 0, graph 0.05, graph 0.05\n";
      s += "plot " + per_joint(d.q, file("q.dat"), 2, "lines lw 1.5", "");
      if (have_desired) {
        // The reference as the law used it at every state (LYAPUNOV q_desired): the controller's
        // interpolation of the trajectory, or the set point.
        const std::string qd =
            per_joint(d.desired, file("desired.dat"), 2, "lines dt 2 lw 1.5", " q_d");
        if (!qd.empty()) s += ", " + qd;
      } else if (!d.reference.empty()) {
        s += ", " + per_joint(d.reference, file("reference.dat"), 2, "lines dt 2 lw 1.5",
                              " reference knots");
      }
      s += "\nset offsets 0, 0, 0, 0\n";
      panels.push_back(s);
      figures.push_back({"joint_error", title + "joint error (swaps of the control law dashed red)",
                         std::move(panels)});
    }

    // torques: commanded and applied
    {
      std::vector<std::string> panels;
      // +-tau_max (--robot): one dotted grey pair per distinct limit, naming its joints.
      std::vector<std::pair<double, std::string>> distinct;
      for (std::size_t j = 0; j < tau_max.size(); ++j) {
        if (!std::isfinite(tau_max[j])) continue;
        auto it = std::find_if(distinct.begin(), distinct.end(),
                               [&](const auto& l) { return l.first == tau_max[j]; });
        if (it == distinct.end()) {
          distinct.emplace_back(tau_max[j], joints[j]);
        } else {
          it->second += ", " + joints[j];
        }
      }
      std::string limits;
      for (std::size_t i = 0; i < distinct.size(); ++i) {
        limits += fmt::format(
            ", {0} with lines dt 3 lw 1.5 lc rgb {1} title {2}, -{0} with lines dt 3 lw 1.5 lc rgb "
            "{1} notitle",
            num(distinct[i].first), i % 2 == 0 ? "\"#555555\"" : "\"#aaaaaa\"",
            gp_string(fmt::format(
                "+-{} N m limit ({})", num(distinct[i].first),
                distinct[i].second.find(',') == std::string::npos
                    ? distinct[i].second
                    : fmt::format("{} joints", 1 + std::count(distinct[i].second.begin(),
                                                              distinct[i].second.end(), ',')))));
      }
      const std::string c = per_joint(d.commands, file("command.dat"), 2, "lines lw 1.2", "");
      if (!c.empty()) {
        std::string panel = "set ylabel \"ARM_COMMAND value [N m]\"\nplot ";
        panel += c;
        panel += limits;
        panel += "\n";
        panels.push_back(panel);
      }
      panels.push_back("set ylabel \"ARM_STATE tau_applied [N m]\"\nplot " +
                       per_joint(d.tau_applied, file("tau_applied.dat"), 2, "lines lw 1.2", "") +
                       limits + "\n");
      figures.push_back({"torques", title + "joint torques", std::move(panels)});
    }

    if (have_lyap) {
      std::vector<std::string> panels;
      // V of each law in its own unit: one data block per law (lyapunov.dat), so the curve
      // breaks at every swap.
      bool same_unit = true;
      for (const LawSpan& s : d.spans) same_unit = same_unit && s.unit == d.spans.front().unit;
      std::string v =
          fmt::format("set ylabel {}\n",
                      gp_string(same_unit ? fmt::format("V [{}]", d.spans.front().unit)
                                          : std::string("V [unit of each law, see the legend]")));
      if (all_positive(d.lyapunov, 0)) v += "set logscale y\n";
      std::string clauses;
      for (std::size_t i = 0; i < d.spans.size(); ++i) {
        const std::size_t end = i + 1 < d.spans.size() ? d.spans[i + 1].first : d.lyapunov.size();
        if (!has_finite(d.lyapunov, 0, 1, d.spans[i].first, end)) continue;
        clauses +=
            fmt::format("{}{} index {} using 1:2 with lines lw 1.5 lc {} title {}",
                        clauses.empty() ? "" : ", ", lyap_file, i, i + 1,
                        gp_string(fmt::format("V, {} [{}]", d.spans[i].law, d.spans[i].unit)));
      }
      if (clauses.empty()) clauses = "NaN notitle";
      std::string panel = v;
      panel += "plot ";
      panel += clauses;
      panel += "\nunset logscale y\n";
      panels.push_back(panel);
      std::string vd = "set ylabel \"dV/dt [V unit/s]\"\n";
      vd += fmt::format("plot {} using 1:3 with lines lw 1.5 title \"V' measured\"", lyap_file);
      if (has_finite(d.lyapunov, 2))
        vd +=
            fmt::format(", {} using 1:4 with lines dt 2 lw 1.5 title \"V' predicted\"", lyap_file);
      panels.push_back(vd + violation_series(d.violations, violations_file, 2) + "\n");
      // The V' test on a log axis: how far V' measured went above the law's bound (V' predicted,
      // or 0 where only V' <= 0 is claimed, plus the tolerance), where it did.
      std::size_t over_violated = 0, over_other = 0;
      for (const Row& row : d.lyapunov) {
        if (!(row.v[6] > 0.0)) continue;
        (static_cast<int>(row.v[5]) == arm_msgs::lyapunov_report_t::CERT_VIOLATED ? over_violated
                                                                                  : over_other)++;
      }
      if (over_violated + over_other > 0) {
        std::string x = "set ylabel \"V' measured - bound [V unit/s]\"\nset logscale y\nplot ";
        std::string sep;
        if (over_other > 0) {
          x += fmt::format(
              "{} using 1:(column(7) != 3 && column(8) > 0 ? column(8) : 1/0) with points pt 7 "
              "ps 0.4 lc rgb \"#999999\" title {}",
              lyap_file, gp_string(fmt::format("above, not CERT_VIOLATED ({})", over_other)));
          sep = ", ";
        }
        if (over_violated > 0) {
          x += sep + fmt::format(
                         "{} using 1:(column(7) == 3 && column(8) > 0 ? column(8) : 1/0) with "
                         "points pt 2 ps 1.0 lc rgb \"#d62728\" title {}",
                         lyap_file,
                         gp_string(fmt::format("above, CERT_VIOLATED ({})", over_violated)));
        }
        panels.push_back(x + "\nunset logscale y\n");
      }
      figures.push_back({"lyapunov", title + "Lyapunov function of the active law (LYAPUNOV)",
                         std::move(panels)});
    } else {
      fmt::print(err, "armlog plot: no {}/LYAPUNOV in the log: no lyapunov figure\n", p);
    }

    if (!d.estimate.empty()) {
      // p-hat per unit (the truth dashed, same colour), then |p-hat - p| over the adapted ones.
      const std::size_t m = d.estimate_names.size();
      std::size_t hidden = 0;
      for (std::size_t i = 0; i < m; ++i) hidden += moves(d.estimate, i, m + i) ? 0 : 1;
      std::vector<std::string> units;
      for (const std::string& u : d.estimate_units) {
        if (std::find(units.begin(), units.end(), u) == units.end()) units.push_back(u);
      }
      std::vector<std::string> panels;
      const std::string f = gp_string(file("estimate.dat"));
      for (const std::string& u : units) {
        std::string clauses;
        int colour = 0;
        for (std::size_t i = 0; i < m; ++i) {
          if (d.estimate_units[i] != u || !moves(d.estimate, i, m + i)) continue;
          ++colour;
          const std::string label =
              d.estimate_names[i] +
              (i < d.estimate_adapted.size() && d.estimate_adapted[i] ? "" : " (fixed)");
          if (has_finite(d.estimate, i))
            clauses += fmt::format("{}{} using 1:{} with lines lw 1.5 lc {} title {}",
                                   clauses.empty() ? "" : ", ", f, i + 2, colour, gp_string(label));
          if (has_finite(d.estimate, m + i))
            clauses += fmt::format("{}{} using 1:{} with lines dt 2 lw 1.2 lc {} title {}",
                                   clauses.empty() ? "" : ", ", f, m + i + 2, colour,
                                   gp_string(d.estimate_names[i] + " truth"));
        }
        if (clauses.empty()) continue;
        panels.push_back(fmt::format("set ylabel {}\nplot {}\n",
                                     gp_string(fmt::format("estimate [{}] (truth dashed)", u)),
                                     clauses));
      }
      if (has_finite(d.estimate, 2 * m)) {
        panels.push_back(fmt::format(
            "set ylabel \"|p-hat - p| (adapted entries)\"\nplot {} using 1:{} with lines lw 1.5 "
            "lc rgb \"#000000\" title \"error_norm\"\n",
            f, 2 * m + 2));
      }
      if (!panels.empty()) {
        figures.push_back(
            {"parameter_estimate",
             title + fmt::format("parameter estimate of {} (PARAMETER_ESTIMATE; {} of "
                                 "{} entries constant and equal to the truth, not drawn)",
                                 d.estimate_law, hidden, m),
             std::move(panels)});
      }
    }

    std::string gp = common;
    for (const char* terminal : {"png", "svg"}) {
      for (const Figure& fig : figures) {
        const int height = std::max(900, 300 * static_cast<int>(fig.panels.size()));
        if (std::string(terminal) == "png") {
          gp += fmt::format("set terminal pngcairo size 1200,{} noenhanced font \"sans,10\"\n",
                            height);
        } else {
          gp += fmt::format(
              "set terminal svg size 1200,{} noenhanced font \"sans,10\" background "
              "\"#ffffff\"\n",
              height);
        }
        const std::string path = figure_path(fig.name, terminal[0] == 'p' ? ".png" : ".svg");
        gp += fmt::format("set output {}\n", gp_string(path));
        gp += fmt::format("set multiplot layout {},1 title {}\n", fig.panels.size(),
                          gp_string(fig.title));
        for (const std::string& panel : fig.panels) gp += panel;
        gp += "unset multiplot\n";
        written.push_back(path);
      }
    }
    gp += "set output\nunset arrow\nunset label\n";
    if (have_lyap) {
      std::string line =
          fmt::format("{}: {} of {} LYAPUNOV reports CERT_VIOLATED", p.empty() ? "(no prefix)" : p,
                      d.violations.size(), d.lyapunov.size());
      if (!d.violations.empty()) {
        std::string kinds;
        for (const KindStyle& k : kKindStyles) {
          const std::size_t count = count_kind(d.violations, k.kind);
          if (count == 0) continue;
          kinds += fmt::format("{}{} {}", kinds.empty() ? "" : ", ", k.name, count);
        }
        line += fmt::format(" ({}), first at t = {:.6g} s: {}", kinds, d.violations.front().t,
                            d.violations.front().reason);
      }
      summaries.push_back(line);
    }
    const std::string script = file("plot.gp");
    std::ofstream f(script);
    f << gp;
    f.close();
    if (!f) throw InputError(fmt::format("cannot write '{}'", script));
    const std::string err_file = file("gnuplot_stderr.txt");
    const int rc = run_program(o.gnuplot, script, err_file);
    {
      // gnuplot's warnings and errors, passed on: a clean run prints none.
      std::ifstream messages(err_file);
      for (std::string line; std::getline(messages, line);) {
        if (!line.empty()) fmt::print(err, "armlog plot: {}: {}\n", o.gnuplot, line);
      }
    }
    if (rc != 0) {
      fmt::print(err, "armlog plot: {} failed (exit status {}) on {}\n", o.gnuplot, rc, script);
      return kExitInput;
    }
  }
  for (const std::string& s : summaries) fmt::print(out, "{}\n", s);
  for (const std::string& w : written) fmt::print(out, "{}\n", w);
  return report_damage(r, o.skip_damaged, err);
}

}  // namespace arm::armlog
