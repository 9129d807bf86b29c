# Run after lcm-gen (messages/CMakeLists.txt): cmake -DDIR=<generated arm_msgs dir> -P <this file>.
# lcm-gen 1.3.1's decode reads a string's int32 length and computes `length - 1` for assign():
# a length of INT32_MIN (0x80000000) overflows (UB), in practice to INT32_MAX, and assign() then
# reads 2 GB past the packet: one malformed packet crashes the receiving node (SIGSEGV).
# Found by tests/fuzz (reproducers tests/fuzz/corpus/crash-lcm-string-length-*). Every string
# length on the wire includes the NUL, so a valid one is >= 1: refuse the others.
file(GLOB headers ${DIR}/*.hpp)
foreach(h ${headers})
  file(READ ${h} text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]*len_*) > maxlen - pos\\) return -1;"
                       "if(\\1 < 1 || \\1 > maxlen - pos) return -1;" fixed "${text}")
  if(NOT fixed STREQUAL text)
    file(WRITE ${h} "${fixed}")
  endif()
endforeach()
