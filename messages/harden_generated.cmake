# Run after lcm-gen (messages/CMakeLists.txt): cmake -DDIR=<generated arm_msgs dir> -P <this file>.
# Two patches to lcm-gen 1.3.1's decode, so that no received packet can crash or exhaust a reader,
# whichever program decodes it:
# 1. A string's int32 length: decode computes `length - 1` for assign(); a length of INT32_MIN
#    (0x80000000) overflows (UB), in practice to INT32_MAX, and assign() then reads 2 GB past the
#    packet: one malformed packet crashes the receiving node (SIGSEGV). Found by tests/fuzz
#    (reproducers tests/fuzz/corpus/crash-lcm-string-length-*). Every string length on the wire
#    includes the NUL, so a valid one is >= 1: refuse the others.
# 2. An array's count: decode resizes the vector to the received count before it reads an
#    element, so a short packet claiming 2^30 elements allocates gigabytes (or throws
#    std::length_error for a negative count), and for a count above 2^28 the primitive decode's
#    int byte count (count x 8) overflows and it reads past the packet. Every element takes at
#    least one byte on the wire, so a count above the bytes that follow is refused before the
#    resize; the allocation is then at most (packet bytes) x sizeof(element). Tested for every
#    type by tests/messages/decode_count_bound_test.cpp.
file(GLOB headers ${DIR}/*.hpp)
foreach(h ${headers})
  file(READ ${h} text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]*len_*) > maxlen - pos\\) return -1;"
                       "if(\\1 < 1 || \\1 > maxlen - pos) return -1;" fixed "${text}")
  string(REGEX REPLACE "\n( *)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
                       "\n\\1if(this->\\3 < 0 || this->\\3 > maxlen - pos) return -1;\n\\1this->\\2.resize(this->\\3);"
                       fixed "${fixed}")
  if(NOT fixed STREQUAL text)
    file(WRITE ${h} "${fixed}")
  endif()
endforeach()
