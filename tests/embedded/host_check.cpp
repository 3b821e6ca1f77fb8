// The host side of the embedded check (issue 29, docs/embedded.md), compiled with
// -fno-exceptions -fno-rtti and EIGEN_RUNTIME_NO_MALLOC (assertions on) like a firmware build:
//
//   host_check run               both loops of loops.hpp with Eigen's malloc check armed and
//                                every heap allocation counted after construction; checks the
//                                allocation count (0), the final status and the steady states
//                                the theory gives (ADRC: y -> 1, f_hat -> -0.5; DOBC: y -> 0,
//                                d_hat -> 2); prints "PASS ..." lines
//   host_check print             the host trajectory in the target's format
//   host_check compare FILE V T  compares FILE (the target's output under QEMU, variant V:
//                                double or float) with the host run in double, entry by entry;
//                                fails if any |target - host| > T (absolute), a row or the
//                                error handler's line is missing, or a status differs
//   host_check bad-parameter     a bad omega_o reaches the installed handler, which prints the
//                                message and ends the program with std::_Exit(0)
//   host_check handler-returns   a handler that returns anyway: dobc calls std::abort()
//   host_check default-handler   no handler installed: the default writes the message to
//                                stderr and calls std::abort()
// (SIGABRT is caught and reported as a line, so that ctest can match the outputs.)
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <atomic>

#include "loops.hpp"

#if DOBC_HAS_EXCEPTIONS
#error "host_check is the no-exceptions build: compile it with -fno-exceptions"
#endif

// Every heap allocation of the process is counted: glibc's allocator is interposed (as
// tests/support/alloc_counter.hpp does; that header's operator new throws, which this build
// cannot compile). The C++ operator new of libstdc++ allocates through malloc, so it is counted.
namespace {
std::atomic<long> heap_calls{0};
}
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  heap_calls.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, n);
}
void free(void* p) { __libc_free(p); }
}

namespace {

int failures = 0;
int passes = 0;
void check(bool ok, const char* what) {
  if (ok) {
    ++passes;
  } else {
    ++failures;
    std::printf("FAIL %s\n", what);
  }
}

embedded_check::Run adrc_run, dobc_run;

// Constructs both loops (heap allowed: construction time), then runs them with the heap
// forbidden to Eigen and every allocation of the process counted.
long run_loops() {
  auto adrc = embedded_check::make_adrc();
  auto dobc_loop = embedded_check::make_dobc_loop();
  Eigen::internal::set_is_malloc_allowed(false);
  const long before = heap_calls.load();
  embedded_check::run_adrc(adrc, adrc_run);
  embedded_check::run_dobc(dobc_loop, dobc_run);
  const long n = heap_calls.load() - before;
  Eigen::internal::set_is_malloc_allowed(true);
  return n;
}

int mode_run() {
  const long allocations = run_loops();
  std::printf("allocations during %d + %d samples: %ld\n", embedded_check::kSamples,
              embedded_check::kSamples, allocations);
  check(allocations == 0, "no heap allocation after construction");
  check(adrc_run.ok && adrc_run.rejected == 0, "ADRC loop: status ok, no rejected sample");
  check(dobc_run.ok && dobc_run.rejected == 0, "DOBC loop: status ok, no rejected sample");
  const embedded_check::Row& a = adrc_run.rows[embedded_check::kRows - 1];  // t = 4.975 s
  // lumped disturbance of the ESO at rest: f = (-k x1 - c x2 + d)/m + (1/m - b0) u = -0.5
  check(std::abs(a.y - 1.0) < 1e-5 && std::abs(a.dhat + 0.5) < 1e-5,
        "ADRC: y -> 1 and f_hat -> -0.5 after the load step");
  const embedded_check::Row& b = dobc_run.rows[embedded_check::kRows - 1];
  // matched constant load: the DOBC removes its effect on y (zero offset) and d_hat -> d = 2
  check(std::abs(b.y) < 1e-5 && std::abs(b.dhat - 2.0) < 1e-5,
        "DOBC: y -> 0 and d_hat -> 2 after the load step");
  // the transient is a real one (not a constant trajectory)
  check(std::abs(adrc_run.rows[40].y - 1.0) > 1e-3 || std::abs(adrc_run.rows[82].y - 1.0) > 1e-3,
        "ADRC: a transient after the set-point and the load step");
  std::printf("%d passed, %d failed\n", passes, failures);
  return failures == 0 ? 0 : 1;
}

// Reads "<name> <i> <t> <y> <u> <dhat>" lines of FILE and compares them with the host run.
int mode_compare(const char* file, const char* variant, double tol) {
  run_loops();
  std::FILE* f = std::fopen(file, "r");
  if (!f) {
    std::printf("FAIL cannot open %s\n", file);
    return 1;
  }
  char line[512];
  int seen[2] = {0, 0};
  double max_err[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
  bool handler_seen = false, end_seen = false;
  long soft_double = -1;  // the float image's count of soft-double calls in the updates
  long rej[2] = {-1, -1};
  int okflag[2] = {-1, -1};
  while (std::fgets(line, sizeof line, f)) {
    char name[32];
    int i = 0;
    double v[4];
    if (std::sscanf(line, "%31s %d %lg %lg %lg %lg", name, &i, &v[0], &v[1], &v[2], &v[3]) == 6) {
      const int which = std::strcmp(name, "adrc") == 0 ? 0 : std::strcmp(name, "dobc") == 0 ? 1 : -1;
      if (which < 0 || i < 0 || i >= embedded_check::kRows) continue;
      const embedded_check::Row& h = (which == 0 ? adrc_run : dobc_run).rows[i];
      const double hv[4] = {h.t, h.y, h.u, h.dhat};
      for (int c = 0; c < 4; ++c) {
        const double e = std::abs(v[c] - hv[c]);
        if (!(e <= max_err[which][c])) max_err[which][c] = std::isfinite(e) ? e : HUGE_VAL;
      }
      ++seen[which];
      continue;
    }
    long r = 0;
    int o = 0;
    if (std::sscanf(line, "adrc_status %ld %d", &r, &o) == 2) rej[0] = r, okflag[0] = o;
    if (std::sscanf(line, "dobc_status %ld %d", &r, &o) == 2) rej[1] = r, okflag[1] = o;
    if (std::strncmp(line, "handler: dobc: omega_o: ", 24) == 0) handler_seen = true;
    if (std::strncmp(line, "heap calls during the loops: 0", 30) == 0) end_seen = true;
    long sd = 0;
    if (std::sscanf(line, "soft-double calls during the updates: %ld", &sd) == 1) soft_double = sd;
  }
  std::fclose(f);
  const char* names[2] = {"adrc", "dobc"};
  for (int w = 0; w < 2; ++w) {
    std::printf("%s (%s on the target vs double on the host): %d rows, max |error| t %.3g  y %.3g  "
                "u %.3g  d_hat %.3g (tolerance %.3g)\n",
                names[w], variant, seen[w], max_err[w][0], max_err[w][1], max_err[w][2],
                max_err[w][3], tol);
    check(seen[w] == embedded_check::kRows, "every row printed by the target");
    for (int c = 0; c < 4; ++c) check(max_err[w][c] <= tol, "target within the tolerance");
  }
  check(rej[0] == adrc_run.rejected && okflag[0] == (adrc_run.ok ? 1 : 0), "ADRC status as on the host");
  check(rej[1] == dobc_run.rejected && okflag[1] == (dobc_run.ok ? 1 : 0), "DOBC status as on the host");
  check(end_seen, "the target counted no heap call during the loops");
  if (std::strcmp(variant, "float") == 0) {
    std::printf("soft-double calls during the float image's updates: %ld\n", soft_double);
    check(soft_double == 0, "the float loops' updates made no soft-double call on the target");
  }
  check(handler_seen, "the target's error handler received \"dobc: omega_o: ...\"");
  std::printf("%d passed, %d failed\n", passes, failures);
  return failures == 0 ? 0 : 1;
}

void print_and_exit(const char* message) noexcept {
  std::printf("handler: %s\n", message);
  std::fflush(stdout);
  std::_Exit(0);
}
// these two write to stderr, where the default handler writes: one stream keeps the order
void just_return(const char* message) noexcept {
  std::fprintf(stderr, "handler returned: %s\n", message);
}
extern "C" void on_abort(int) {
  std::fputs("SIGABRT: std::abort() was called\n", stderr);
  std::_Exit(0);
}

dobc::AdrcSettings bad_settings() {
  dobc::AdrcSettings s = embedded_check::adrc_settings();
  s.omega_o = -1.0;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const char* mode = argc > 1 ? argv[1] : "run";
  if (std::strcmp(mode, "run") == 0) return mode_run();
  if (std::strcmp(mode, "print") == 0) {
    run_loops();
    embedded_check::print_run("adrc", adrc_run);
    embedded_check::print_run("dobc", dobc_run);
    return 0;
  }
  if (std::strcmp(mode, "compare") == 0 && argc == 5)
    return mode_compare(argv[2], argv[3], std::atof(argv[4]));
  std::signal(SIGABRT, on_abort);
  if (std::strcmp(mode, "bad-parameter") == 0) {
    check(dobc::set_error_handler(print_and_exit) == nullptr, "the default handler before");
    check(dobc::get_error_handler() == print_and_exit, "the handler installed");
    if (failures) return 1;
    std::fflush(stdout);
    auto loop = dobc::make_adrc_loop<2>(bad_settings());
    std::printf("FAIL: construction returned (y = %g)\n",
                static_cast<double>(loop.update(0.0, Eigen::Matrix<double, 1, 1>(0.0), 1.0)(0)));
    return 1;
  }
  if (std::strcmp(mode, "handler-returns") == 0) {
    dobc::set_error_handler(just_return);
    std::fflush(stdout);
    auto loop = dobc::make_adrc_loop<2>(bad_settings());
    std::printf("FAIL: construction returned\n");
    (void)loop;
    return 1;
  }
  if (std::strcmp(mode, "default-handler") == 0) {
    auto loop = dobc::make_adrc_loop<2>(bad_settings());
    std::printf("FAIL: construction returned\n");
    (void)loop;
    return 1;
  }
  std::printf("usage: host_check [run | print | compare FILE VARIANT TOL | bad-parameter | "
              "handler-returns | default-handler]\n");
  return 2;
}
