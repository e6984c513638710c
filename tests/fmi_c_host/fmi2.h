/* What the C test hosts (host.c, fuzz.c) share: loading a shared library on Linux and
 * Windows, and FMI 2.0's component and callback types. */
#ifndef ZUPT_FMI2_H
#define ZUPT_FMI2_H
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <fcntl.h>
#include <io.h>
#include <windows.h>
#define LOAD(p) ((void *)LoadLibraryA(p))
#define SYM(h, n) ((void *)GetProcAddress((HMODULE)(h), n))
#else
#include <dlfcn.h>
#define LOAD(p) dlopen(p, RTLD_NOW | RTLD_LOCAL)
#define SYM(h, n) dlsym(h, n)
#endif

typedef void *comp;
typedef struct {
  void (*logger)(void *, const char *, int, const char *, const char *, ...);
  void *(*alloc)(size_t, size_t);
  void (*freemem)(void *);
  void (*step_finished)(void *, int);
  void *env;
} callbacks;

#endif
