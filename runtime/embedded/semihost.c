/* semihost.c - ARM semihosting calls. QEMU serves them with -semihosting-config
 * enable=on,target=native: files open relative to QEMU's working directory. */
#include "semihost.h"

#include <string.h>

#define SYS_OPEN 0x01
#define SYS_CLOSE 0x02
#define SYS_WRITE 0x05
#define SYS_READ 0x06
#define SYS_GET_CMDLINE 0x15
#define SYS_EXIT 0x18
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026

static long call(int op, void *args)
{
    register long r0 __asm__("r0") = op;
    register void *r1 __asm__("r1") = args;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

int sh_open(const char *path, int mode)
{
    unsigned long args[3];
    args[0] = (unsigned long)path;
    args[1] = (unsigned long)mode;
    args[2] = (unsigned long)strlen(path);
    return (int)call(SYS_OPEN, args);
}

int sh_close(int handle)
{
    unsigned long args[1];
    args[0] = (unsigned long)handle;
    return (int)call(SYS_CLOSE, args);
}

long sh_read(int handle, void *buf, size_t len)
{
    unsigned long args[3];
    long left;
    args[0] = (unsigned long)handle;
    args[1] = (unsigned long)buf;
    args[2] = (unsigned long)len;
    left = call(SYS_READ, args); /* what was not read */
    if (left < 0 || (size_t)left > len)
        return -1;
    return (long)len - left;
}

int sh_write(int handle, const void *buf, size_t len)
{
    unsigned long args[3];
    args[0] = (unsigned long)handle;
    args[1] = (unsigned long)buf;
    args[2] = (unsigned long)len;
    return call(SYS_WRITE, args) == 0 ? 0 : -1;
}

int sh_cmdline(char *buf, size_t len)
{
    unsigned long args[2];
    args[0] = (unsigned long)buf;
    args[1] = (unsigned long)len;
    return call(SYS_GET_CMDLINE, args) == 0 ? 0 : -1;
}

void sh_exit(int code)
{
    unsigned long args[2];
    args[0] = ADP_STOPPED_APPLICATION_EXIT;
    args[1] = (unsigned long)code;
    call(SYS_EXIT_EXTENDED, args); /* QEMU exits with `code` */
    call(SYS_EXIT, (void *)ADP_STOPPED_APPLICATION_EXIT);
    for (;;) {
    }
}
