/* bcryptprimitives.dll with ProcessPrng alone, for wine 8.0, which lacks it: Rust's
 * standard library (1.78 and later) draws its random seeds from ProcessPrng, and a DLL
 * importing a missing function does not load. Built by tests/fmu/test_platforms.py with
 * mingw and put beside the master; real Windows (10 and later) has the function. */
#include <windows.h>

/* RtlGenRandom, exported by advapi32 under this name. */
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
  while (length > 0) {
    ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
    if (!SystemFunction036(data, chunk)) return FALSE;
    data += chunk;
    length -= chunk;
  }
  return TRUE;
}
