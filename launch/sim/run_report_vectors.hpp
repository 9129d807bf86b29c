// Vector helpers the run report's reading and its checks share (internal to arm_run_report).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace arm::launch::report_vectors {

/// Euclidean distance over the common entries of `a` and `b`.
inline double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

/// Euclidean norm.
inline double norm(const std::vector<double>& a) {
  double sum = 0.0;
  for (double x : a) sum += x * x;
  return std::sqrt(sum);
}

}  // namespace arm::launch::report_vectors
