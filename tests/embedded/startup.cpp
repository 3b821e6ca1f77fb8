// Vector table and reset handler of the embedded check (issue 29) for QEMU's mps2-an386
// (Cortex-M4F). The reset handler enables the FPU (CPACR: full access to CP10 and CP11) before
// any floating-point instruction can run, then enters newlib's rdimon start-up code (_start:
// stack and heap from semihosting, .bss zeroed, static constructors, main(), exit()).
#include <cstdint>

extern "C" {
[[noreturn]] void _start();
[[noreturn]] void _exit(int);
// the top of the stack, defined by the linker script (mps2_an386.ld); declared as a function
// so that the table is one array of handler pointers (an absolute symbol: no Thumb bit)
void __StackTop();

[[noreturn]] void Reset_Handler() {
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");
  _start();
}

// any fault ends the run with a nonzero status (QEMU exits; the test sees no "end" line)
[[noreturn]] void Fault_Handler() { _exit(3); }

using Handler = void (*)();
__attribute__((section(".vectors"), used)) const Handler dobc_vector_table[16] = {
    &__StackTop,      // initial stack pointer
    &Reset_Handler,   // reset
    &Fault_Handler,   // NMI
    &Fault_Handler,   // HardFault
    &Fault_Handler,   // MemManage
    &Fault_Handler,   // BusFault
    &Fault_Handler,   // UsageFault
    nullptr, nullptr, nullptr, nullptr,  // reserved
    &Fault_Handler,   // SVCall
    &Fault_Handler,   // DebugMonitor
    nullptr,          // reserved
    &Fault_Handler,   // PendSV
    &Fault_Handler,   // SysTick
};
}
