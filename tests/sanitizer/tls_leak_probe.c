// tests/sanitizer_tls_test.cpp's subject: dlopens tls_module, starts THREADS
// threads that each keep a block in the module's thread-locals and stay
// alive, then exits, which is when LeakSanitizer stops them and scans.
// With "leak" it also loses a 77-byte block, which must be reported.
//
// usage: tls_leak_probe MODULE THREADS [leak]
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void (*keep_a_block)(void);
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t changed = PTHREAD_COND_INITIALIZER;
static int started = 0;

static void* keep_and_wait(void* unused) {
  (void)unused;
  keep_a_block();
  pthread_mutex_lock(&lock);
  ++started;
  pthread_cond_broadcast(&changed);
  for (;;) pthread_cond_wait(&changed, &lock);  // alive until the process exits
  return NULL;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: tls_leak_probe MODULE THREADS [leak]\n");
    return 2;
  }
  void* module = dlopen(argv[1], RTLD_NOW);
  if (module == NULL) {
    fprintf(stderr, "tls_leak_probe: %s\n", dlerror());
    return 2;
  }
  *(void**)&keep_a_block = dlsym(module, "keep_a_block");
  if (keep_a_block == NULL) return 2;
  const int threads = atoi(argv[2]);
  for (int k = 0; k < threads; ++k) {
    pthread_t thread;
    if (pthread_create(&thread, NULL, keep_and_wait, NULL) != 0) return 2;
  }
  pthread_mutex_lock(&lock);
  while (started < threads) pthread_cond_wait(&changed, &lock);
  pthread_mutex_unlock(&lock);
  if (argc > 3 && strcmp(argv[3], "leak") == 0) {
    void* volatile lost = malloc(77);
    lost = NULL;
  }
  printf("tls_leak_probe: %d threads\n", threads);
  return 0;
}
