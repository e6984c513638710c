/* Random FMI 2.0 call sequences in C, the same families as scripts/fuzz_fmi2.py (which needs
 * Python's ctypes, so cannot run under wine): every call must return a status, never crash or
 * hang the host, whatever the order, the value references, the values (NaN, infinities, huge,
 * denormal), the step sizes, a wrong GUID, or a serialized state that was mutated, truncated
 * or made of random bytes. The generator is splitmix64, so one seed makes the same calls on
 * every platform, and the transcript (one status per call) compares byte for byte.
 *
 *   fuzz LIB GUID SEED N VR_REAL VR_INT VR_BOOL VR_STRING     (lists comma-separated, or -)
 *
 * Prints one line per instance with the statuses of its calls, then the counts. Exit status
 * 0 when every call returned; a crash or a hang is the test's failure. */
#include "fuzz_common.h"

static void quiet(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
  (void)env, (void)name, (void)status, (void)cat, (void)msg;
}

static unsigned vr_of(const unsigned *pool, size_t n) {
  static const unsigned odd[] = {0, 1, 2147483648u, 4294967295u, 99999};
  if (n && chance(90)) return pool[below((unsigned)n)];
  return chance(80) ? odd[below(5)] : below(200);
}

#define F(name) void *name = SYM(h, "fmi2" #name)
#define CALL(type, name, ...) ((type)(name))(__VA_ARGS__)
typedef int (*i_c)(comp);
typedef int (*i_setup)(comp, int, double, double, int, double);
typedef int (*i_vr_d)(comp, const unsigned *, size_t, double *);
typedef int (*i_vr_i)(comp, const unsigned *, size_t, int *);
typedef int (*i_vr_s)(comp, const unsigned *, size_t, const char **);
typedef int (*i_step)(comp, double, double, int);
typedef int (*i_state)(comp, void **);
typedef int (*i_setstate)(comp, void *);
typedef int (*i_size)(comp, void *, size_t *);
typedef int (*i_ser)(comp, void *, char *, size_t);
typedef int (*i_deser)(comp, const char *, size_t, void **);
typedef int (*i_status)(comp, int, int *);
typedef int (*i_rstatus)(comp, int, double *);
typedef comp (*i_inst)(const char *, int, const char *, const char *, const callbacks *, int, int);
typedef void (*i_free)(comp);

int main(int argc, char **argv) {
  if (argc != 9) {
    fprintf(stderr, "usage: fuzz LIB GUID SEED N VR_REAL VR_INT VR_BOOL VR_STRING\n");
    return 2;
  }
#ifdef _WIN32
  _setmode(_fileno(stdout), _O_BINARY);
#endif
  void *h = LOAD(argv[1]);
  if (!h) return 3;
  F(Instantiate); F(FreeInstance); F(SetupExperiment); F(EnterInitializationMode);
  F(ExitInitializationMode); F(SetReal); F(GetReal); F(SetInteger); F(GetInteger); F(SetBoolean);
  F(GetBoolean); F(SetString); F(GetString); F(DoStep); F(GetFMUstate); F(SetFMUstate);
  F(FreeFMUstate); F(SerializedFMUstateSize); F(SerializeFMUstate); F(DeSerializeFMUstate);
  F(Reset); F(Terminate); F(CancelStep); F(GetStatus); F(GetRealStatus); F(GetBooleanStatus);
  rng = strtoull(argv[3], NULL, 10);
  long n = atol(argv[4]);
  unsigned vr_real[256], vr_int[256], vr_bool[64], vr_str[64];
  size_t nr = parse(argv[5], vr_real, 256), ni = parse(argv[6], vr_int, 256);
  size_t nb = parse(argv[7], vr_bool, 64), ns = parse(argv[8], vr_str, 64);
  callbacks cb = {quiet, calloc, free, NULL, NULL};
  long calls = 0, by_status[5] = {0, 0, 0, 0, 0}, instances = 0;
  static char big[5001];
  memset(big, 'a', 5000);
  for (long it = 0; it < n; it++) {
    /* Every draw in its own statement: C leaves the order of a call's arguments open, and
     * the platforms' compilers take them in different orders. */
    const char *guid = chance(97) ? argv[2] : "bad";
    const char *uri = chance(95) ? "file:///tmp/" : NULL;
    int logging = (int)below(2);
    comp c = CALL(i_inst, Instantiate, "x", 1, guid, uri, &cb, 0, logging);
    if (!c) {
      printf("%ld: no instance\n", it);
      continue;
    }
    instances++;
    void *states[64];
    int nstates = 0;
    printf("%ld:", it);
#define ST(x)                                                                                    \
  do {                                                                                           \
    int s_ = (x);                                                                                \
    calls++;                                                                                     \
    if (s_ >= 0 && s_ < 5) by_status[s_]++;                                                      \
    printf(" %d", s_);                                                                           \
  } while (0)
    if (chance(60)) {
      ST(CALL(i_setup, SetupExperiment, c, 0, 0.0, 0.0, 0, 0.0));
      ST(CALL(i_c, EnterInitializationMode, c));
      ST(CALL(i_c, ExitInitializationMode, c));
    }
    int k_max = 1 + (int)below(60);
    for (int k = 0; k < k_max; k++) {
      unsigned op = below(16);
      unsigned a[8];
      double v[8];
      int iv[8];
      const char *sv[8];
      size_t m;
      switch (op) {
      case 0: {
        int tol_defined = (int)below(2);
        double tol = real_value();
        double start = real_value();
        int stop_defined = (int)below(2);
        double stop = real_value();
        ST(CALL(i_setup, SetupExperiment, c, tol_defined, tol, start, stop_defined, stop));
        break;
      }
      case 1: ST(CALL(i_c, EnterInitializationMode, c)); break;
      case 2: ST(CALL(i_c, ExitInitializationMode, c)); break;
      case 3:
      case 4:
        m = below(6);
        for (size_t j = 0; j < m; j++) {
          a[j] = vr_of(vr_real, nr);
          v[j] = real_value();
        }
        ST(CALL(i_vr_d, op == 3 ? SetReal : GetReal, c, a, m, v));
        break;
      case 5: {
        static const int ints[] = {0, 1, -1, 7, 99, 2147483647, -2147483647 - 1, 3};
        m = below(4);
        for (size_t j = 0; j < m; j++) {
          a[j] = vr_of(vr_int, ni);
          iv[j] = ints[below(8)];
        }
        int set = chance(50);
        ST(CALL(i_vr_i, set ? SetInteger : GetInteger, c, a, m, iv));
        break;
      }
      case 6:
        m = below(4);
        for (size_t j = 0; j < m; j++) {
          a[j] = vr_of(vr_bool, nb);
          iv[j] = (int)below(4) - 1;
        }
        {
          int set = chance(50);
          ST(CALL(i_vr_i, set ? SetBoolean : GetBoolean, c, a, m, iv));
        }
        break;
      case 7: {
        static const char *strs[] = {"", "x", "\xff\xfe", big, "bmi085", "ideal", "straight"};
        m = below(3);
        for (size_t j = 0; j < m; j++) {
          a[j] = vr_of(vr_str, ns);
          sv[j] = strs[below(7)];
        }
        if (chance(50)) ST(CALL(i_vr_s, SetString, c, a, m, sv));
        else ST(CALL(i_vr_s, GetString, c, a, m, sv));
        break;
      }
      case 8:
      case 9:
      case 10: {
        double t0s[4] = {0.0, 0.004, 0.0, 0.0};
        t0s[2] = real_value();
        t0s[3] = 50.0 * (double)(next() >> 11) / 9007199254740992.0;
        double hs[5] = {0.004, 0.01, 0.0, 1.0, 100.0};
        hs[2] = real_value();
        double t0 = t0s[below(4)];
        double step_h = hs[below(5)];
        int no_prior = (int)below(2);
        ST(CALL(i_step, DoStep, c, t0, step_h, no_prior));
        break;
      }
      case 11: {
        void *s = NULL;
        int st = CALL(i_state, GetFMUstate, c, &s);
        ST(st);
        if (st == 0 && s && nstates < 64) states[nstates++] = s;
        break;
      }
      case 12:
        if (nstates) ST(CALL(i_setstate, SetFMUstate, c, states[below((unsigned)nstates)]));
        break;
      case 13: {
        uint8_t *buf = NULL;
        size_t len = 0;
        if (nstates && chance(50)) {
          void *s = states[below((unsigned)nstates)];
          size_t sz = 0;
          int st = CALL(i_size, SerializedFMUstateSize, c, s, &sz);
          ST(st);
          if (st != 0 || sz >= 10000000 || sz == 0) break;
          buf = (uint8_t *)malloc(sz);
          if (!buf) break;
          ST(CALL(i_ser, SerializeFMUstate, c, s, (char *)buf, sz));
          len = mutate(buf, sz);
        } else if (!(buf = random_bytes(&len))) {
          break;
        }
        void *ns_ = NULL;
        int st = CALL(i_deser, DeSerializeFMUstate, c, (const char *)buf, len, &ns_);
        ST(st);
        if (st == 0 && ns_ && nstates < 64) states[nstates++] = ns_;
        free(buf);
        break;
      }
      case 14: {
        unsigned w = below(3);
        ST(CALL(i_c, w == 0 ? Reset : w == 1 ? Terminate : CancelStep, c));
        break;
      }
      case 15: {
        int st = 0;
        double r = 0.0;
        int kind = (int)below(7) - 1;
        ST(CALL(i_status, GetStatus, c, kind, &st));
        kind = (int)below(7) - 1;
        ST(CALL(i_rstatus, GetRealStatus, c, kind, &r));
        kind = (int)below(7) - 1;
        ST(CALL(i_status, GetBooleanStatus, c, kind, &st));
        break;
      }
      }
    }
    for (int j = 0; j < nstates; j++) ST(CALL(i_state, FreeFMUstate, c, &states[j]));
    CALL(i_free, FreeInstance, c);
    printf("\n");
  }
  printf("instances %ld, calls %ld: OK %ld, Warning %ld, Discard %ld, Error %ld, Fatal %ld\n", instances, calls,
         by_status[0], by_status[1], by_status[2], by_status[3], by_status[4]);
  return 0;
}
