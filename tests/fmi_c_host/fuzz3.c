/* Random FMI 3.0 call sequences in C, the families of scripts/fuzz_fmi3.py (which needs
 * Python's ctypes, so cannot run under wine): every call must return a status, never crash or
 * hang the host, whatever the order, the value references, the array lengths, the values
 * (NaN, infinities, huge, denormal), the step sizes, a NULL output pointer, a wrong
 * instantiation token, the interfaces and functions the FMU does not provide, or a
 * serialized state that was mutated, truncated or made of random bytes. The generator is
 * fuzz_common.h's splitmix64, so one seed makes the same calls on every platform and the transcript
 * (one status per call) compares byte for byte.
 *
 *   fuzz3 LIB TOKEN SEED N VR_FLOAT64 VR_INT32 VR_INT64 VR_BOOL     (lists comma-separated, or -)
 *
 * Prints one line per instance with the statuses of its calls, then the counts. Exit status
 * 0 when every call returned and no OK call promised a state and gave NULL. */
#include "fuzz_common.h"

static void quiet(void *env, int status, const char *cat, const char *msg) { (void)env, (void)status, (void)cat, (void)msg; }

static int64_t int_value(int bits) {
  static const int64_t fixed[] = {0, 1, -1, 2, 3, 7, 99};
  unsigned k = below(9);
  if (k == 7) return bits == 32 ? 2147483647 : INT64_MAX;
  if (k == 8) return bits == 32 ? -2147483647 - 1 : INT64_MIN;
  return fixed[k];
}

static unsigned vr_of(const unsigned *pool, size_t n) {
  static const unsigned odd[] = {1000, 0, 1, 2147483648u, 4294967295u, 99999};
  if (n && chance(85)) return pool[below((unsigned)n)];
  return chance(85) ? odd[below(6)] : below(200);
}

#define F(name) void *name = SYM(h, "fmi3" #name)
#define CALL(type, name, ...) ((type)(name))(__VA_ARGS__)
typedef void (*log3_t)(void *, int, const char *, const char *);
typedef comp (*i_inst)(const char *, const char *, const char *, bool, bool, bool, bool, const unsigned *, size_t, void *,
                       log3_t, void *);
typedef comp (*i_inst_me)(const char *, const char *, const char *, bool, bool, void *, log3_t);
typedef int (*i_c)(comp);
typedef int (*i_enter)(comp, bool, double, double, bool, double);
typedef int (*i_vals)(comp, const unsigned *, size_t, void *, size_t);
typedef int (*i_step)(comp, double, double, bool, bool *, bool *, bool *, double *);
typedef int (*i_state)(comp, void **);
typedef int (*i_setstate)(comp, void *);
typedef int (*i_size)(comp, void *, size_t *);
typedef int (*i_ser)(comp, void *, uint8_t *, size_t);
typedef int (*i_deser)(comp, const uint8_t *, size_t, void **);
typedef int (*i_debug)(comp, bool, size_t, const char **);
typedef void (*i_free)(comp);

int main(int argc, char **argv) {
  if (argc != 9) {
    fprintf(stderr, "usage: fuzz3 LIB TOKEN SEED N VR_FLOAT64 VR_INT32 VR_INT64 VR_BOOL\n");
    return 2;
  }
#ifdef _WIN32
  _setmode(_fileno(stdout), _O_BINARY);
#endif
  void *h = LOAD(argv[1]);
  if (!h) return 3;
  F(InstantiateCoSimulation); F(InstantiateModelExchange); F(FreeInstance); F(EnterInitializationMode);
  F(ExitInitializationMode); F(DoStep); F(GetFMUState); F(SetFMUState); F(FreeFMUState);
  F(SerializedFMUStateSize); F(SerializeFMUState); F(DeserializeFMUState); F(Reset); F(Terminate);
  F(EnterEventMode); F(EnterStepMode); F(EnterConfigurationMode); F(ExitConfigurationMode);
  F(EvaluateDiscreteStates); F(EnterContinuousTimeMode); F(SetDebugLogging);
  F(GetFloat64); F(SetFloat64); F(GetInt32); F(SetInt32); F(GetInt64); F(SetInt64); F(GetBoolean);
  F(SetBoolean); F(GetFloat32); F(GetUInt8); F(GetUInt64); F(GetString); F(SetFloat32); F(SetUInt8);
  F(SetUInt64); F(SetString);
  void *modes[] = {EnterEventMode, EnterStepMode, EnterConfigurationMode, ExitConfigurationMode,
                   EvaluateDiscreteStates, EnterContinuousTimeMode};
  void *absent[] = {GetFloat32, GetUInt8, GetUInt64, GetString, SetFloat32, SetUInt8, SetUInt64, SetString};
  void *get[] = {GetFloat64, GetInt32, GetInt64, GetBoolean};
  void *set[] = {SetFloat64, SetInt32, SetInt64, SetBoolean};
  rng = strtoull(argv[3], NULL, 10);
  long n = atol(argv[4]);
  unsigned pools[4][256];
  size_t npool[4];
  for (int t = 0; t < 4; t++) npool[t] = parse(argv[5 + t], pools[t], 256);
  long calls = 0, by_status[5] = {0, 0, 0, 0, 0}, instances = 0;
  for (long it = 0; it < n; it++) {
    /* Every draw in its own statement: C leaves the order of a call's arguments open. */
    if (chance(3)) {
      comp me = CALL(i_inst_me, InstantiateModelExchange, "x", argv[2], "file:///tmp/", 0, 0, NULL, quiet);
      if (me) {
        printf("%ld: a Model Exchange instance from a Co-Simulation FMU\n", it);
        return 11;
      }
    }
    static const char *bad_tokens[] = {"bad", "", NULL};
    const char *token = chance(97) ? argv[2] : bad_tokens[below(3)];
    const char *uri = chance(95) ? "file:///tmp/" : NULL;
    bool logging = below(2);
    bool event_mode = !chance(97);
    bool early = below(2);
    comp c = CALL(i_inst, InstantiateCoSimulation, "x", token, uri, 0, logging, event_mode, early, NULL, 0, NULL, quiet,
                  NULL);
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
      ST(CALL(i_enter, EnterInitializationMode, c, 0, 0.0, 0.0, 0, 0.0));
      ST(CALL(i_c, ExitInitializationMode, c));
    }
    int k_max = 1 + (int)below(60);
    for (int k = 0; k < k_max; k++) {
      unsigned op = below(17);
      switch (op) {
      case 0: {
        bool tol_defined = below(2);
        double tol = real_value();
        double start = real_value();
        bool stop_defined = below(2);
        double stop = real_value();
        ST(CALL(i_enter, EnterInitializationMode, c, tol_defined, tol, start, stop_defined, stop));
        break;
      }
      case 1: ST(CALL(i_c, ExitInitializationMode, c)); break;
      case 2:
      case 3:
      case 4:
      case 5: {
        unsigned t = below(4); /* Float64, Int32, Int64, Boolean */
        size_t m = below(6);
        size_t nv = chance(90) ? m : below(7);
        unsigned a[8];
        for (size_t j = 0; j < m; j++) a[j] = vr_of(pools[t], npool[t]);
        double dv[8];
        int32_t i32[8];
        int64_t i64[8];
        bool bv[8];
        void *v = t == 0 ? (void *)dv : t == 1 ? (void *)i32 : t == 2 ? (void *)i64 : (void *)bv;
        for (size_t j = 0; j < (nv ? nv : 1); j++) {
          if (t == 0) dv[j] = real_value();
          else if (t == 1) i32[j] = (int32_t)int_value(32);
          else if (t == 2) i64[j] = int_value(64);
          else {
            static const uint8_t bools[] = {0, 1, 2, 255};
            uint8_t b = bools[below(4)];
            memcpy(&bv[j], &b, 1); /* a Boolean byte that is neither 0 nor 1, as a host may pass */
          }
        }
        int null_vrs = chance(3);
        ST(CALL(i_vals, op < 4 ? set[t] : get[t], c, null_vrs ? NULL : a, m, v, nv));
        break;
      }
      case 6:
      case 7:
      case 8: {
        double hs[6] = {0.004, 0.01, 0.0, 1.0, 100.0, -0.004};
        hs[2] = real_value();
        double t0s[4] = {0.0, 0.004, 0.0, 0.0};
        t0s[2] = real_value();
        t0s[3] = 50.0 * (double)(next() >> 11) / 9007199254740992.0;
        double step_h = hs[below(6)];
        double t0 = t0s[below(4)];
        bool ev = 0, term = 0, early_ret = 0;
        double last = 0.0;
        void *ptrs[4] = {&ev, &term, &early_ret, &last};
        if (chance(3)) ptrs[below(4)] = NULL;
        bool no_prior = below(2);
        ST(CALL(i_step, DoStep, c, t0, step_h, no_prior, (bool *)ptrs[0], (bool *)ptrs[1], (bool *)ptrs[2],
                (double *)ptrs[3]));
        break;
      }
      case 9: {
        void *s = NULL;
        int st = CALL(i_state, GetFMUState, c, &s);
        ST(st);
        if (st == 0 && !s) {
          printf("\n%ld: fmi3GetFMUState OK with a NULL state\n", it);
          return 12;
        }
        if (st == 0 && nstates < 64) states[nstates++] = s;
        break;
      }
      case 10:
        if (nstates) ST(CALL(i_setstate, SetFMUState, c, states[below((unsigned)nstates)]));
        break;
      case 11: {
        uint8_t *buf = NULL;
        size_t len = 0;
        if (nstates && chance(50)) {
          void *s = states[below((unsigned)nstates)];
          size_t sz = 0;
          if (CALL(i_size, SerializedFMUStateSize, c, s, &sz) != 0 || sz >= 10000000 || sz == 0) break;
          buf = (uint8_t *)malloc(sz);
          if (!buf) break;
          ST(CALL(i_ser, SerializeFMUState, c, s, buf, sz));
          len = mutate(buf, sz);
        } else if (!(buf = random_bytes(&len))) {
          break;
        }
        void *ns_ = NULL;
        int st = CALL(i_deser, DeserializeFMUState, c, buf, len, &ns_);
        ST(st);
        if (st == 0 && ns_ && nstates < 64) states[nstates++] = ns_;
        free(buf);
        break;
      }
      case 12: ST(CALL(i_c, chance(50) ? Reset : Terminate, c)); break;
      case 13: ST(CALL(i_c, modes[below(6)], c)); break;
      case 14: {
        size_t m = below(3);
        unsigned a[2];
        for (size_t j = 0; j < m; j++) a[j] = below(200);
        uint64_t v[4] = {0, 0, 0, 0};
        ST(CALL(i_vals, absent[below(8)], c, a, m, v, m));
        break;
      }
      case 15: {
        static const char *names[] = {"logStatusError", "logAll", "", "\xff", "nonsense"};
        const char *cats[3];
        size_t m = below(4);
        for (size_t j = 0; j < m; j++) cats[j] = names[below(5)];
        bool on = below(2);
        int null_cats = chance(5);
        ST(CALL(i_debug, SetDebugLogging, c, on, m, null_cats ? NULL : cats));
        break;
      }
      case 16:
        if (nstates) {
          unsigned j = below((unsigned)nstates);
          void *s = states[j];
          states[j] = states[--nstates];
          ST(CALL(i_state, FreeFMUState, c, &s));
        }
        break;
      }
    }
    for (int j = 0; j < nstates; j++) ST(CALL(i_state, FreeFMUState, c, &states[j]));
    CALL(i_free, FreeInstance, c);
    printf("\n");
  }
  printf("instances %ld, calls %ld: OK %ld, Warning %ld, Discard %ld, Error %ld, Fatal %ld\n", instances, calls,
         by_status[0], by_status[1], by_status[2], by_status[3], by_status[4]);
  return 0;
}
