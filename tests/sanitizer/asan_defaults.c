// AddressSanitizer defaults compiled into every binary of the sanitizer build
// (STFX_SANITIZE), so a test run by hand or by ctest gets them as well as
// `scripts/run.sh sanitize`. ASAN_OPTIONS from the environment still applies
// on top.
//
// intercept_tls_get_addr=0: GCC 12's sanitizer runtime (and LLVM's up to 16)
// takes any dynamic TLS block that starts 16 bytes past a page for a glibc
// 2.19-2.24 block with a header in front, and records the two words before
// it (ASan's own chunk header) as the block's start and length. When
// LeakSanitizer then scans that range at exit, its tracer faults ("Tracer
// caught signal 11 ... LeakSanitizer has encountered a fatal error"). Any
// thread that touches a dlopen'd library's thread-locals can hit it (Mesa's
// and LLVM's, in the GLES tests); which blocks land on that offset depends on
// the allocator's state, so it looked like a flake.
// tests/sanitizer_tls_test.cpp reproduces it with a two-line library. With
// the interceptor off, glibc's DTLS blocks are still scanned as the heap
// blocks they are (reached from the thread's DTV), so leaks are still found.
const char* __asan_default_options(void);
const char* __asan_default_options(void) {
  return "intercept_tls_get_addr=0";
}
