#pragma once
// Shared by the libFuzzer targets: what counts as an acceptable outcome of one input.
//
// A reader may accept an input or refuse it with one of planemap's documented exceptions
// (planemap::Error and its subclasses, include/planemap/error.hpp). Anything else that escapes is a
// bug: the target prints it and aborts, which libFuzzer reports as a crash and saves the input.
// Crashes, sanitizer reports, leaks, timeouts and allocations over -rss_limit_mb / -malloc_limit_mb
// are caught by libFuzzer itself.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>

#include "planemap/error.hpp"

namespace planemap::fuzz {

template <typename Fn>
void run_one(Fn&& fn) {
  try {
    fn();
  } catch (const planemap::Error&) {
    // documented refusal: fine
  } catch (const std::bad_alloc& e) {
    std::fprintf(stderr, "fuzz: std::bad_alloc escaped (an allocation sized by the input?): %s\n", e.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: undocumented exception escaped: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: a non-std exception escaped\n");
    std::abort();
  }
}

/// Aborts with @p what when @p ok is false: a property the library promises does not hold.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz: property violated: %s\n", what);
    std::abort();
  }
}

}  // namespace planemap::fuzz
