/* A test-harness stand-in for bcryptprimitives.dll, which Wine 8.0 lacks and Rust's std
 * imports (ProcessPrng): it forwards to RtlGenRandom (advapi32's SystemFunction036). It sits
 * beside the host executable under wine only; the FMU never ships it. */
#include <windows.h>
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);
__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
  while (len > 0) {
    ULONG n = len > 0x10000000 ? 0x10000000 : (ULONG)len;
    if (!SystemFunction036(data, n)) return FALSE;
    data += n;
    len -= n;
  }
  return TRUE;
}
