// Subnormal ("denormal") doubles, flushed to zero while the simulation steps.
//
// A branch that rests out of plane while the saw is stalled has velocity and position components of
// order 1e-306 that the joint damping keeps shrinking: every operation on them takes the CPU's slow
// microcode path (tens to a hundred cycles), and a stalled cut ran twice as long as one that cut
// through. Flushing them (flush-to-zero for results, denormals-are-zero for operands) removes the
// cost; no figure the simulation writes depends on a value below 2.2e-308. The mode is a per-thread
// CPU flag, so the scope sets it for the step and gives the caller's back afterwards: a host process
// (Python, a test) keeps its own.
#pragma once

#if defined(__SSE2__) || defined(_M_X64)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

namespace skyprune {

class FlushDenormalsScope {
 public:
#if defined(__SSE2__) || defined(_M_X64)
  FlushDenormalsScope() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~FlushDenormalsScope() { _mm_setcsr(saved_); }

 private:
  static constexpr unsigned kFlushToZero = 0x8000;      // MXCSR bit 15
  static constexpr unsigned kDenormalsAreZero = 0x0040;  // MXCSR bit 6
  unsigned saved_;
#elif defined(__aarch64__)
  FlushDenormalsScope() {
    asm volatile("mrs %0, fpcr" : "=r"(saved_));
    const unsigned long flushed = saved_ | kFlushToZero;
    asm volatile("msr fpcr, %0" : : "r"(flushed));
  }
  ~FlushDenormalsScope() { asm volatile("msr fpcr, %0" : : "r"(saved_)); }

 private:
  static constexpr unsigned long kFlushToZero = 1ul << 24;  // FPCR.FZ
  unsigned long saved_;
#else
  FlushDenormalsScope() = default;  // other CPUs: subnormals kept, at their speed
#endif
 public:
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;
};

}  // namespace skyprune
