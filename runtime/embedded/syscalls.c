/* syscalls.c - what newlib needs of the system for the harness's snprintf and strtod: only
 * memory (their big-number arithmetic allocates). The controller itself never allocates. */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>

extern char _heap_start, _heap_end;

void *_sbrk(ptrdiff_t incr);

void *_sbrk(ptrdiff_t incr)
{
    static char *brk = &_heap_start;
    char *old = brk;
    if (incr > &_heap_end - brk) {
        errno = ENOMEM;
        return (void *)-1;
    }
    brk += incr;
    return old;
}

/* newlib's stdio and abort() refer to these; the harness does its I/O through semihosting
 * (semihost.c), so they only say no. */
#include "semihost.h"

struct stat;
void _exit(int code) __attribute__((noreturn));
int _kill(int pid, int sig);
int _getpid(void);
int _write(int fd, const void *buf, size_t len);
int _read(int fd, void *buf, size_t len);
int _close(int fd);
int _fstat(int fd, struct stat *st);
int _isatty(int fd);
long _lseek(int fd, long off, int whence);

void _exit(int code)
{
    sh_exit(code);
}

int _kill(int pid, int sig)
{
    (void)pid;
    (void)sig;
    errno = EINVAL;
    return -1;
}

int _getpid(void)
{
    return 1;
}

int _write(int fd, const void *buf, size_t len)
{
    (void)fd;
    (void)buf;
    (void)len;
    errno = EBADF;
    return -1;
}

int _read(int fd, void *buf, size_t len)
{
    (void)fd;
    (void)buf;
    (void)len;
    errno = EBADF;
    return -1;
}

int _close(int fd)
{
    (void)fd;
    errno = EBADF;
    return -1;
}

int _fstat(int fd, struct stat *st)
{
    (void)fd;
    (void)st;
    errno = EBADF;
    return -1;
}

int _isatty(int fd)
{
    (void)fd;
    return 0;
}

long _lseek(int fd, long off, int whence)
{
    (void)fd;
    (void)off;
    (void)whence;
    errno = EBADF;
    return -1;
}
