// Proof that the fixed-rate loop of control/fixed_rate.hpp allocates nothing: every heap
// allocation of the process (malloc, calloc, realloc, memalign and friends, and so every
// operator new) is counted by interposing glibc's allocator; the count must not move
// while the loop runs 10 s at 1024 Hz. A deliberate allocation checks the hook itself.
// Not built with the sanitizers (they replace the allocator themselves).
#include <malloc.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/models/shaketable.hpp"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
inline void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t s) {
  count();
  return __libc_calloc(n, s);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
  count();
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}

int main(int argc, char** argv) {
  using namespace shaketraj;
  if (argc != 2) {
    std::fprintf(stderr, "usage: alloc_loop <table.yaml>\n");
    return 2;
  }
  const TableConfig table = loadTableConfig(argv[1]);
  const ShaketableModel<double> model(table.params);
  // A drive: 10 s at 1024 Hz, a 1 Hz spool sine of 0.2 mm with the matching reference.
  DriveSignal drive;
  drive.rate_hz = 1024.0;
  for (int k = 0; k < 10240; ++k) {
    const double t = k / drive.rate_hz;
    drive.u.push_back(2e-4 * std::sin(2 * M_PI * t));
    drive.x_ref.push_back(0.0);
  }
  DisplacementServo servo;
  servo.kp = 0.02;
  servo.u_max = table.params.u_max;
  FixedRateLoop<ShaketableModel<double>> loop(model, drive, servo, ShaketableModel<double>::State::Zero());

  // The hook sees an allocation when there is one. The vector escapes through a volatile
  // pointer: a new/delete pair the compiler can see whole it may leave out (clang does).
  g_allocations = 0;
  g_counting = true;
  {
    static std::vector<double>* volatile escaped = nullptr;
    escaped = new std::vector<double>(16, 1.0);
    delete escaped;
  }
  g_counting = false;
  const long hook_check = g_allocations.load();
  if (hook_check < 2) {
    std::fprintf(stderr, "alloc_loop: the allocation hook did not see a deliberate allocation (%ld)\n", hook_check);
    return 1;
  }

  g_allocations = 0;
  g_counting = true;
  bool more = true;
  while (more) more = loop.tick();
  for (int k = 0; k < 1024; ++k) loop.tick();  // past the end: holding the last sample
  g_counting = false;
  const long during = g_allocations.load();
  const auto& x = loop.plant().state();
  std::printf("alloc_loop: %zu ticks at %g Hz, %ld heap allocations (hook check: %ld); final x = %.4g m, "
              "max |x_ref - x| = %.4g m\n",
              loop.ticks(), drive.rate_hz, during, hook_check, x(0), loop.maxAbsError());
  if (!std::isfinite(x(0)) || loop.ticks() != 10240u + 1024u) {
    std::fprintf(stderr, "alloc_loop: the loop did not run as expected\n");
    return 1;
  }
  return during == 0 ? 0 : 1;
}
