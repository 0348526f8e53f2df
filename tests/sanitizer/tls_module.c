// A library with thread-locals, dlopen'd by tls_leak_probe: its TLS block is
// allocated per thread by glibc (dynamic TLS, __tls_get_addr).
#include <stdlib.h>

__thread void* kept_by_this_thread[2];

// Keeps a heap block reachable only through this thread's TLS.
void keep_a_block(void);
void keep_a_block(void) {
  kept_by_this_thread[0] = malloc(100);
}
