/* semihost.h - ARM semihosting (bkpt 0xab): files on the host, the command line, exit. */
#ifndef REACTC_SEMIHOST_H
#define REACTC_SEMIHOST_H

#include <stddef.h>

int sh_open(const char *path, int mode); /* mode 0 "r", 4 "w"; a handle, or -1 */
int sh_close(int handle);
/* Bytes read (0 at end of file), or -1. */
long sh_read(int handle, void *buf, size_t len);
/* 0 when all was written, else -1. */
int sh_write(int handle, const void *buf, size_t len);
/* The command line (space separated), NUL-terminated in buf; 0, or -1. */
int sh_cmdline(char *buf, size_t len);
void sh_exit(int code) __attribute__((noreturn));

#define SH_MODE_READ 0
#define SH_MODE_WRITE 4

#endif
