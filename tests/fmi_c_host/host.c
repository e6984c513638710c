/* A minimal FMI 2.0 co-simulation host in C, for the cross-platform tests: it loads an FMU's
 * binary (a .so or a .dll), steps it and prints every output it is asked for as the hex of its
 * IEEE-754 bits, one line per step, so that two platforms' runs compare byte for byte.
 *
 *   host LIB GUID estimator SAMPLES.csv VR_IN(6, comma) VR_OUT(comma)   one doStep per row
 *   host LIB GUID gaitsim   STEPS       -                VR_OUT(comma)   until Discard or STEPS
 *   host LIB GUID hostile   VR_INT      VR_REAL          VR_IN(comma or -)
 *   host LIB GUID time      RUNS        -                -
 *   host LIB TOKEN estimator3 SAMPLES.csv VR_IN VR_OUT     as `estimator`, through FMI 3.0
 *   host LIB TOKEN gaitsim3   STEPS       -     VR_OUT     as `gaitsim`, through FMI 3.0
 *
 * `hostile` makes a fixed sequence of wrong calls (a wrong GUID, an Integer parameter far out
 * of range, a value of the wrong type, a non-finite parameter and input, a step retried 1,000
 * times after it was refused, a wrong step size, an unknown value reference, a corrupted or
 * truncated serialized state, pointers that are no state of the instance) and prints each
 * call's status and every log line to stdout, so that the platforms' answers compare byte for
 * byte. `time` prints the median wall time of RUNS fmi2Instantiate + fmi2FreeInstance pairs
 * (microseconds) to stdout.
 *
 * SAMPLES.csv: rows "t,ax,ay,az,gx,gy,gz" without a header, each value as the hex of its IEEE-754
 * bits (no platform's decimal parser in between). The sample period is 1/250 s.
 * Exit status: 0 when every call returned fmi2OK (the last GaitSim step may be fmi2Discard). */
#include "fmi2.h"
typedef comp (*inst_t)(const char *, int, const char *, const char *, const callbacks *, int, int);
typedef int (*setup_t)(comp, int, double, double, int, double);
typedef int (*comp_t)(comp);
typedef int (*real_t)(comp, const unsigned *, size_t, double *);
typedef int (*step_t)(comp, double, double, int);
typedef void (*free_t)(comp);
typedef int (*int_t)(comp, const unsigned *, size_t, const int *);
typedef int (*getst_t)(comp, void **);
typedef int (*setst_t)(comp, void *);
typedef int (*freest_t)(comp, void **);
typedef int (*size_t_t)(comp, void *, size_t *);
typedef int (*ser_t)(comp, void *, char *, size_t);
typedef int (*deser_t)(comp, const char *, size_t, void **);

/* Log lines go to stderr, or to stdout in `hostile` mode (they are part of what compares). */
static FILE *log_to;

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
  (void)env;
  va_list ap;
  va_start(ap, msg);
  FILE *f = log_to ? log_to : stderr;
  fprintf(f, "[%s %d %s] ", name, status, cat);
  vfprintf(f, msg, ap);
  fprintf(f, "\n");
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

/* The FMI 2.0 functions the modes call, looked up once. */
struct api {
  inst_t inst;
  setup_t setup;
  comp_t enter;
  comp_t exit_init;
  real_t set_real;
  real_t get_real;
  int_t set_int;
  step_t step;
  getst_t get_state;
  setst_t set_state;
  freest_t free_state;
  size_t_t ser_size;
  ser_t ser;
  deser_t deser;
  comp_t term;
  free_t fr;
};

static struct api load_api(void *h) {
  struct api a;
  a.inst = (inst_t)must(h, "fmi2Instantiate");
  a.setup = (setup_t)must(h, "fmi2SetupExperiment");
  a.enter = (comp_t)must(h, "fmi2EnterInitializationMode");
  a.exit_init = (comp_t)must(h, "fmi2ExitInitializationMode");
  a.set_real = (real_t)must(h, "fmi2SetReal");
  a.get_real = (real_t)must(h, "fmi2GetReal");
  a.set_int = (int_t)must(h, "fmi2SetInteger");
  a.step = (step_t)must(h, "fmi2DoStep");
  a.get_state = (getst_t)must(h, "fmi2GetFMUstate");
  a.set_state = (setst_t)must(h, "fmi2SetFMUstate");
  a.free_state = (freest_t)must(h, "fmi2FreeFMUstate");
  a.ser_size = (size_t_t)must(h, "fmi2SerializedFMUstateSize");
  a.ser = (ser_t)must(h, "fmi2SerializeFMUstate");
  a.deser = (deser_t)must(h, "fmi2DeSerializeFMUstate");
  a.term = (comp_t)must(h, "fmi2Terminate");
  a.fr = (free_t)must(h, "fmi2FreeInstance");
  return a;
}


#define SAY(what, st) printf("%s: %d\n", what, st)

/* The hostile sequence (see the top of this file). */
static int hostile(void *h, const char *guid, unsigned vr_int, unsigned vr_real, const unsigned *vin, size_t nin) {
  log_to = stdout;
  struct api a = load_api(h);
  callbacks cb = {logger, calloc, free, NULL, NULL};
  comp bad = a.inst("host", 1, "{00000000-0000-0000-0000-000000000000}", "file:///tmp/", &cb, 0, 1);
  printf("instantiate with a wrong GUID: %s\n", bad ? "an instance" : "NULL");
  if (bad) a.fr(bad);
  comp c = a.inst("host", 1, guid, "file:///tmp/", &cb, 0, 1);
  if (!c) return 4;
  const double ts = 1.0 / 250.0;
  SAY("setup", a.setup(c, 0, 0.0, 0.0, 0, 0.0));
  SAY("enter initialization", a.enter(c));
  int huge = 2147483647, negative = -2147483647 - 1;
  SAY("set Integer parameter to 2^31-1", a.set_int(c, &vr_int, 1, &huge));
  SAY("set Integer parameter to -2^31", a.set_int(c, &vr_int, 1, &negative));
  double nan = strtod("nan", NULL), inf = 1.0 / 0.0, half = 1.5;
  SAY("set Real on the Integer parameter", a.set_real(c, &vr_int, 1, &half));
  SAY("set Real parameter to NaN", a.set_real(c, &vr_real, 1, &nan));
  SAY("set Real parameter to inf", a.set_real(c, &vr_real, 1, &inf));
  unsigned unknown = 999999;
  double y;
  SAY("get an unknown value reference", a.get_real(c, &unknown, 1, &y));
  SAY("exit initialization", a.exit_init(c));
  SAY("set Integer parameter after initialization", a.set_int(c, &vr_int, 1, &huge));
  double u[6] = {0.0, 0.0, -9.81, 0.0, 0.0, 0.0};
  double t = 0.0;
  if (nin) {
    SAY("set inputs", a.set_real(c, vin, nin, u));
    SAY("step", a.step(c, t, ts, 1));
    t += ts;
    double bad_u[6] = {nan, 0.0, -9.81, 0.0, inf, 0.0};
    SAY("set non-finite inputs", a.set_real(c, vin, nin, bad_u));
  }
  int st = a.step(c, t, ts, 1);
  SAY("step", st);
  if (st != 0) {
    int same = 1;
    for (int k = 0; k < 1000; k++) same &= a.step(c, t, ts, 1) == st;
    printf("the same step retried 1000 times, each answered %d: %s\n", st, same ? "yes" : "no");
  }
  if (nin) {
    SAY("set finite inputs again", a.set_real(c, vin, nin, u));
    SAY("step", a.step(c, t, ts, 1));
    t += ts;
  }
  SAY("step with a wrong size", a.step(c, t, 3.0 * ts, 1));
  void *s = NULL;
  SAY("get state", a.get_state(c, &s));
  size_t n = 0;
  SAY("serialized size", a.ser_size(c, s, &n));
  char *buf = n ? (char *)malloc(n) : NULL;
  if (n && buf) {
    SAY("serialize", a.ser(c, s, buf, n));
    void *s2 = NULL;
    SAY("deserialize truncated", a.deser(c, buf, n / 2, &s2));
    for (size_t k = n / 3; k < n; k += n / 7 + 1) buf[k] = (char)(buf[k] ^ 0x5a);
    SAY("deserialize corrupted", a.deser(c, buf, n, &s2));
    free(buf);
  }
  SAY("set a state that is no state", a.set_state(c, (void *)&y));
  SAY("set the state", a.set_state(c, s));
  void *kept = s;
  SAY("free the state", a.free_state(c, &s));
  SAY("free it again", a.free_state(c, &kept));
  SAY("set the freed state", a.set_state(c, kept));
  SAY("terminate", a.term(c));
  SAY("step after terminate", a.step(c, t, ts, 1));
  a.fr(c);
  return 0;
}

#ifdef _WIN32
static double now_us(void) {
  LARGE_INTEGER f, c;
  QueryPerformanceFrequency(&f);
  QueryPerformanceCounter(&c);
  return 1e6 * (double)c.QuadPart / (double)f.QuadPart;
}
#else
#include <time.h>
static double now_us(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
}
#endif

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The median time of `runs` fmi2Instantiate + fmi2FreeInstance pairs, and of the first. */
static int timing(void *h, const char *guid, long runs) {
  struct api a = load_api(h);
  callbacks cb = {logger, calloc, free, NULL, NULL};
  if (runs < 1 || runs > 10000) return 2;
  double *d = (double *)malloc(sizeof(double) * (size_t)runs);
  if (!d) return 2;
  for (long k = 0; k < runs; k++) {
    double t0 = now_us();
    comp c = a.inst("host", 1, guid, "file:///tmp/", &cb, 0, 0);
    if (!c) return 4;
    a.fr(c);
    d[k] = now_us() - t0;
  }
  double first = d[0];
  qsort(d, (size_t)runs, sizeof(double), cmp_double);
  printf("first %.1f us, median %.1f us over %ld\n", first, d[runs / 2], runs);
  free(d);
  return 0;
}

/* One sample row "t,ax,ay,az,gx,gy,gz" into u, each value the hex of its bits (no platform's
 * decimal parser in between); 0 at the end of the file. */
static int read_row(FILE *in, double u[7]) {
  unsigned long long b[7];
  if (fscanf(in, "%llx,%llx,%llx,%llx,%llx,%llx,%llx", &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &b[6]) != 7) return 0;
  memcpy(u, b, sizeof b);
  return 1;
}

/* One step's outputs as the hex of their bits, one line. */
static void print_row(const double *y, size_t n) {
  for (size_t j = 0; j < n; j++) {
    uint64_t b;
    memcpy(&b, &y[j], 8);
    printf(j ? " %016llx" : "%016llx", (unsigned long long)b);
  }
  printf("\n");
}

/* FMI 3.0 co-simulation: the functions `estimator3` and `gaitsim3` call. */
typedef void (*log3_t)(void *, int, const char *, const char *);
typedef comp (*inst3_t)(const char *, const char *, const char *, bool, bool, bool, bool, const unsigned *, size_t, void *,
                        log3_t, void *);
typedef int (*enter3_t)(comp, bool, double, double, bool, double); /* tolerance?, tolerance, start, stop?, stop */
typedef int (*set64_t)(comp, const unsigned *, size_t, const double *, size_t);
typedef int (*get64_t)(comp, const unsigned *, size_t, double *, size_t);
typedef int (*step3_t)(comp, double, double, bool, bool *, bool *, bool *, double *);

static void logger3(void *env, int status, const char *cat, const char *msg) {
  (void)env;
  fprintf(stderr, "[host %d %s] %s\n", status, cat, msg);
}

/* One doStep per sample row (`estimator3`) or until Discard or STEPS (`gaitsim3`), each
 * step's outputs printed as by the FMI 2.0 modes, so the two versions compare byte for byte. */
static int run3(void *h, const char *token, int gait, const char *rows, const char *vr_in, const char *vr_out) {
  inst3_t inst = (inst3_t)must(h, "fmi3InstantiateCoSimulation");
  enter3_t enter = (enter3_t)must(h, "fmi3EnterInitializationMode");
  comp_t exit_init = (comp_t)must(h, "fmi3ExitInitializationMode");
  set64_t set = (set64_t)must(h, "fmi3SetFloat64");
  get64_t get = (get64_t)must(h, "fmi3GetFloat64");
  step3_t step = (step3_t)must(h, "fmi3DoStep");
  comp_t term = (comp_t)must(h, "fmi3Terminate");
  free_t fr = (free_t)must(h, "fmi3FreeInstance");
  comp c = inst("host", token, "file:///tmp/", false, false, false, false, NULL, 0, NULL, logger3, NULL);
  if (!c) {
    fprintf(stderr, "host: fmi3InstantiateCoSimulation failed\n");
    return 4;
  }
  unsigned vin[6], vout[64];
  size_t nin = gait ? 0 : parse_vrs(vr_in, vin, 6);
  size_t nout = parse_vrs(vr_out, vout, 64);
  const double ts = 1.0 / 250.0;
  if (enter(c, false, 0.0, 0.0, false, 0.0) || exit_init(c)) return 5;
  FILE *in = gait ? NULL : fopen(rows, "r");
  long steps = gait ? atol(rows) : -1;
  if (!gait && !in) return 6;
  double u[7], y[64];
  for (long k = 0;; k++) {
    if (gait) {
      if (k >= steps) break;
    } else {
      if (!read_row(in, u)) break;
    }
    if (!gait && set(c, vin, nin, u + 1, nin)) return 7;
    bool ev = false, stop = false, early = false;
    double last = 0.0;
    int st = step(c, k * ts, ts, true, &ev, &stop, &early, &last);
    if (gait && st == 2) break; /* fmi3Discard: the walk has ended */
    if (st) return 8;
    if (get(c, vout, nout, y, nout)) return 9;
    print_row(y, nout);
  }
  if (term(c)) return 10;
  fr(c);
  return 0;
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
  if (strcmp(argv[3], "hostile") == 0) {
    unsigned vin[6];
    size_t nin = strcmp(argv[6], "-") == 0 ? 0 : parse_vrs(argv[6], vin, 6);
    return hostile(h, argv[2], (unsigned)strtoul(argv[4], NULL, 10), (unsigned)strtoul(argv[5], NULL, 10), vin, nin);
  }
  if (strcmp(argv[3], "time") == 0) return timing(h, argv[2], atol(argv[4]));
  if (strcmp(argv[3], "estimator3") == 0) return run3(h, argv[2], 0, argv[4], argv[5], argv[6]);
  if (strcmp(argv[3], "gaitsim3") == 0) return run3(h, argv[2], 1, argv[4], argv[5], argv[6]);
  struct api a = load_api(h);
  callbacks cb = {logger, calloc, free, NULL, NULL};
  comp c = a.inst("host", 1, argv[2], "file:///tmp/", &cb, 0, 0);
  if (!c) {
    fprintf(stderr, "host: fmi2Instantiate failed\n");
    return 4;
  }
  int gait = strcmp(argv[3], "gaitsim") == 0;
  unsigned vin[6], vout[64];
  size_t nin = gait ? 0 : parse_vrs(argv[5], vin, 6);
  size_t nout = parse_vrs(argv[6], vout, 64);
  const double ts = 1.0 / 250.0;
  if (a.setup(c, 0, 0.0, 0.0, 0, 0.0) || a.enter(c) || a.exit_init(c)) return 5;
  FILE *in = gait ? NULL : fopen(argv[4], "r");
  long steps = gait ? atol(argv[4]) : -1;
  if (!gait && !in) return 6;
  double u[7], y[64];
  for (long k = 0;; k++) {
    if (gait) {
      if (k >= steps) break;
    } else {
      if (!read_row(in, u)) break;
    }
    if (!gait && a.set_real(c, vin, nin, u + 1)) return 7;
    int st = a.step(c, k * ts, ts, 1);
    if (gait && st == 2) break; /* fmi2Discard: the walk has ended */
    if (st) return 8;
    if (a.get_real(c, vout, nout, y)) return 9;
    print_row(y, nout);
  }
  if (a.term(c)) return 10;
  a.fr(c);
  return 0;
}
