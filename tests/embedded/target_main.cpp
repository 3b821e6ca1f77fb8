// The target side of the embedded check (issue 29, docs/embedded.md): the two loops of
// loops.hpp built for Cortex-M4F (-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
// -Os -fno-exceptions -fno-rtti) and run under qemu-system-arm -M mps2-an386 with
// semihosting. Every design step runs here. Prints the trajectories (host_check compare reads
// them), the number of heap calls during the loops (malloc is wrapped: -Wl,--wrap=malloc),
// then constructs a loop with a bad omega_o: the installed error handler prints the message and
// exits. The float image also counts the calls of the soft-double helpers of the run-time ABI
// made while a loop updates (every one it references is wrapped: -Wl,--wrap=__aeabi_dadd, ...):
// none, where the FPU is single precision (docs/embedded.md).
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "loops.hpp"

extern "C" {
void* __real_malloc(std::size_t);
long dobc_heap_calls = 0;
// every malloc of the program (Eigen's and operator new's included) passes here
void* __wrap_malloc(std::size_t n) {
  ++dobc_heap_calls;
  return __real_malloc(n);
}
}

#if DOBC_EMBEDDED_FLOAT
// The double helpers of the ARM run-time ABI, wrapped: each call made while a loop updates
// (embedded_check::in_update) is counted, then passed on. They take and return their values in
// core registers (the base procedure call standard, pcs("aapcs")) whatever the float ABI.
long dobc_soft_double_calls = 0;
#define DOBC_SOFT_DOUBLE(ret, name, params, args)                        \
  extern "C" __attribute__((pcs("aapcs"))) ret __real_##name params;    \
  extern "C" __attribute__((pcs("aapcs"))) ret __wrap_##name params {   \
    if (embedded_check::in_update) ++dobc_soft_double_calls;             \
    return __real_##name args;                                           \
  }
DOBC_SOFT_DOUBLE(double, __aeabi_dadd, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(double, __aeabi_dsub, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(double, __aeabi_drsub, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(double, __aeabi_dmul, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(double, __aeabi_ddiv, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmpeq, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmplt, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmple, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmpge, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmpgt, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(int, __aeabi_dcmpun, (double a, double b), (a, b))
DOBC_SOFT_DOUBLE(double, __aeabi_i2d, (int a), (a))
DOBC_SOFT_DOUBLE(double, __aeabi_ui2d, (unsigned a), (a))
DOBC_SOFT_DOUBLE(double, __aeabi_f2d, (float a), (a))
DOBC_SOFT_DOUBLE(float, __aeabi_d2f, (double a), (a))
DOBC_SOFT_DOUBLE(int, __aeabi_d2iz, (double a), (a))
#undef DOBC_SOFT_DOUBLE
#endif

namespace {
embedded_check::Run adrc_run, dobc_run;

// Stack high-water mark: paint kWords words below the caller's stack pointer, run, then find the
// deepest word that changed (bare metal, no interrupts: nothing else uses that stack).
constexpr int kWords = 4096;
constexpr std::uint32_t kPaint = 0xA5A5A5A5u;
__attribute__((noinline)) std::uint32_t* paint_stack() {
  std::uint32_t* top = nullptr;
  __asm volatile("mov %0, sp" : "=r"(top));  // this frame's stack pointer
  for (int i = 16; i < kWords; ++i) top[-i] = kPaint;
  return top;
}
long stack_used(const std::uint32_t* top) {
  int i = kWords - 1;
  while (i > 16 && top[-i] == kPaint) --i;
  return 4L * i;
}

void print_and_exit(const char* message) noexcept {
  std::printf("handler: %s\n", message);
  std::fflush(stdout);
  std::exit(0);
}
}  // namespace

int main() {
  auto adrc = embedded_check::make_adrc();
  auto dobc_loop = embedded_check::make_dobc_loop();
  const long before = dobc_heap_calls;
  const std::uint32_t* top = paint_stack();
  embedded_check::run_adrc(adrc, adrc_run);
  const long adrc_stack = stack_used(top);
  top = paint_stack();
  embedded_check::run_dobc(dobc_loop, dobc_run);
  const long dobc_stack = stack_used(top);
  const long heap_calls = dobc_heap_calls - before;
  embedded_check::print_run("adrc", adrc_run);
  embedded_check::print_run("dobc", dobc_run);
  std::printf("heap calls during the loops: %ld\n", heap_calls);
#if DOBC_EMBEDDED_FLOAT
  std::printf("soft-double calls during the updates: %ld\n", dobc_soft_double_calls);
#endif
  std::printf("sizeof: ADRC loop %u bytes, DOBC loop %u bytes\n",
              static_cast<unsigned>(sizeof adrc), static_cast<unsigned>(sizeof dobc_loop));
  std::printf("stack of a run (update + plant step, below main's frame): ADRC %ld bytes, DOBC "
              "%ld bytes\n", adrc_stack, dobc_stack);
  dobc::set_error_handler(print_and_exit);
  dobc::AdrcSettings bad = embedded_check::adrc_settings();
  bad.omega_o = -1.0;
  auto never = dobc::make_adrc_loop<2>(bad);
  std::printf("error: the construction returned (u = %g)\n",
              static_cast<double>(never.update(0.0, Eigen::Matrix<double, 1, 1>(0.0), 1.0)(0)));
  return 1;
}
