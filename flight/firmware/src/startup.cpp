// Reset and fault vectors for a bare Cortex-M4F: FPU on, .data copied, .bss zeroed, static
// constructors run, main(), then its return value leaves through semihosting.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int swarm_app_main();

[[noreturn]] void swarm_reset_c() {
  const uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  // The application entry is not called main: ISO C++ forbids calling main.
  firmware::semihosting::exit(swarm_app_main());
}

// Naked and in assembly because the FPU must be enabled (CPACR CP10/CP11 full access)
// before the first floating-point instruction, and a C function built with
// -mfloat-abi=hard may use s-registers anywhere, even in the copy loops.
__attribute__((naked, noreturn)) void Reset_Handler() {
  __asm__ volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b swarm_reset_c\n");
}

// A fault must end the run with a failure, not hang until the test's timeout.
[[noreturn]] void swarm_fault_handler() {
  firmware::semihosting::write("FAULT\n");
  firmware::semihosting::exit(3);
}

using Vector = void (*)();
__attribute__((section(".isr_vector"), used)) const Vector swarm_vectors[16] = {
    reinterpret_cast<Vector>(&_estack),  // initial SP
    Reset_Handler,
    swarm_fault_handler,  // NMI
    swarm_fault_handler,  // HardFault
    swarm_fault_handler,  // MemManage
    swarm_fault_handler,  // BusFault
    swarm_fault_handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    swarm_fault_handler,  // SVCall
    swarm_fault_handler,  // DebugMon
    nullptr,
    swarm_fault_handler,  // PendSV
    swarm_fault_handler,  // SysTick (never enabled as an interrupt)
};
}
