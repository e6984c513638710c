/* A minimal FMI 2.0 co-simulation host in C, for the cross-platform tests: it loads an FMU's
 * binary (a .so or a .dll), steps it and prints every output it is asked for as the hex of its
 * IEEE-754 bits, one line per step, so that two platforms' runs compare byte for byte.
 *
 *   host LIB GUID estimator SAMPLES.csv VR_IN(6, comma) VR_OUT(comma)   one doStep per row
 *   host LIB GUID gaitsim   STEPS       -                VR_OUT(comma)   until Discard or STEPS
 *
 * SAMPLES.csv: rows "t,ax,ay,az,gx,gy,gz" without a header, each value as the hex of its IEEE-754
 * bits (no platform's decimal parser in between). The sample period is 1/250 s.
 * Exit status: 0 when every call returned fmi2OK (the last GaitSim step may be fmi2Discard). */
#include <stdarg.h>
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
typedef comp (*inst_t)(const char *, int, const char *, const char *, const callbacks *, int, int);
typedef int (*setup_t)(comp, int, double, double, int, double);
typedef int (*comp_t)(comp);
typedef int (*real_t)(comp, const unsigned *, size_t, double *);
typedef int (*step_t)(comp, double, double, int);
typedef void (*free_t)(comp);

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
  (void)env;
  va_list ap;
  va_start(ap, msg);
  fprintf(stderr, "[%s %d %s] ", name, status, cat);
  vfprintf(stderr, msg, ap);
  fprintf(stderr, "\n");
  va_end(ap);
}

static size_t parse_vrs(const char *s, unsigned *out, size_t max) {
  size_t n = 0;
  while (*s && n < max) {
    out[n++] = (unsigned)strtoul(s, (char **)&s, 10);
    if (*s == ',') s++;
  }
  return n;
}

static void *must(void *h, const char *name) {
  void *p = SYM(h, name);
  if (!p) {
    fprintf(stderr, "host: %s not exported\n", name);
    exit(3);
  }
  return p;
}

int main(int argc, char **argv) {
  if (argc != 7) {
    fprintf(stderr, "usage: host LIB GUID estimator|gaitsim SAMPLES.csv|STEPS VR_IN VR_OUT\n");
    return 2;
  }
#ifdef _WIN32
  _setmode(_fileno(stdout), _O_BINARY); /* "\n", not "\r\n": the lines compare as bytes */
#endif
  void *h = LOAD(argv[1]);
  if (!h) {
    fprintf(stderr, "host: cannot load %s\n", argv[1]);
    return 3;
  }
  inst_t inst = (inst_t)must(h, "fmi2Instantiate");
  setup_t setup = (setup_t)must(h, "fmi2SetupExperiment");
  comp_t enter = (comp_t)must(h, "fmi2EnterInitializationMode");
  comp_t exit_init = (comp_t)must(h, "fmi2ExitInitializationMode");
  real_t set_real = (real_t)must(h, "fmi2SetReal");
  real_t get_real = (real_t)must(h, "fmi2GetReal");
  step_t step = (step_t)must(h, "fmi2DoStep");
  comp_t term = (comp_t)must(h, "fmi2Terminate");
  free_t fr = (free_t)must(h, "fmi2FreeInstance");
  callbacks cb = {logger, calloc, free, NULL, NULL};
  comp c = inst("host", 1, argv[2], "file:///tmp/", &cb, 0, 0);
  if (!c) {
    fprintf(stderr, "host: fmi2Instantiate failed\n");
    return 4;
  }
  int gait = strcmp(argv[3], "gaitsim") == 0;
  unsigned vin[6], vout[64];
  size_t nin = gait ? 0 : parse_vrs(argv[5], vin, 6);
  size_t nout = parse_vrs(argv[6], vout, 64);
  const double ts = 1.0 / 250.0;
  if (setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c) || exit_init(c)) return 5;
  FILE *in = gait ? NULL : fopen(argv[4], "r");
  long steps = gait ? atol(argv[4]) : -1;
  if (!gait && !in) return 6;
  double u[7], y[64];
  for (long k = 0;; k++) {
    if (gait) {
      if (k >= steps) break;
    } else {
      /* The values as the hex of their bits: no platform's decimal parser in between. */
      unsigned long long b[7];
      if (fscanf(in, "%llx,%llx,%llx,%llx,%llx,%llx,%llx", &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &b[6]) != 7) break;
      memcpy(u, b, sizeof u);
    }
    if (!gait && set_real(c, vin, nin, u + 1)) return 7;
    int st = step(c, k * ts, ts, 1);
    if (gait && st == 2) break; /* fmi2Discard: the walk has ended */
    if (st) return 8;
    if (get_real(c, vout, nout, y)) return 9;
    for (size_t j = 0; j < nout; j++) {
      uint64_t b;
      memcpy(&b, &y[j], 8);
      printf(j ? " %016llx" : "%016llx", (unsigned long long)b);
    }
    printf("\n");
  }
  if (term(c)) return 10;
  fr(c);
  return 0;
}
