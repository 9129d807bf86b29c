// The sanitized build's canary (tools/sanitize.sh): each mode commits one error the sanitizers
// must report, so a build in which they were silently off fails its canary test.
//   sanitizer_canary heap      a heap buffer overflow by one element (AddressSanitizer)
//   sanitizer_canary overflow  a signed integer overflow in this project's code (UBSan)
//   sanitizer_canary eigen     an out-of-bounds write through an Eigen::Map (AddressSanitizer
//                              still instruments Eigen's code, which UBSan leaves alone)
#include <Eigen/Core>
#include <climits>
#include <cstdio>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sanitizer_canary heap|overflow|eigen\n");
    return 2;
  }
  // volatile: the compiler must not see the error at compile time and drop it.
  volatile int one = 1;
  if (std::strcmp(argv[1], "heap") == 0) {
    std::vector<int> v(8);
    int* p = v.data();
    p[8 * one] = 1;
    std::printf("%d\n", p[0]);
  } else if (std::strcmp(argv[1], "overflow") == 0) {
    volatile int big = INT_MAX;
    const int sum = big + one;
    std::printf("%d\n", sum);
  } else if (std::strcmp(argv[1], "eigen") == 0) {
    std::vector<double> buffer(6);
    Eigen::Map<Eigen::VectorXd> m(buffer.data(), 6 + one);
    m.setConstant(1.0);
    std::printf("%g\n", buffer[0]);
  } else {
    std::fprintf(stderr, "sanitizer_canary: unknown mode '%s'\n", argv[1]);
    return 2;
  }
  std::printf("sanitizer_canary: no report\n");
  return 0;
}
