// armlog plot: PNG figures after a run, drawn by gnuplot (Debian's gnuplot-nox) from data files
// and a script that armlog writes next to the figures (so a person can re-run or edit them).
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
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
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

struct PrefixData {
  std::optional<std::int64_t> t0;  // [us] first state's utime
  int n = 0;
  std::vector<Row> q, tau_applied, commands, lyapunov, reference;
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

int run_program(const std::string& program, const std::string& script) {
  std::vector<std::string> args = {program, script};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ);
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
          const double t = seconds(d, s->utime);
          d.t_end = std::max(d.t_end, t);
          d.q.push_back({t, s->q});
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
          d.lyapunov.push_back({t,
                                {m->v, m->vdot_measured, m->vdot_predicted, m->error_norm,
                                 m->error_bound, static_cast<double>(m->status)}});
          if (m->status == arm_msgs::lyapunov_report_t::CERT_VIOLATED) {
            d.violations.push_back(
                {t, m->vdot_measured, m->error_norm, m->v, violation_kind(*m), m->reason});
          }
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
    const auto png = [&](const std::string& what) {
      return (dir / (name + what + ".png")).string();
    };
    if (!d.reference.empty()) d.reference.push_back({d.t_end, d.reference.back().v});
    write_rows(file("q.dat"), d.q, o.max_points);
    write_rows(file("tau_applied.dat"), d.tau_applied, o.max_points);
    write_rows(file("command.dat"), d.commands, o.max_points);
    write_rows(file("lyapunov.dat"), d.lyapunov, o.max_points);
    write_rows(file("reference.dat"), d.reference, o.max_points);
    write_violations(file("violations.dat"), d.violations);

    std::string gp;
    gp += "set terminal pngcairo size 1200,900 noenhanced font \"sans,10\"\n";
    gp += "set datafile missing \"NaN\"\nset grid\nset key outside right top\n";
    gp += "set xlabel \"t [s] (from the first state)\"\n";
    for (const Swap& s : d.swaps) {
      gp += fmt::format(
          "set arrow from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#cc0000\" dt 2 "
          "lw 1.5\n",
          num(s.t));
      gp += fmt::format(
          "set label {} at first {}, graph 0.96 left offset 0.4,0 tc rgb \"#cc0000\" font "
          "\"sans,9\"\n",
          gp_string("-> " + s.law), num(s.t));
    }
    if (!d.violations.empty()) {
      // The first CERT_VIOLATED report: a dotted black line on every figure; the reports
      // themselves are points on the error and V' panels.
      gp += fmt::format(
          "set arrow from first {0}, graph 0 to first {0}, graph 1 nohead lc rgb \"#000000\" dt 3 "
          "lw 1.5\n",
          num(d.violations.front().t));
      gp += fmt::format(
          "set label {} at first {}, graph 0.90 left offset 0.4,0 tc rgb \"#000000\" font "
          "\"sans,9\"\n",
          gp_string("first CERT_VIOLATED"), num(d.violations.front().t));
    }
    const std::string violations_file = gp_string(file("violations.dat"));
    const int n = d.n;
    const std::string title = p.empty() ? "" : p + ": ";
    // joint error: |e| from LYAPUNOV, then q(t) (and the reference) per joint
    gp += fmt::format("set output {}\n", gp_string(png("joint_error")));
    const bool have_lyap = !d.lyapunov.empty();
    gp += fmt::format("set multiplot layout {},1 title {}\n", have_lyap ? 2 : 1,
                      gp_string(title + "joint error (swaps of the control law dashed red)"));
    if (have_lyap) {
      gp += "set ylabel \"|e| = |(q - q_d, qd - qd_d)| (LYAPUNOV error_norm)\"\n";
      if (all_positive(d.lyapunov, 3)) gp += "set logscale y\n";
      // The law's envelope (error_bound, Theorem 2/4), where the reports carry one; gnuplot
      // leaves NaN rows out.
      gp += fmt::format(
          "plot {0} using 1:5 with lines lw 1.5 title \"error_norm\", {0} using 1:6 with lines "
          "dt 2 lw 1.5 lc rgb \"#444444\" title \"envelope (error_bound)\"{1}\n",
          gp_string(file("lyapunov.dat")), violation_series(d.violations, violations_file, 3));
      gp += "unset logscale y\n";
    }
    gp += "set ylabel \"q [rad]\"\nset offsets 0, 0, graph 0.05, graph 0.05\n";
    gp += fmt::format(
        "plot for [j=1:{0}] {1} using 1:(column(j+1)) with lines lw 1.5 title "
        "sprintf(\"q[%d]\", j-1)",
        n, gp_string(file("q.dat")));
    if (!d.reference.empty()) {
      gp += fmt::format(
          ", for [j=1:{0}] {1} using 1:(column(j+1)) with steps dt 2 lc j title "
          "sprintf(\"q_ref[%d]\", j-1)",
          n, gp_string(file("reference.dat")));
    }
    gp += "\nunset multiplot\nset offsets 0, 0, 0, 0\n";
    written.push_back(png("joint_error"));

    // torques: commanded and applied
    gp += fmt::format("set output {}\n", gp_string(png("torques")));
    gp += fmt::format("set multiplot layout 2,1 title {}\n", gp_string(title + "joint torques"));
    if (!d.commands.empty()) {
      gp += "set ylabel \"ARM_COMMAND value [N m]\"\n";
      gp += fmt::format(
          "plot for [j=1:{0}] {1} using 1:(column(j+1)) with lines lw 1.2 title "
          "sprintf(\"command[%d]\", j-1)\n",
          n, gp_string(file("command.dat")));
    } else {
      gp += "set ylabel \"(no ARM_COMMAND in the log)\"\nplot NaN notitle\n";
    }
    gp += "set ylabel \"ARM_STATE tau_applied [N m]\"\n";
    gp += fmt::format(
        "plot for [j=1:{0}] {1} using 1:(column(j+1)) with lines lw 1.2 title "
        "sprintf(\"tau_applied[%d]\", j-1)\n",
        n, gp_string(file("tau_applied.dat")));
    gp += "unset multiplot\n";
    written.push_back(png("torques"));

    if (have_lyap) {
      gp += fmt::format("set output {}\n", gp_string(png("lyapunov")));
      gp += fmt::format("set multiplot layout 2,1 title {}\n",
                        gp_string(title + "Lyapunov function of the active law (LYAPUNOV)"));
      gp += "set ylabel \"V\"\n";
      if (all_positive(d.lyapunov, 0)) gp += "set logscale y\n";
      gp += fmt::format("plot {} using 1:2 with lines lw 1.5 title \"V\"\n",
                        gp_string(file("lyapunov.dat")));
      gp += "unset logscale y\nset ylabel \"dV/dt [V/s]\"\n";
      gp += fmt::format(
          "plot {0} using 1:3 with lines lw 1.5 title \"V' measured\", {0} using 1:4 with lines "
          "dt 2 lw 1.5 title \"V' predicted\"{1}\n",
          gp_string(file("lyapunov.dat")), violation_series(d.violations, violations_file, 2));
      gp += "unset multiplot\n";
      written.push_back(png("lyapunov"));
    } else {
      fmt::print(err, "armlog plot: no {}/LYAPUNOV in the log: no lyapunov figure\n", p);
    }
    gp += "unset arrow\nunset label\n";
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
    const int rc = run_program(o.gnuplot, script);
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
