/* startup.c - reset and the vector table of a Cortex-M: copy .data from flash, zero .bss,
 * turn the FPU on where there is one, run main, exit through semihosting. A fault exits
 * with code 70, so that a crash under QEMU is seen, not a hang. */
#include "semihost.h"

#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);

void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void) __attribute__((noreturn));

void Reset_Handler(void)
{
    uint32_t *src = &_sidata, *dst;
    for (dst = &_sdata; dst < &_edata;)
        *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;)
        *dst++ = 0;
#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11, before the first floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    sh_exit(main());
}

void Fault_Handler(void)
{
    static const char text[] = "fault: the controller crashed (HardFault)\n";
    int h = sh_open(":tt", 8); /* stderr */
    if (h >= 0)
        sh_write(h, text, sizeof text - 1);
    sh_exit(70);
}

/* The initial stack pointer, then reset, NMI, HardFault, and the other fault vectors (as
 * addresses: ISO C has no conversion between object and function pointers). */
#define V(f) ((uint32_t)(uintptr_t)(f))
__attribute__((section(".vectors"), used)) const uint32_t hx_vectors[16] = {
    V(&_estack), V(Reset_Handler), V(Fault_Handler), V(Fault_Handler),
    V(Fault_Handler), V(Fault_Handler), V(Fault_Handler), 0, 0, 0, 0, V(Fault_Handler),
    V(Fault_Handler), 0, V(Fault_Handler), V(Fault_Handler),
};
