// Order statistics for the bus benchmarks (bus_roundtrip, bus_lockstep_memq): the percentiles of
// a sample of round-trip times, the median and spread over repetitions, and the result lines
// the programs print for bench/bus_bench.sh, which collects them and prints the tables.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace arm::bench {

/// The p-th percentile (p in [0, 100]) of `samples`, nearest-rank: the smallest value with at
/// least p % of the sample at or below it (p = 0 gives the minimum). NaN for an empty sample.
/// Takes a copy, so the caller's order is kept.
inline double percentile(std::vector<double> samples, double p) {
  if (samples.empty() || !(p >= 0.0 && p <= 100.0)) return std::numeric_limits<double>::quiet_NaN();
  const auto n = samples.size();
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
  rank = std::clamp<std::size_t>(rank, 1, n);
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(rank - 1),
                   samples.end());
  return samples[rank - 1];
}

/// The median of a small set (mean of the two middle values for an even count), for the
/// median over repetitions. NaN for an empty set.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Summary {
  std::size_t count = 0;
  double min = 0.0, median = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
};

/// count, min, median (the 50th percentile, nearest rank), p90, p99, max of a sample.
inline Summary summarize(const std::vector<double>& samples) {
  Summary s;
  s.count = samples.size();
  if (samples.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.min = s.median = s.p90 = s.p99 = s.max = nan;
    return s;
  }
  const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end());
  s.min = *lo;
  s.max = *hi;
  s.median = percentile(samples, 50.0);
  s.p90 = percentile(samples, 90.0);
  s.p99 = percentile(samples, 99.0);
  return s;
}

/// One result line: "RESULT <key> name=value name=value ...", the format bus_bench.sh collects.
/// Keys and names must not contain spaces or '='.
struct ResultLine {
  std::string key;
  std::vector<std::pair<std::string, double>> values;

  [[nodiscard]] std::string str() const {
    std::ostringstream out;
    out.precision(6);
    out << "RESULT " << key;
    for (const auto& [name, v] : values) out << ' ' << name << '=' << v;
    return out.str();
  }
  /// Parses a line written by str(); nullopt if it is not one.
  static std::optional<ResultLine> parse(const std::string& line) {
    std::istringstream in(line);
    std::string word;
    ResultLine r;
    if (!(in >> word) || word != "RESULT" || !(in >> r.key)) return std::nullopt;
    while (in >> word) {
      const auto eq = word.find('=');
      if (eq == std::string::npos || eq == 0) return std::nullopt;
      try {
        std::size_t used = 0;
        const std::string text = word.substr(eq + 1);
        const double v = std::stod(text, &used);
        if (used != text.size()) return std::nullopt;
        r.values.emplace_back(word.substr(0, eq), v);
      } catch (const std::exception&) {  // std::stod: not a number, or out of range
        // "nan" and "inf" parse; anything else is not a result line
        return std::nullopt;
      }
    }
    return r;
  }
  [[nodiscard]] std::optional<double> get(const std::string& name) const {
    for (const auto& [n, v] : values) {
      if (n == name) return v;
    }
    return std::nullopt;
  }
};

}  // namespace arm::bench
