/* What the two fuzzers (fuzz.c for FMI 2.0, fuzz3.c for FMI 3.0) share: the seeded
 * splitmix64 generator, so that one seed makes the same calls on every platform; the values
 * they pass (NaN, infinities, huge, denormal, uniform); the value-reference lists of the
 * command line; and the mutation of a serialized state (bytes flipped, the length cut). */
#ifndef ZUPT_FUZZ_COMMON_H
#define ZUPT_FUZZ_COMMON_H
#include "fmi2.h"

static uint64_t rng;
static uint64_t next(void) {
  uint64_t z = (rng += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
/* 0..n-1 */
static unsigned below(unsigned n) { return (unsigned)(next() % n); }
/* Probability p in percent. */
static int chance(unsigned p) { return below(100) < p; }

static double real_value(void) {
  static const double fixed[] = {0.0, 1.0, -1.0, 1e308, -1e308, 0.0 /* NaN */, 0.0 /* inf */, 0.0 /* -inf */,
                                 5e-324, 0.0 /* uniform */, 0.0 /* uniform */, 0.004, 1e-9, 3.0, 7.0};
  unsigned k = below(15);
  double u = (double)(next() >> 11) / 9007199254740992.0;
  switch (k) {
  case 5: return strtod("nan", NULL);
  case 6: return strtod("inf", NULL);
  case 7: return -strtod("inf", NULL);
  case 9: return -100.0 + 200.0 * u;
  case 10: return -1e6 + 2e6 * u;
  default: return fixed[k];
  }
}

/* A comma-separated list of value references ("-": none), at most max of them. */
static size_t parse(const char *s, unsigned *out, size_t max) {
  size_t n = 0;
  if (strcmp(s, "-") == 0) return 0;
  while (*s && n < max) {
    out[n++] = (unsigned)strtoul(s, (char **)&s, 10);
    if (*s == ',') s++;
  }
  return n;
}

/* Up to four random bytes of a serialized state of len bytes overwritten, and in 30 % of the
 * cases its length cut short; the length to pass on. */
static size_t mutate(uint8_t *buf, size_t len) {
  for (unsigned j = below(5); j > 0; j--) {
    unsigned at = below((unsigned)len);
    buf[at] = (uint8_t)below(256);
  }
  if (chance(30)) len = below((unsigned)len + 1);
  return len;
}

/* 0 to 300 random bytes (*len of them), malloc'd; NULL when out of memory. */
static uint8_t *random_bytes(size_t *len) {
  *len = below(301);
  uint8_t *buf = (uint8_t *)malloc(*len ? *len : 1);
  if (!buf) return NULL;
  for (size_t j = 0; j < *len; j++) buf[j] = (uint8_t)below(256);
  return buf;
}
#endif
